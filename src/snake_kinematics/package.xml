<?xml version="1.0"?>
<package format="2">
  <name>snake_kinematics</name>
  <version>0.1.0</version>
  <description>
    ROS-free kinematics core of the 16-DOF cable-driven snake arm: arm model from the D-H YAML, forward
    kinematics, differential-operator Jacobian, weighted / damped differential IK, B-spline spines, FTL and
    hybrid IK, and the cable-drive mapping between joint angles and the 24 cable motors.
  </description>
  <maintainer email="maintainers@users.noreply.snakearmphasedarray.example">maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>snake_common</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>

  <!-- Only the tests and the bench_ik program compare against KDL built from the URDF. -->
  <build_depend>orocos_kdl</build_depend>
  <build_depend>kdl_parser</build_depend>
  <build_depend>urdf</build_depend>
  <test_depend>gtest</test_depend>
</package>
