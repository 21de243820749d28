<?xml version="1.0"?>
<package format="2">
  <name>snake_common</name>
  <version>0.1.0</version>
  <description>What every package of the workspace shares: the strict YAML options reader (typed errors naming the
    file and key path), Status/Fault types, the fixed-rate control loop with cycle statistics, JointState helpers by
    joint name, CMake helpers (warnings), and the Python helpers of the rostests and scripts (waiting on state,
    poses, goals, clouds).</description>
  <maintainer email="dev@snake-inspect.example">Snake inspection developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>sensor_msgs</depend>
  <depend>yaml-cpp</depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <test_depend>rosunit</test_depend>
</package>
