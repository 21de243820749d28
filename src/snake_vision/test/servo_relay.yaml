# visual_servo options of the servo rostest (servo_sim.test): config/visual_servo.yaml with the live clouds taken
# from servo_test/points, which the test relays from camera/depth/points and stops relaying to cut the camera off.
visual_servo:
  world_frame: odom
  tool_frame: tool0
  probe_frame: probe
  camera_frame: camera_depth_optical_frame
  cloud_topic: servo_test/points
  model_topic: capture/merged_cloud
  joint_states_topic: joint_states
  move_action: arm_motion/move_tool
  speed_scale: 1.0
  move_timeout_s: 240.0
  server_wait_s: 10.0
  settle_velocity: 0.002
  settle_samples: 3
  settle_timeout_s: 20.0
  measure_frames: 3
  measure_timeout_s: 8.0
  tf_timeout_s: 0.2
  region_radius: 0.15
  tracker: {pixel_stride: 4, coarse_iterations: 6, max_iterations: 20, refine_iterations: 8, max_source_points: 800}
  servo: {standoff: 0.20, tolerance: 0.0008, max_iterations: 3}
