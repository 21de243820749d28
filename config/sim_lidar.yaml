# The simulated 2-D lidar on the mobile base (snake_world sim_lidar; schema in
# src/snake_world/include/snake_world/lidar.h).  A SICK TiM5xx-class scanner: 270 deg field of view, 0.5 deg
# steps (541 beams), 15 revolutions per second, 0.05-20 m.  It ray-casts the scene from the TRUE base pose
# (sim/base_pose) times the mounting pose and publishes sensor_msgs/LaserScan on `scan` in frame `laser`
# (REP-117: +inf no return, -inf too close, NaN a lost return).  Keys carry their unit.  Unknown keys are errors.
sim_lidar:
  seed: 1                      # seed of the range noise and dropouts
  rate_hz: 15.0                # revolutions (scans) per second
  frame: laser                 # frame_id of the scans: the URDF's laser link
  # base_link -> laser: on top of the base body at its front, facing forward.  Must equal config/base.yaml
  # base.lidar (the URDF's laser_joint is generated from it; test_lidar checks the two agree).
  mount: {xyz: [0.250, 0.0, 0.305], rpy_deg: [0.0, 0.0, 0.0]}
  scan:
    angle_min_deg: -135.0      # first beam, about the laser's z axis from its x axis (forward)
    angle_max_deg: 135.0       # last beam (included)
    angle_increment_deg: 0.5
    range_min_m: 0.05
    range_max_m: 20.0
  # Range noise sigma(r) = sqrt(range_std_m^2 + (range_std_fraction * r)^2): 14 mm at 1 m, 32 mm at 3 m, 51 mm at
  # 5 m (TiM5xx: 20 mm statistical error; RPLIDAR A2: 1-2.5 % of the range).
  noise:
    enabled: true
    range_std_m: 0.010
    range_std_fraction: 0.010
    dropout_probability: 0.005 # any return is lost (NaN) with this probability
  max_incidence_deg: 85.0      # returns at a larger angle between the beam and the surface normal are lost (NaN)
