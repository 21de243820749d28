# snake_ik arm_motion node (issue 13): IK service, spines, world model from perception, tool moves and tool paths.
# Read by snake_ik::loadArmMotionOptions() (include/snake_ik/arm_motion_options.h); every key is required, unknown
# keys are errors.  The planning core's own options are src/snake_motion_planning/config/motion_planning.yaml.
arm_motion:
  default_solver: hybrid        # pseudo_inverse | ftl | hybrid (SolveIk with an empty solver)
  world_frame: odom             # frame of the world model, planning and markers
  mount_frame: arm_mount        # the arm's mount (URDF), IK targets are solved in it
  tf_timeout_s: 0.5             # longest wait for a transform
  joint_state_timeout_s: 1.0    # joint_states older than this: the current configuration is unknown
  spine_rate_hz: 2.0            # current spine + markers
  world:
    camera_topic: camera/depth/points
    point_stride: 16            # every n-th point of a camera cloud goes into the OctoMap (ray insertion cost)
    max_point_range_m: 1.0      # camera points farther than this are dropped (long rays at 5 mm cells cost seconds);
                                # 0: keep all.  The insertion needs the wall and what is behind the hole.
    capture_timeout_s: 60.0     # ~capture_world waits this long for a camera cloud and its insertion
    auto_capture: false         # true: insert a camera cloud every auto_capture_period_s while the arm stands
    auto_capture_period_s: 5.0
    publish_period_s: 1.0       # occupied cells (PointCloud2 + markers) when the model changed
  move:
    driver_action: snake_arm_driver/follow_joint_trajectory
    halt_service: snake_arm_driver/halt
    init_service: snake_arm_driver/init
    server_wait_s: 5.0          # for the driver's action server
    joint_step_deg: 1.0         # joint-space interpolation step of free / keep_spine moves
    goal_time_tolerance_s: 2.0
    feedback_rate_hz: 10.0
    reenable_after_halt: true   # a goal after a preemption calls the driver's init (halt leaves it disabled)
  tool_path:
    step_m: 0.002               # pose interpolation step between plan points (IK per step)
    max_joint_step_deg: 5.0     # a larger change of any joint between steps is a joint jump (reported); the
                                # 100 mm arc on the pipe (68 deg of tool rotation) needs 3.9 deg per 2 mm step
    samples_per_piece: 4        # FK samples of the commanded Hermite path per piece for the deviation
