<?xml version="1.0"?>
<package format="2">
  <name>snake_arm_driver</name>
  <version>0.1.0</version>
  <description>Driver of the snake arm's 24 cable motors, feed motor and brakes over CAN (RMD-L V1.61):
    joint_states, a FollowJointTrajectory-shaped action, streaming commands, brakes, homing, safety, diagnostics.</description>
  <maintainer email="dev@snake-inspect.example">Snake inspection developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>actionlib</depend>
  <depend>diagnostic_updater</depend>
  <depend>sensor_msgs</depend>
  <depend>std_srvs</depend>
  <depend>snake_msgs</depend>
  <depend>snake_can</depend>
  <depend>snake_kinematics</depend>
  <depend>snake_common</depend>
  <depend>yaml-cpp</depend>
  <test_depend>rostest</test_depend>
  <test_depend>snake_sim</test_depend>
</package>
