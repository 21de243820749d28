# The mobile base driver (snake_base_driver; options in src/snake_base_driver/include/snake_base_driver/options.h).
# Two RMD-L wheel drives on the base's own CAN bus, speed control (0xA2).  The geometry (wheel radius, separation,
# joint names, base frame) and the velocity limits come from config/base.yaml, the file the URDF is generated
# from.  Keys carry their unit.  Unknown keys are errors.
base_driver:
  bus_uri: "sim:///tmp/snake_base_can.sock"   # the node's ~bus_uri overrides it (socketcan://can1 on the robot)
  cycle_rate_hz: 100.0          # one 0xA2 speed command (or 0x9C status read) per motor per cycle
  bitrate: 1000000              # bit/s, for the bus-load figure
  realtime_priority: 30         # SCHED_FIFO priority of the control thread where permitted (0 = normal)
  reply_timeout_fraction: 0.8   # of the period: a reply later than this counts as missed
  retry_fraction: 0.45          # of the period: what is unanswered by then is resent once
  max_missed_cycles: 3          # consecutive cycles without a reply from a motor -> fault
  max_temperature_c: 70.0       # motor temperature -> fault (the firmware trips at 80 degC)
  warn_temperature_c: 60.0
  odom_frame: odom              # REP-105; the child frame is base.frame of config/base.yaml
  cmd_timeout_s: 0.5            # no valid cmd_vel for this long -> the base ramps to a stop
  motors:
    gear_ratio: 10.0            # motor revolutions per wheel revolution
    max_speed_deg_s: 7200.0     # motor shaft; 12.6 rad/s at the wheel = 1.07 m/s: both wheels scale together
    left: {id: 1, mirrored: true}    # mounted mirrored: a positive motor speed drives the left wheel backwards
    right: {id: 2, mirrored: false}
  limits:                       # velocity limits: base.limits of config/base.yaml
    max_linear_acceleration_m_s2: 1.0
    max_angular_acceleration_rad_s2: 1.5
  odometry:
    # Each wheel's travel error has the variance wheel_travel_std^2 * |travel| (random slip, uncorrelated between
    # steps), propagated through the differential-drive motion model into the pose covariance.  With the slip of
    # config/sim_base_plant.yaml (2 % per wheel, Gauss-Markov with 10 ms correlation) a wheel travelling 5 mm per
    # 10 ms step has 0.02^2 * 0.005 m = (0.0014 m)^2 per metre, times (1 + e^-1) / (1 - e^-1) = 2.16 for the
    # correlation of consecutive steps: (0.0021 m)^2 per metre.
    wheel_travel_std_m_per_sqrt_m: 0.002
    linear_velocity_std_m_s: 0.01     # twist covariance floor (speed read-out 1 deg/s at the motor)
    angular_velocity_std_rad_s: 0.02
