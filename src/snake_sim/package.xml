<?xml version="1.0"?>
<package format="2">
  <name>snake_sim</name>
  <version>0.1.0</version>
  <description>
    The simulated robot behind the real interfaces. CAN part: sim_can_bus (a user-space CAN bus with a
    1 Mbit/s timing model and a socketcand endpoint), the RMD-L V1.61 motor and brake-controller emulators
    (sim_motors, and a library for in-process tests) with fault injection, and the bench_can benchmark. Arm plant:
    the true arm from the true motor angles with a real cable arm's errors (library snake_sim_plant), and the
    sim_arm_plant node that hosts the motor emulators and publishes the ground truth under sim/. Instrument:
    the phased-array module emulator (sim_instrument, library snake_sim_instrument), a TCP server of snake_ut's
    instrument protocol synthesising FMC frames from the true probe pose against the scene's specimen.
  </description>
  <maintainer email="maintainers@users.noreply.snakearmphasedarray.example">maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>snake_can</depend>
  <depend>snake_common</depend>
  <depend>snake_kinematics</depend>
  <depend>yaml-cpp</depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2_ros</depend>
  <build_depend>tf2_eigen</build_depend>
  <depend>std_srvs</depend>
  <depend>diagnostic_updater</depend>
  <depend>snake_ut</depend>
  <depend>snake_world</depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
</package>
