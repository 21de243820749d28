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
    # ~capture_world: a cloud from where the arm stands (at the start pose the camera is ~0.1 m from the wall of
    # plate_behind_wall, inside its 0.25 m minimum range: it sees through the hole, not the wall around it), then
    # one from each view below (a free joint move there, checked against the model so far), then back.
    capture_at_current: true
    capture_settle_s: 1.0       # a view's cloud must be stamped this long after its move ended
    capture_speed_scale: 1.0
    capture_views:
      # The arm curled down and its tip turned up: the camera ~0.2 m back and ~0.37 m below where it starts, looking
      # up at the region the straight arm points at, from 0.37-0.61 m (a hole 0.1-0.2 m ahead of the tool, up to
      # 0.22 m to either side: the rim all round inside the 87 x 58 deg field of view).
      - name: below
        feed_m: 0.0
        joints_deg: [0.0, -27.9, 0.0, -9.0, 0.0, -4.3, 0.0, 3.4, 0.0, 10.2, 0.0, 18.1, 0.0, 22.4, 0.0, 25.1]
  move:
    driver_action: snake_arm_driver/follow_joint_trajectory
    halt_service: snake_arm_driver/halt
    init_service: snake_arm_driver/init
    server_wait_s: 5.0          # for the driver's action server
    joint_step_deg: 1.0         # joint-space interpolation step of free / keep_spine moves
    goal_time_tolerance_s: 2.0
    feedback_rate_hz: 10.0
    reenable_after_halt: true   # a goal after a preemption calls the driver's init (halt leaves it disabled)
    max_check_step_m: 0.005     # free / keep_spine motions: checked against the world model (links + margin)
                                # whenever a link end moved this far (half the collision margin)
  tool_path:
    step_m: 0.002               # pose interpolation step between plan points (IK per step)
    max_joint_step_deg: 5.0     # a larger change of any joint between steps is a joint jump (reported); the
                                # 100 mm arc on the pipe (68 deg of tool rotation) needs 3.9 deg per 2 mm step
    samples_per_piece: 4        # FK samples of the commanded Hermite path per piece for the deviation
