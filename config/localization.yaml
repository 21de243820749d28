# Monte-Carlo localisation of the base (snake_nav localization; options in
# src/snake_nav/include/snake_nav/options.h): MRPT's CMonteCarloLocalization2D with KLD-sampling, the Gaussian
# odometry motion model and the likelihood field of the map.  Keys carry their unit.  Unknown keys are errors.
localization:
  frames: {map: map, odom: odom, base: base_link}
  particles:
    min: 200
    max: 2000
    kld_bin_xy_m: 0.05
    kld_bin_yaw_deg: 2.0
  # Where the filter starts (the plant_room start: the map's origin is the base's pose when mapping began); rviz's
  # 2D Pose Estimate (initialpose) restarts it elsewhere.
  initial_pose: {x_m: 0.0, y_m: 0.0, yaw_deg: 0.0, std_xy_m: 0.10, std_yaw_deg: 5.0}
  motion:                     # std of an odometry increment (MRPT's Gaussian model)
    a1: 0.02                  # m per m travelled
    a2: 0.001                 # m per rad turned
    a3: 0.02                  # rad per m travelled
    a4: 0.02                  # rad per rad turned
    min_std_xy_m: 0.005       # floor per update
    min_std_yaw_deg: 0.2
  update:                     # a filter update after this much motion (odometry in between)
    min_distance_m: 0.05
    min_angle_deg: 2.0
    initial: 10               # updates forced after an initial pose, the base standing
  likelihood:                 # MRPT's likelihood field (Thrun) on the grid
    std_hit_m: 0.03
    max_corrs_distance_m: 0.30
    decimation: 3             # every 3rd beam: 181 of 541
    max_range_m: 15.0
  quality:                    # diagnostics
    fit_distance_m: 0.10      # a scan end point this close to an occupied cell fits
    warn_std_xy_m: 0.10
    warn_std_yaw_deg: 3.0
    warn_fitness: 0.60
  transform_tolerance_s: 0.1  # map -> odom is post-dated by this much
