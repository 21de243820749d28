<?xml version="1.0"?>
<package format="2">
  <name>snake_nav</name>
  <version>0.1.0</version>
  <description>
    Base navigation on the floor plan: occupancy-grid maps in map_server's YAML + PGM format, an ICP-SLAM mapper
    (MRPT CMetricMapBuilderICP) and Monte-Carlo localisation (MRPT CMonteCarloLocalization2D) publishing
    map -> odom.  A ROS-free core library plus the slam_mapper and localization nodes.
  </description>
  <maintainer email="dev@snake-inspect.example">Snake inspection developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <!-- Core library: MRPT 2.5 of Debian 12 (BSD-3; libmrpt-slam-dev, libmrpt-maps-dev). -->
  <depend>snake_common</depend>
  <depend>libmrpt-dev</depend>
  <depend>boost</depend>
  <depend>eigen</depend>
  <!-- Nodes only. -->
  <depend>roscpp</depend>
  <depend>actionlib</depend>
  <depend>move_base_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <exec_depend>rospy</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosbag_storage</test_depend>
  <test_depend>tf2_msgs</test_depend>
  <test_depend>actionlib_msgs</test_depend>
</package>
