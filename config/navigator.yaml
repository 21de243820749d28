# Base navigation (snake_nav navigator; options in src/snake_nav/include/snake_nav/navigator_options.h): the
# move_base action server.  Global plan on the map inflated by the robot's radius + margin (A* of the Boost Graph
# Library with a clearance cost, shortcut), pure-pursuit control to cmd_vel within the base's limits (SPEC section 2:
# v <= 1.0 m/s, w <= 1.0 rad/s), slowing and stopping for what the live scan sees ahead, re-planning a blocked path,
# and docking at the work pose on the local geometry.  Keys carry their unit.  Unknown keys are errors.
navigator:
  frames: {map: map, odom: odom, base: base_link}
  control_rate_hz: 20.0
  scan_timeout_s: 0.5           # no scan for this long: base stopped, ERROR on /diagnostics, goal aborted
  pose_timeout_s: 0.5           # tf map -> base_link older than this: base stopped
  goal_timeout_s: 300.0
  max_replans: 10               # re-plans around blocked paths per goal
  blocked_wait_s: 0.5           # stopped this long before re-planning around a blocked path
  # A motion command that leaves the odometry within distance_m / angle_deg for timeout_s (a base driver fault, a
  # stuck wheel) aborts the goal with that reason.
  stall: {timeout_s: 4.0, distance_m: 0.003, angle_deg: 0.3}
  warn_std_xy_m: 0.10           # localisation spread (localization/pose covariance) above which diagnostics WARN
  planner:
    robot_radius_m: 0.414       # circumscribed radius of the 660 x 500 mm footprint (config/base.yaml)
    inflation_margin_m: 0.06    # the doorway (1.2 m) leaves 0.25 m of centre line width
    cost_distance_m: 0.6        # clearance cost falls to zero this far beyond the inflation
    cost_weight: 4.0
    unknown_is_obstacle: true
    occupied_threshold: 50
  controller:
    max_linear_m_s: 0.5
    max_angular_rad_s: 0.8
    linear_deceleration_m_s2: 0.4
    min_linear_m_s: 0.03
    lookahead_m: 0.6
    rotate_in_place_deg: 35.0
    heading_gain: 1.5
    xy_tolerance_m: 0.05        # goal tolerances without docking
    yaw_tolerance_deg: 2.0
    footprint: {front_m: 0.33, half_width_m: 0.25}
    stop_distance_m: 0.15       # free space ahead of the front edge below which the base stops
    slow_distance_m: 0.8        # ... below which the speed scales down linearly
    blocked: {distance_m: 2.0, margin_m: 0.0, points: 4}
  # Docking: a goal within capture_radius_m / capture_yaw_deg of dock_pose ends by registering the scan against the
  # local geometry (segments, in the dock frame = the work pose: x towards the part's wall) and servoing the base to
  # the dock frame's origin by turn - drive - turn moves on the wheel odometry, each checked by the averaged
  # registration.  plant_room: the part's wall face (x = 4.44 m in the scene) and the partition's north face
  # (y = 2.05 m); the work pose (3.0, 4.3, 0) puts the arm's axis through the hole.
  docking:
    enabled: true
    dock_pose: {x_m: 3.0, y_m: 4.3, yaw_deg: 0.0}
    capture_radius_m: 0.3
    capture_yaw_deg: 20.0
    segments:
      - {name: part_wall_face, a_m: [1.44, -0.6], b_m: [1.44, 0.6]}
      - {name: partition_north_face, a_m: [-2.8, -2.25], b_m: [4.0, -2.25]}
    gate_initial_m: 0.30
    gate_final_m: 0.06
    segment_extension_m: 0.02
    iterations: 15
    min_points_per_segment: 20
    min_segments: 2
    max_range_m: 6.0
    average_scans: 15           # 1 s of scans averaged standing before each decision
    xy_tolerance_m: 0.002       # the servo's targets (the acceptance is 5 mm / 0.2 deg against the truth)
    yaw_tolerance_deg: 0.08
    max_moves: 8
    max_correction_m: 0.6       # a registration farther than this from the dock is refused
    move_linear_m_s: 0.08
    move_angular_rad_s: 0.25
    odom_xy_tolerance_m: 0.0005
    odom_yaw_tolerance_deg: 0.02
