<?xml version="1.0"?>
<!-- The simulated world (snake_world): the ray-cast depth camera, the base's ray-cast 2-D lidar and the arm collision
     monitor for one scene, and the phased-array instrument emulator (snake_sim sim_instrument: TCP server of the instrument protocol, FMC
     frames synthesised from the TRUE probe pose in tf against the scene's specimen).
     Needs tf (odom -> ... -> camera_depth_optical_frame, odom -> base_link), joint_states and the true base pose
     sim/base_pose from the rest of the simulation; publishes camera/depth/points, camera/depth/camera_info, scan
     (LaserScan in frame laser) and, for tests and rviz only, sim/...  -->
<launch>
  <arg name="scene" default="$(dirname)/../config/scenes/plate_behind_wall.yaml"
       doc="Scene YAML (config/scenes/plate_behind_wall.yaml or pipe_girth_weld.yaml); its frame is the fixed frame."/>
  <arg name="arm_yaml" default="$(dirname)/../config/arm.yaml" doc="Arm geometry for the collision monitor's FK."/>
  <arg name="fixed_frame" default="odom" doc="Frame the scene is given in (must equal the scene file's frame)."/>
  <arg name="camera_frame" default="camera_depth_optical_frame"
       doc="Optical frame looked up in tf to render from (sim.launch: the plant's true sim/camera_depth_optical_frame)."/>
  <arg name="camera_output_frame" default="camera_depth_optical_frame"
       doc="Frame the clouds, images and camera_info are stamped in: the product's nominal optical frame, never a sim/ one."/>
  <arg name="camera_rate" default="10.0" doc="Depth frames per second (Hz)."/>
  <arg name="decimation" default="1" doc="Image decimation: 1 = 1280x720, 2 = 640x360, ..."/>
  <arg name="camera_threads" default="2" doc="Ray-casting threads (over image rows)."/>
  <arg name="noise" default="true" doc="Apply the D435 depth noise and grazing-angle dropouts."/>
  <arg name="seed" default="1" doc="Seed of the camera noise (same seed, same frames)."/>
  <arg name="hand_eye_error_xyz" default="[0.0012, -0.0012, 0.0012]"
       doc="True minus nominal camera position, m, in the optical frame (about 2 mm by default)."/>
  <arg name="hand_eye_error_rpy_deg" default="[0.17, -0.17, 0.17]"
       doc="True minus nominal camera rotation, roll pitch yaw in deg, optical frame (about 0.3 deg by default)."/>
  <arg name="lidar" default="true" doc="Run the base's 2-D lidar (sim_lidar: LaserScan on scan, frame laser)."/>
  <arg name="lidar_config" default="$(dirname)/../config/sim_lidar.yaml"
       doc="Lidar options: rate, beams, range limits, mounting pose, range noise and dropouts."/>
  <arg name="lidar_fail" default="false"
       doc="Fault injection: start with the lidar lost (no scans; sim_lidar/fail std_srvs/SetBool switches it)."/>
  <arg name="base_pose_topic" default="sim/base_pose"
       doc="TRUE base pose (PoseStamped in the scene's frame) the lidar scans from: the base plant's truth."/>
  <arg name="collision_monitor" default="true" doc="Run the collision monitor (test-only: sim/collisions)."/>
  <arg name="collision_rate" default="20.0"
       doc="Largest collision check rate (Hz); checks run on new joint_states (or new true arm frames)."/>
  <arg name="arm_frames_prefix" default=""
       doc="Empty: the collision monitor places the arm by FK of joint_states. 'sim/' (sim.launch): through the simulated true arm's tf frames sim/snake_link_0..16, sim/tool0 (the plant's errors included)."/>

  <arg name="instrument" default="true" doc="Run the phased-array instrument emulator (sim_instrument, TCP server)."/>
  <arg name="instrument_port" default="5600"
       doc="TCP port of the instrument emulator (0: any free port, see ~bound_port)."/>
  <arg name="instrument_config" default="$(dirname)/../config/sim_instrument.yaml"
       doc="Instrument emulator options: server, limits, timing, probe/specimen geometry, faults."/>
  <arg name="probe_frame" default="sim/probe"
       doc="TRUE probe frame (contact face centre, z into the part, x along the row) the emulator looks up in tf."/>

  <node pkg="snake_world" type="sim_camera" name="sim_camera" output="screen" required="false">
    <param name="scene" value="$(arg scene)"/>
    <param name="fixed_frame" value="$(arg fixed_frame)"/>
    <param name="camera_frame" value="$(arg camera_frame)"/>
    <param name="output_frame" value="$(arg camera_output_frame)"/>
    <param name="rate" value="$(arg camera_rate)"/>
    <param name="decimation" value="$(arg decimation)"/>
    <param name="threads" value="$(arg camera_threads)"/>
    <param name="noise" value="$(arg noise)"/>
    <param name="seed" value="$(arg seed)"/>
    <rosparam param="hand_eye_error_xyz" subst_value="true">$(arg hand_eye_error_xyz)</rosparam>
    <rosparam param="hand_eye_error_rpy_deg" subst_value="true">$(arg hand_eye_error_rpy_deg)</rosparam>
  </node>

  <!-- The lidar scans from the TRUE base pose (a simulator node may read sim/); robot_state_publisher gives
       base_link -> laser from the URDF, at the mounting pose of lidar_config. -->
  <node if="$(arg lidar)" pkg="snake_world" type="sim_lidar" name="sim_lidar" output="screen">
    <param name="scene" value="$(arg scene)"/>
    <param name="config" value="$(arg lidar_config)"/>
    <param name="pose_topic" value="$(arg base_pose_topic)"/>
    <param name="fail" value="$(arg lidar_fail)"/>
  </node>

  <node if="$(arg collision_monitor)" pkg="snake_world" type="collision_monitor" name="collision_monitor"
        output="screen">
    <param name="scene" value="$(arg scene)"/>
    <param name="arm_yaml" value="$(arg arm_yaml)"/>
    <param name="fixed_frame" value="$(arg fixed_frame)"/>
    <param name="rate" value="$(arg collision_rate)"/>
    <param name="arm_frames_prefix" value="$(arg arm_frames_prefix)"/>
  </node>

  <node if="$(arg instrument)" pkg="snake_sim" type="sim_instrument" name="sim_instrument" output="screen">
    <param name="config" value="$(arg instrument_config)"/>
    <param name="port" value="$(arg instrument_port)"/>
    <param name="scene" value="$(arg scene)"/>
    <param name="probe_config" value="$(dirname)/../config/probe_5l64.yaml"/>
    <param name="tfm_config" value="$(dirname)/../config/tfm.yaml"/>
    <param name="probe_frame" value="$(arg probe_frame)"/>
  </node>
</launch>
