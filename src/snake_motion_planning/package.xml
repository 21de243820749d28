<?xml version="1.0"?>
<package format="2">
  <name>snake_motion_planning</name>
  <version>0.1.0</version>
  <description>
    ROS-free motion planning core of the snake arm: an OctoMap world model filled from point clouds with the arm's
    own links filtered out, FCL collision checks and clearance of the link cylinders, insertion planning through
    narrow openings (OMPL tip path, curvature-bounded rounding, B-spline spine, FTL with the feed axis, whole-body
    checks, retrace) and time parameterisation under the cable-motor speed limit.
  </description>
  <maintainer email="maintainers@users.noreply.snakearmphasedarray.example">maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <!-- Core library. -->
  <depend>snake_common</depend>
  <depend>snake_kinematics</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>octomap</depend>
  <depend>fcl</depend>
  <depend>ompl</depend>

  <!-- bench_insertion and the tests sample the scene files' surfaces (snake_world::loadScene) into point clouds. -->
  <depend>snake_world</depend>

  <test_depend>gtest</test_depend>
</package>
