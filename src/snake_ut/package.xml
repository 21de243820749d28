<?xml version="1.0"?>
<package format="2">
  <name>snake_ut</name>
  <version>0.1.0</version>
  <description>
    Phased-array ultrasonic imaging core (no roscpp): probe, wedge and specimen models, FMC container,
    analytic-signal processing (FFTW), a multi-threaded TFM engine with Fermat refraction, and an FMC
    forward model for the instrument emulator.
  </description>
  <maintainer email="dev@example.com">snake-arm developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>yaml-cpp</depend>
  <build_depend>fftw3</build_depend>
  <exec_depend>fftw3</exec_depend>
  <depend>hdf5</depend>
  <depend>libpng-dev</depend>
  <test_depend>gtest</test_depend>
</package>
