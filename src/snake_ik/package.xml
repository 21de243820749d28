<?xml version="1.0"?>
<package format="2">
  <name>snake_ik</name>
  <version>0.1.0</version>
  <description>
    ROS adapter of the snake-arm IK solvers: a pluginlib base class (snake_ik::IkSolverPlugin) with a common request
    and a typed reply (snake_msgs/IkStatus values), and three plugins wrapping snake_kinematics: pseudo_inverse
    (Algorithm 2), ftl (Algorithm 3, feeds along the spine) and hybrid (Algorithm 4).
  </description>
  <maintainer email="maintainers@users.noreply.snakearmphasedarray.example">maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>pluginlib</depend>
  <depend>snake_common</depend>
  <depend>snake_kinematics</depend>
  <depend>snake_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>eigen</depend>
  <build_depend>tf2_eigen</build_depend>
  <!-- arm_motion (the arm motion server) -->
  <depend>actionlib</depend>
  <depend>diagnostic_updater</depend>
  <depend>std_srvs</depend>
  <depend>tf2_ros</depend>
  <depend>trajectory_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>snake_motion_planning</depend>
  <test_depend>rospy</test_depend>
  <test_depend>python3-numpy</test_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <snake_ik plugin="${prefix}/ik_plugins.xml"/>
  </export>
</package>
