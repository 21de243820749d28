<?xml version="1.0"?>
<package format="2">
  <name>snake_bringup</name>
  <version>0.1.0</version>
  <description>
    The system's launch files (launch/), configuration (config/: every node's YAML, the scenes, the rviz config),
    robot description (urdf/) and operator scripts, which live at the repository root, installed together under
    share/snake_bringup so that every launch file runs from an install space as it does from the source tree.
    Run-time dependencies: everything the launch files start.
  </description>
  <maintainer email="maintainers@users.noreply.snakearmphasedarray.example">maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <!-- Nodes of the launch files. -->
  <exec_depend>snake_arm_driver</exec_depend>
  <exec_depend>snake_base_driver</exec_depend>
  <exec_depend>snake_sim</exec_depend>
  <exec_depend>snake_world</exec_depend>
  <exec_depend>snake_nav</exec_depend>
  <exec_depend>snake_ut</exec_depend>
  <exec_depend>snake_ik</exec_depend>
  <exec_depend>snake_vision</exec_depend>
  <exec_depend>snake_inspection</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>joint_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>nodelet</exec_depend>
  <!-- robot.launch's depth camera (the RealSense ROS driver; not packaged in Debian 12, see the README). -->
  <!-- Operator scripts (sim_status.py, demo_move.py, demo_acquire.py). -->
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosnode</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>snake_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
</package>
