<?xml version="1.0"?>
<package format="2">
  <name>snake_inspection</name>
  <version>0.1.0</version>
  <description>
    The inspection mission's analysis: TFM images placed in the specimen frame by their probe poses and compounded
    into a voxel volume, C-scan and B-scans, defect extraction (noise floor / dB threshold, 3-D connected components,
    -6 dB sizing, the frames that saw each defect), defects.json, the HTML + PNG report (ROS-free core library), and
    inspection_offline, which rebuilds all of it from a stored inspection folder without a ROS master; node
    inspection_executive serves snake_msgs/Inspect over the robot's actions.
  </description>
  <maintainer email="maintainers@users.noreply.snakearmphasedarray.example">maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>snake_common</depend>
  <depend>snake_ut</depend>
  <depend>libopencv-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>roscpp</depend>
  <depend>actionlib</depend>
  <depend>diagnostic_updater</depend>
  <depend>geometry_msgs</depend>
  <depend>move_base_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>snake_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2_ros</depend>
  <test_depend>gtest</test_depend>
  <!-- the offline tool's test synthesises frames with the instrument emulator's probe view (snake_sim) over a scene
       (snake_world) -->
  <test_depend>snake_sim</test_depend>
  <test_depend>snake_world</test_depend>
  <!-- inspection_sim.test: the mission in snake_bringup's sim.launch, its bag read back -->
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>rosbag</test_depend>
  <test_depend>python3-yaml</test_depend>
</package>
