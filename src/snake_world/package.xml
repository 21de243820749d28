<?xml version="1.0"?>
<package format="2">
  <name>snake_world</name>
  <version>0.1.0</version>
  <description>
    The simulated world: scenes (specimen, material, defects, obstacles, floor plans) from YAML, a ray-cast RGBD
    depth camera with the D435 noise model and a ray-cast 2-D lidar (Embree), and an arm collision monitor (FCL).
    A ROS-free core library plus the sim_camera, sim_lidar and collision_monitor nodes.
  </description>
  <maintainer email="maintainers@users.noreply.snakearmphasedarray.example">maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <!-- Core library. -->
  <depend>snake_common</depend>
  <depend>snake_kinematics</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>embree</depend>
  <depend>fcl</depend>
  <depend>assimp</depend>

  <!-- Nodes only. -->
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>std_srvs</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
</package>
