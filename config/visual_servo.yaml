# snake_vision visual_servo node (nodes/visual_servo.cpp): pose tracking of the eye-in-hand camera against the part
# model and the ~servo_to action.  Read by snake_vision::loadServoNodeOptions() (include/snake_vision/
# servo_node_options.h); every key of visual_servo is required, unknown keys are errors; tracker and servo keys are
# optional (defaults in pose_tracker.h / servo_correction.h).
visual_servo:
  world_frame: odom                        # the model's frame (the capture's merged cloud): poses, targets
  tool_frame: tool0
  probe_frame: probe                       # a goal's default tip frame
  camera_frame: camera_depth_optical_frame # nominal optical frame: the hand-eye is tool0 -> it in tf (URDF)
  cloud_topic: camera/depth/points         # live clouds, tracked as they come (at most one at a time)
  model_topic: capture/merged_cloud        # latched part model from the capture node
  joint_states_topic: joint_states         # settling is judged on its velocities
  move_action: arm_motion/move_tool        # snake_msgs/MoveTool, FREE mode
  speed_scale: 1.0                         # of the arm's speed limits (a goal's 0)
  move_timeout_s: 240.0
  server_wait_s: 10.0
  settle_velocity: 0.002                   # rad/s: every joint slower than this ...
  settle_samples: 3                        # ... in this many consecutive joint states: settled
  settle_timeout_s: 20.0
  measure_frames: 3                        # good tracked frames after settling, averaged into one measurement
  measure_timeout_s: 10.0                  # without them: degraded (camera dropout or rejected views), WARN
  tf_timeout_s: 0.2
  region_radius: 0.15                      # m around the target the view must mostly see (0: no check)
  tracker:
    voxel_size: 0.0035                     # m
    max_correspondence: 0.010              # m, SPEC section 8
    coarse_correspondence: 0.040           # m, first stage from the prediction (the arm's open-loop error)
    coarse_iterations: 6
    max_iterations: 20
    refine_iterations: 8                   # point-to-plane Gauss-Newton steps after GICP
    pixel_stride: 4                        # every 4th row and column of the 1280 x 720 cloud (voxels stay full)
    min_range: 0.25                        # m, the camera's working range (SPEC section 8)
    max_range: 1.0
    min_points: 150                        # fewer live points: too_few_points (dropout, blinded)
    max_source_points: 800
    normal_neighbours: 15
    max_jump_angle_deg: 8.0                # from the prediction: jump (SPEC section 8)
    max_jump_translation: 0.050            # m
    min_overlap: 0.80                      # fraction of live points on the model: else poor_overlap
    max_fitness_rms: 0.003                 # m, plane distances: else poor_fit
    min_region_fraction: 0.30              # of the view within region_radius of the target: else off_region
    min_constraint: 0.0                    # degenerate gate off: a plate with a weld is weak along the weld too
  servo:
    standoff: 0.20                         # m back along the target's z: the camera ~0.28 m from the surface
    tolerance: 0.0008                      # m, measured probe error at the standoff that ends the loop
    angle_tolerance_deg: 0.3
    max_iterations: 3
    gain: 1.0                              # a new measurement replaces the kept correction
    max_translation: 0.050                 # m, a larger measured arm error is refused (last good kept)
    max_angle_deg: 8.0
