<?xml version="1.0"?>
<package format="2">
  <name>snake_vision</name>
  <version>0.1.0</version>
  <description>
    Perception of the part for the snake-arm inspection: the B-spline surface of the part (a tensor-product cubic
    height field over a fitted base plane or cylinder, least squares with a smoothing term; point, normal and
    principal curvatures) and the raster scan plan over a region of interest (line spacing from the array's
    coverage with overlap, step from the elevation beam width), multi-view registration, segmentation and the
    hand-eye check (ROS-free core library); node capture: the CaptureScene action through the arm motion server.
  </description>
  <maintainer email="maintainers@users.noreply.snakearmphasedarray.example">maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>snake_common</depend>
  <depend>snake_kinematics</depend>
  <depend>snake_world</depend>
  <depend>eigen</depend>
  <depend>libpcl-all-dev</depend>
  <depend>libopencv-dev</depend>
  <depend>roscpp</depend>
  <depend>actionlib</depend>
  <depend>diagnostic_updater</depend>
  <depend>geometry_msgs</depend>
  <depend>pcl_conversions</depend>
  <depend>rosbag_storage</depend>
  <depend>sensor_msgs</depend>
  <depend>snake_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_ros</depend>
  <depend>visualization_msgs</depend>
  <test_depend>rospy</test_depend>
  <test_depend>python3-yaml</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>std_srvs</test_depend>
  <test_depend>topic_tools</test_depend>
  <test_depend>gtest</test_depend>
</package>
