<?xml version="1.0"?>
<!-- The robot's PC: the same drivers and nodes as sim.launch on the real hardware, no simulator.
     The arm (24 cable motors, the feed motor and the brake controller) on SocketCAN arm_can, the mobile base's two
     wheel drives on SocketCAN base_can, robot_state_publisher on both drivers' joint_states, the eye-in-hand
     RealSense D435 through the RealSense ROS driver (realsense2_camera: not packaged in Debian 12, README
     "Deployment" says how to install it) publishing the topics the simulated camera publishes
     (camera/depth/points, camera/depth/camera_info), and ut_imaging on the phased-array instrument at
     instrument_host:instrument_port.  The CAN interfaces must be up at 1 Mbit/s first
     (ip link set can0 up type can bitrate 1000000). -->
<launch>
  <arg name="arm_can" default="can0"
       doc="SocketCAN interface of the arm's bus (24 cable motors, feed motor, brake controller; 1 Mbit/s)."/>
  <arg name="base_can" default="can1" doc="SocketCAN interface of the mobile base's bus (the two wheel drives)."/>
  <arg name="instrument_host" default="192.168.1.10"
       doc="Network address of the phased-array instrument (Gigabit Ethernet): set it to your module's."/>
  <arg name="instrument_port" default="5600" doc="TCP port of the instrument's protocol server."/>
  <arg name="output_dir" default="$(env HOME)/.ros/snake_robot"
       doc="Directory for recorded data of this run (ut/: one MFMC file per stored acquisition run)."/>
  <arg name="auto_init" default="false"
       doc="Run the arm driver's start-up check and enable the arm as soon as its bus answers. Off by default on the robot: call ~init (std_srvs/Trigger) once the arm is clear."/>
  <arg name="camera" default="true"
       doc="Start the RealSense depth camera (needs the realsense2_camera ROS driver; false where it is not installed)."/>
  <arg name="camera_serial" default="" doc="Serial number of the D435 to open (empty: the first one found)."/>
  <arg name="depth_width" default="1280" doc="Depth image width, pixels (the simulated camera's: 1280)."/>
  <arg name="depth_height" default="720" doc="Depth image height, pixels (the simulated camera's: 720)."/>
  <arg name="depth_fps" default="15" doc="Depth frames per second (D435 at 1280 x 720: 6, 15 or 30)."/>
  <arg name="rviz" default="false" doc="Open rviz with config/snake.rviz (needs a display)."/>

  <node name="snake_arm_driver" pkg="snake_arm_driver" type="snake_arm_driver_node" output="log">
    <param name="driver_config" value="$(dirname)/../config/arm_driver.yaml"/>
    <param name="arm_config" value="$(dirname)/../config/arm.yaml"/>
    <param name="bus_uri" value="socketcan://$(arg arm_can)"/>
    <param name="auto_init" value="$(arg auto_init)"/>
  </node>

  <!-- Commands the wheels from cmd_vel; wheel odometry odom -> base_link, odom, the wheel joints on joint_states. -->
  <node name="base_driver" pkg="snake_base_driver" type="base_driver" output="log">
    <param name="driver_config" value="$(dirname)/../config/base_driver.yaml"/>
    <param name="base_config" value="$(dirname)/../config/base.yaml"/>
    <param name="bus_uri" value="socketcan://$(arg base_can)"/>
  </node>

  <include file="$(dirname)/description.launch">
    <arg name="joint_states" value="false"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>

  <!-- The RealSense ROS 1 driver is a nodelet (realsense2_camera/RealSenseNodeFactory), run here in a process of its
       own.  Its tf is off: the URDF holds the calibrated tool0 -> camera_link -> camera_depth_optical_frame, and the
       driver's frame names are set to the URDF's.  Depth only, with its point cloud filter; the cloud is renamed to
       the simulated camera's topic (the driver publishes camera/depth/camera_info under that name already). -->
  <group if="$(arg camera)" ns="camera">
    <node name="realsense2_camera" pkg="nodelet" type="nodelet" args="standalone realsense2_camera/RealSenseNodeFactory"
          output="log" respawn="true" respawn_delay="2.0">
      <param name="serial_no" value="$(arg camera_serial)"/>
      <param name="enable_depth" value="true"/>
      <param name="enable_color" value="false"/>
      <param name="enable_infra1" value="false"/>
      <param name="enable_infra2" value="false"/>
      <param name="depth_width" value="$(arg depth_width)"/>
      <param name="depth_height" value="$(arg depth_height)"/>
      <param name="depth_fps" value="$(arg depth_fps)"/>
      <param name="filters" value="pointcloud"/>
      <param name="pointcloud_texture_stream" value="RS2_STREAM_ANY"/>
      <param name="publish_tf" value="false"/>
      <param name="tf_prefix" value="camera"/>
      <param name="base_frame_id" value="camera_link"/>
      <param name="depth_optical_frame_id" value="camera_depth_optical_frame"/>
      <remap from="depth/color/points" to="depth/points"/>
    </node>
  </group>

  <!-- Ultrasonic imaging on the real module: ~acquire triggers one FMC frame, forms the TFM image and publishes it
       with the probe pose from tf (odom <- probe); stored runs go to output_dir/ut. -->
  <node name="ut_imaging" pkg="snake_ut" type="ut_imaging" output="log">
    <param name="config" value="$(dirname)/../config/ut_imaging.yaml"/>
    <param name="host" value="$(arg instrument_host)"/>
    <param name="port" value="$(arg instrument_port)"/>
    <param name="storage_directory" value="$(arg output_dir)/ut"/>
  </node>
</launch>
