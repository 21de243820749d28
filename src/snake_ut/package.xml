<?xml version="1.0"?>
<package format="2">
  <name>snake_ut</name>
  <version>0.1.0</version>
  <description>
    Phased-array ultrasonic imaging core (no roscpp): probe, wedge and specimen models, FMC container,
    analytic-signal processing (FFTW), a multi-threaded TFM engine with Fermat refraction, and an FMC
    forward model for the instrument emulator; the ut_imaging node (instrument client, TFM images, storage).
  </description>
  <maintainer email="dev@example.com">snake-arm developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>snake_common</depend>
  <depend>yaml-cpp</depend>
  <build_depend>fftw3</build_depend>
  <exec_depend>fftw3</exec_depend>
  <depend>hdf5</depend>
  <depend>libpng-dev</depend>
  <!-- the ut_imaging node only (the core library links none of them) -->
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>diagnostic_updater</depend>
  <depend>snake_msgs</depend>
  <test_depend>gtest</test_depend>
  <!-- test/mfmc_h5py.py, the independent MFMC writer and checker of the cross-tool tests -->
  <test_depend>python3-h5py</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>rostest</test_depend>
</package>
