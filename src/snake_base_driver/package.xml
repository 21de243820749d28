<?xml version="1.0"?>
<package format="2">
  <name>snake_base_driver</name>
  <version>0.1.0</version>
  <description>Driver of the differential mobile base over CAN (two RMD-L wheel drives, speed control 0xA2):
    cmd_vel with velocity and acceleration limits, wheel odometry with covariance, odom and tf, wheel joint_states,
    watchdog, latched motor faults, diagnostics.</description>
  <maintainer email="dev@snake-inspect.example">Snake inspection developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>diagnostic_updater</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>snake_can</depend>
  <depend>snake_common</depend>
  <depend>eigen</depend>
  <test_depend>rostest</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <test_depend>snake_sim</test_depend>
</package>
