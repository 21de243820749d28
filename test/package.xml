<?xml version="1.0"?>
<package format="2">
  <name>snake_system_tests</name>
  <version>0.1.0</version>
  <description>System-level tests of the workspace: robot description, launch files, shipped configuration.</description>
  <maintainer email="dev@snake-inspect.example">Snake inspection developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <test_depend>rostest</test_depend>
  <test_depend>roscpp</test_depend>
  <test_depend>tf2_ros</test_depend>
  <test_depend>urdf</test_depend>
  <test_depend>robot_state_publisher</test_depend>
  <test_depend>joint_state_publisher</test_depend>
  <test_depend>snake_common</test_depend>
  <test_depend>snake_kinematics</test_depend>
  <test_depend>snake_msgs</test_depend>
  <test_depend>snake_sim</test_depend>
  <test_depend>snake_arm_driver</test_depend>
  <test_depend>snake_base_driver</test_depend>
  <test_depend>snake_world</test_depend>
  <test_depend>snake_ut</test_depend>
  <test_depend>snake_nav</test_depend>
  <test_depend>snake_bringup</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>rospkg</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <test_depend>geometry_msgs</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>std_msgs</test_depend>
  <test_depend>std_srvs</test_depend>
  <test_depend>tf2_eigen</test_depend>
</package>
