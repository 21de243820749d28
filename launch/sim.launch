<?xml version="1.0"?>
<!-- The embedded default: the whole robot simulated behind the interfaces the hardware uses.
     sim_can_bus (user-space CAN bus, 1 Mbit/s timing) + sim_arm_plant (24 cable motors, feed motor, brakes speaking
     RMD-L V1.61, and the arm plant with its error sources) + the real snake_arm_driver on that bus +
     robot_state_publisher + the world (scene, ray-cast depth camera, 2-D lidar, instrument; the collision monitor
     where asked).  On a second bus the mobile base: sim_base_plant (two wheel drives, differential drive with slip)
     and the real snake_base_driver, whose wheel odometry is odom -> base_link.  Ground truth: odom -> sim/base_link
     -> sim/arm_mount -> sim/... -->
<launch>
  <arg name="headless" default="true" doc="No windows at all (CI, the industrial PC over ssh). Overrides rviz."/>
  <arg name="rviz" default="false" doc="Open rviz with config/snake.rviz (ignored when headless is true)."/>
  <arg name="output_dir" default="$(env HOME)/.ros/snake_sim" doc="Directory for recorded data of this run."/>
  <arg name="scene" default="plate_behind_wall"
       doc="Scene: config/scenes/NAME.yaml (plate_behind_wall, pipe_girth_weld, plant_room: a floor plan)."/>
  <arg name="world" default="true" doc="Run the world simulation (depth camera, lidar, instrument, collision monitor)."/>
  <arg name="lidar" default="true" doc="Run the base's simulated 2-D lidar (scan, frame laser) in the world."/>
  <arg name="camera_decimation" default="1"
       doc="Depth image decimation of the simulated camera: 1 = 1280x720 (the D435's), 8 = 160x90 (scripts/record_capture_bag.sh: a small bag)."/>
  <arg name="lidar_fail" default="false"
       doc="Fault injection: start with the lidar lost (no scans; sim_lidar/fail std_srvs/SetBool switches it)."/>
  <arg name="collision_monitor" default="false"
       doc="Run the world's collision monitor (sim/collisions, a test-only node: about a third of a core at 20 Hz)."/>
  <arg name="collision_rate" default="20.0" doc="Largest collision check rate (Hz) when the monitor runs."/>
  <arg name="bus_socket" default="/tmp/snake_can.sock" doc="Unix socket of the arm's simulated CAN bus."/>
  <arg name="base_bus_socket" default="/tmp/snake_base_can.sock" doc="Unix socket of the base's simulated CAN bus."/>
  <arg name="frame_loss" default="0.0" doc="Fault injection: probability that each CAN request or reply is lost."/>
  <arg name="base_start_pose" default="0 0 0"
       doc="TRUE start pose of the base in odom, &quot;x y yaw_deg&quot; (tests, benches: displaced starts; the product is not told, its odometry starts at 0)."/>
  <arg name="auto_init" default="true" doc="Run the driver's start-up check and enable the arm once the bus is up."/>
  <arg name="instrument_port" default="5600"
       doc="TCP port of the simulated phased-array instrument, the one ut_imaging connects to (the robot's: 5600); 0: the emulator takes a free port and ut_imaging is not started (runs that do not image, e.g. the navigation and motion tests)."/>
  <arg name="navigation" default="false"
       doc="Run the base's localisation on a map (navigation.launch: map, tf map -> odom, localization/pose)."/>
  <arg name="map" default="$(dirname)/../config/maps/$(arg scene).yaml"
       doc="Map YAML the localisation uses when navigation is true (config/maps/plant_room.yaml for plant_room)."/>
  <arg name="mapping" default="false"
       doc="Run the ICP-SLAM mapper instead (mapping.launch: builds map from scan + odometry, saves map_file)."/>
  <arg name="map_file" default="$(env HOME)/.ros/snake_map.yaml"
       doc="Where the mapper saves its map (YAML + PGM) when mapping is true."/>

  <arg name="motion" default="true"
       doc="Run the arm motion server (snake_ik motion.launch: ~solve_ik, spines, world model, ~move_tool, ~follow_tool_path)."/>
  <arg name="vision" default="false"
       doc="Run perception (snake_vision vision.launch: capture/capture_scene, merged cloud, part surface, scan plan; needs motion)."/>
  <arg name="vision_capture_config" default="$(dirname)/../config/vision_capture.yaml"
       doc="Capture options when vision is true: views, part box, scan region (the shipped file: plate_behind_wall)."/>
  <arg name="vision_config" default="$(dirname)/../config/vision.yaml"
       doc="Perception options when vision is true: registration, segmentation, surface (plane or cylinder), scan plan."/>
  <arg name="inspection" default="false"
       doc="Run the inspection mission (snake_inspection inspection.launch: inspection_executive/inspect; needs motion, vision and the instrument)."/>
  <arg name="inspection_config" default="$(dirname)/../config/inspection_mission.yaml"
       doc="The mission's options when inspection is true (stages, standoffs, retries, names, base goal, speeds, output)."/>
  <arg name="analysis_config" default="$(dirname)/../config/inspection_analysis.yaml"
       doc="The inspection's analysis settings (volume, depth range, detection, figures); config/inspection_analysis_pipe.yaml for pipe_girth_weld's 11 mm wall."/>
  <arg name="servo" default="false"
       doc="Run the visual servo (snake_vision servo.launch: visual_servo/servo_to, measured camera/tool0/probe poses; needs motion and vision)."/>

  <param name="/sim/output_dir" value="$(arg output_dir)"/>
  <param name="/sim/scene" value="$(arg scene)"/>

  <node name="sim_can_bus" pkg="snake_sim" type="sim_can_bus" output="log" required="true"
        args="--socket $(arg bus_socket) --realtime-priority 20"/>
  <!-- The 25 motor emulators and the brakes (in-process) plus the arm plant: true joint angles from the true motor
       angles through the cable model with the error sources of a real cable arm (zero offsets, link lengths,
       cable stretch under gravity and payload, backlash).  Ground truth only under sim/.  It joins the bus once
       the bus exists (respawned until then). -->
  <node name="sim_arm_plant" pkg="snake_sim" type="sim_arm_plant" output="log" respawn="true" respawn_delay="0.5">
    <param name="bus_uri" value="sim://$(arg bus_socket)"/>
    <param name="motors_config" value="$(dirname)/../config/sim_motors.yaml"/>
    <param name="plant_config" value="$(dirname)/../config/sim_arm_plant.yaml"/>
    <param name="arm_config" value="$(dirname)/../config/arm.yaml"/>
    <param name="frame_loss" value="$(arg frame_loss)"/>
    <param name="mount_frame" value="sim/arm_mount"/>
    <!-- Real motors are separate hardware: their emulators' thread runs SCHED_FIFO like the bus, or CPU load makes
         live motors look dead to the driver (normal scheduling with a warning where not permitted). -->
    <param name="realtime_priority" value="20"/>
  </node>

  <!-- The mobile base on its own bus: two wheel drives (RMD speed control 0xA2) and the differential-drive plant
       with wheel slip; true pose under sim/ (odom -> sim/base_link), and the true arm mount sim/base_link ->
       sim/arm_mount from arm.yaml (the URDF's base_link -> arm_mount), under which the arm plant hangs the true arm.
       The base driver commands the wheels from cmd_vel and publishes the estimate odom -> base_link (wheel
       odometry), odom, and the wheel joints on joint_states (robot_state_publisher merges them by name with the
       arm driver's). -->
  <node name="sim_base_can_bus" pkg="snake_sim" type="sim_can_bus" output="log" required="true"
        args="--socket $(arg base_bus_socket) --realtime-priority 20"/>
  <node name="sim_base_plant" pkg="snake_sim" type="sim_base_plant" output="log" respawn="true" respawn_delay="0.5">
    <param name="bus_uri" value="sim://$(arg base_bus_socket)"/>
    <param name="motors_config" value="$(dirname)/../config/sim_motors.yaml"/>
    <param name="plant_config" value="$(dirname)/../config/sim_base_plant.yaml"/>
    <param name="start_pose" value="$(arg base_start_pose)"/>
    <param name="arm_config" value="$(dirname)/../config/arm.yaml"/>
    <param name="mount_frame" value="sim/arm_mount"/>
    <param name="realtime_priority" value="20"/>
  </node>
  <node name="base_driver" pkg="snake_base_driver" type="base_driver" output="log">
    <param name="driver_config" value="$(dirname)/../config/base_driver.yaml"/>
    <param name="base_config" value="$(dirname)/../config/base.yaml"/>
    <param name="bus_uri" value="sim://$(arg base_bus_socket)"/>
  </node>

  <node name="snake_arm_driver" pkg="snake_arm_driver" type="snake_arm_driver_node" output="log">
    <param name="driver_config" value="$(dirname)/../config/arm_driver.yaml"/>
    <param name="arm_config" value="$(dirname)/../config/arm.yaml"/>
    <param name="bus_uri" value="sim://$(arg bus_socket)"/>
    <param name="auto_init" value="$(arg auto_init)"/>
    <param name="home_at_init" value="true"/>  <!-- the simulated arm starts at its true zero pose -->
  </node>

  <include file="$(dirname)/description.launch">
    <arg name="joint_states" value="false"/>
    <arg name="rviz" value="$(eval arg('rviz') and not arg('headless'))"/>
  </include>

  <!-- The world sees the TRUE arm on the TRUE base: the camera renders from the plant's camera pose (plus its
       hand-eye error), the collision monitor checks the true arm (tf sim/snake_link_0..16, sim/tool0 under
       odom -> sim/base_link -> sim/arm_mount: sag, cable stretch and backlash included). -->
  <param if="$(arg world)" name="/collision_monitor/base_frame" value="sim/base_link"/>
  <include if="$(arg world)" file="$(dirname)/world.launch">
    <arg name="scene" value="$(dirname)/../config/scenes/$(arg scene).yaml"/>
    <arg name="camera_frame" value="sim/camera_depth_optical_frame"/>
    <arg name="instrument_port" value="$(arg instrument_port)"/>
    <arg name="collision_monitor" value="$(arg collision_monitor)"/>
    <arg name="collision_rate" value="$(arg collision_rate)"/>
    <arg name="lidar" value="$(arg lidar)"/>
    <arg name="decimation" value="$(arg camera_decimation)"/>
    <arg name="lidar_fail" value="$(arg lidar_fail)"/>
    <!-- Safety is judged on the truth: the collision monitor checks the plant's true arm frames. -->
    <arg name="arm_frames_prefix" value="sim/"/>
  </include>

  <!-- Base navigation on the map (the product nodes read scan, odom and tf only, never sim/). -->
  <include if="$(arg navigation)" file="$(dirname)/navigation.launch">
    <arg name="map" value="$(arg map)"/>
  </include>
  <include if="$(arg mapping)" file="$(dirname)/mapping.launch">
    <arg name="map_file" value="$(arg map_file)"/>
  </include>

  <!-- The arm motion server: IK, spines, the world model from the camera, tool moves and paths through the driver. -->
  <include if="$(arg motion)" file="$(find snake_ik)/launch/motion.launch">
    <arg name="arm_config" value="$(dirname)/../config/arm.yaml"/>
  </include>

  <!-- Perception: multi-view capture through the motion server, registration, part model and scan plan. -->
  <include if="$(arg vision)" file="$(find snake_vision)/launch/vision.launch">
    <arg name="config" value="$(arg vision_capture_config)"/>
    <arg name="vision_config" value="$(arg vision_config)"/>
    <arg name="output_dir" value="$(arg output_dir)/vision"/>
  </include>

  <!-- The inspection mission: Inspect action over navigation, capture, the motion server and ut_imaging. -->
  <include if="$(arg inspection)" file="$(find snake_inspection)/launch/inspection.launch">
    <arg name="config" value="$(arg inspection_config)"/>
    <arg name="analysis_config" value="$(arg analysis_config)"/>
    <arg name="output_dir" value="$(arg output_dir)/inspection"/>
    <arg name="ut_storage_directory" value="$(arg output_dir)/ut"/>
  </include>

  <!-- Visual servo: live clouds tracked against the part model, the probe brought to targets closed loop. -->
  <include if="$(arg servo)" file="$(find snake_vision)/launch/servo.launch">
    <arg name="config" value="$(dirname)/../config/visual_servo.yaml"/>
  </include>

  <!-- Ultrasonic imaging: the real ut_imaging node on world.launch's sim_instrument (TCP, port 5600): ~acquire
       triggers one FMC frame, forms the TFM image and publishes it with the probe pose from tf (odom <- probe);
       stored runs (one MFMC file each) go to output_dir/ut. -->
  <node name="ut_imaging" pkg="snake_ut" type="ut_imaging" output="log" if="$(eval arg('instrument_port') != 0)">
    <param name="config" value="$(dirname)/../config/ut_imaging.yaml"/>
    <param name="storage_directory" value="$(arg output_dir)/ut"/>
    <param name="port" value="$(arg instrument_port)"/>
  </node>
</launch>
