# The ICP-SLAM mapper (snake_nav slam_mapper; options in src/snake_nav/include/snake_nav/options.h): MRPT's
# CMetricMapBuilderICP matches each scan against the point map built so far (odometry as the prior) and inserts
# keyframes into an occupancy grid.  Keys carry their unit.  Unknown keys are errors.
mapping:
  frames: {map: map, odom: odom, base: base_link}
  resolution_m: 0.025         # grid cell
  max_range_m: 6.0            # longest range matched and inserted (the lidar reaches 20 m; its noise is 1 % of r)
  insertion:                  # a keyframe (scan inserted into the maps) after this much motion
    distance_m: 0.10
    angle_deg: 5.0
  match:                      # an ICP match after this much motion (dead reckoning in between)
    distance_m: 0.02
    angle_deg: 1.0
  icp:
    min_goodness: 0.40        # a match with a lower ICP goodness is refused (odometry kept)
    max_iterations: 80
    threshold_distance_m: 0.30   # initial pairing distance, shrunk as ICP converges
    threshold_angle_deg: 5.0
  publish_period_s: 2.0       # `map` republished (latched) at most this often
