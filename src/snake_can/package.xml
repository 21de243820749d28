<?xml version="1.0"?>
<package format="2">
  <name>snake_can</name>
  <version>0.1.0</version>
  <description>
    ROS-free CAN layer of the snake arm: a CanBus interface with SocketCAN, simulated-bus (sim://) and
    socketcand backends picked by URI, the CAN 2.0A bit-length / timing model, and the codecs of the
    MyActuator RMD-L V1.61 motor protocol and of the arm's brake controller.
  </description>
  <maintainer email="maintainers@users.noreply.snakearmphasedarray.example">maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <!-- CMake only: snake_common_warnings() -->
  <build_depend>snake_common</build_depend>
  <test_depend>gtest</test_depend>
</package>
