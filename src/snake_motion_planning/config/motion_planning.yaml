# snake_motion_planning: world model, collision body, insertion planner and time parameterisation (issue 13).
# Read by snake_motion_planning::loadMotionPlanningOptions() (include/snake_motion_planning/options.h); every key is
# required, unknown keys are errors.  Units in the key names; _deg values are converted to radians.
motion_planning:
  world_model:                  # OctoMap filled by ray insertion (perceived world, never the scene files)
    resolution_m: 0.005         # leaf size: the 150 mm hole keeps ~140 mm free at 5 mm cells (~125 mm at 10 mm)
    max_range_m: 2.5            # rays longer than this are cut (0: unlimited)
    hit_probability: 0.7
    miss_probability: 0.4
    occupancy_threshold: 0.5
    clamping_min: 0.12
    clamping_max: 0.97
    self_filter_margin_m: 0.03  # points within link radius + this of the arm's own links are dropped
  collision:                    # the arm's links: Ø90 mm cylinders (arm.yaml link_diameter) + margin
    margin_m: 0.010
    tool_length_m: 0.072        # tool0 -> probe contact face (arm.yaml end_effector.probe), checked as a link
  insertion:
    planner: rrt_connect        # rrt_connect | rrt_star | bit_star (README: measurements)
    time_limit_s: 2.0           # the whole request, every attempt together
    attempt_time_s: 0.5         # OMPL time per attempt
    max_attempts: 8
    range_m: 0.15               # RRT extension length
    validity_resolution_m: 0.005
    workspace_margin_m: 0.35    # the search box: start and goal box grown by this
    path_clearance_m: 0.002     # extra tip-sphere radius for the chord sag of the links on a bend
    search_radius_m: 0.02       # sphere of the OMPL search (thin, so that it finds narrow openings)
    centring_radius_m: 0.06     # sideways move allowed to fit the full sphere into an opening
    min_bend_radius_m: 0.30     # spine bend radius accepted (>= 0.150 m, SPEC section 5; the +-30 deg joints bend
                                # the arm to ~0.29 m in one plane)
    planning_bend_radius_m: 0.32  # radius of the rounding arcs (the B-spline spine follows them within ~3 %)
    sample_spacing_m: 0.02      # between spine interpolation points
    lead_out_m: 0.10            # straight approach to the goal along its x axis
    lead_in_margin_m: 0.05      # straight feed-axis lead-in beyond the estimated feed travel
    goal_tolerance_m: 0.002
    ftl_step_m: 0.01            # tip travel per FTL step / waypoint
    approach_step_deg: 0.5      # joint change per waypoint of the move onto the spine
    seed: 0                     # OMPL random seed (0: OMPL's own)
    ftl:                        # Algorithm 3 (SPEC section 5 values)
      feed_gain: 1.1
      tip_tolerance_m: 2.0e-5
      intersection_tolerance_m: 2.0e-5
      max_base_iterations: 100
      max_intersection_iterations: 300
  trajectory:
    speed_scale: 1.0            # fraction of every speed limit
    motor_speed_fraction: 0.85  # of cable_drive.max_motor_speed_deg (the driver refuses above 0.9)
    feed_metres_per_motor_rev: 0.020  # arm_driver.yaml driver.feed.metres_per_motor_rev
    use_joint_velocity_cap: true      # also arm.yaml max_joint_velocity_deg
    samples_per_piece: 8
    max_iterations: 30
    min_piece_duration_s: 0.001
