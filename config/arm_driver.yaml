# snake_arm_driver: 24 cable motors + the feed motor + the brake controller on one CAN bus (SPEC sections 6, 7).
# Geometry and the cable drive come from config/arm.yaml; this file holds the bus, the motors and the safety limits.
driver:
  bus_uri: "sim:///tmp/snake_can.sock"   # socketcan://can0 on the robot, socketcand://HOST:PORT/can0 remote
  cycle_rate: 100.0            # Hz: one command + status exchange with every motor per cycle; joint_states rate
  bitrate: 1000000             # bit/s of the bus, for the bus-load figure in diagnostics
  realtime_priority: 30        # SCHED_FIFO priority of the control thread where permitted (0 = normal scheduling)
  reply_timeout_fraction: 0.9  # of the cycle: replies later than this count as missed
  retry_fraction: 0.75         # of the cycle: requests still unanswered then are sent once more
  max_missed_cycles: 4         # consecutive cycles without any reply -> the motor is dead -> fault (40 ms: a loaded
                               # PC holds even SCHED_FIFO threads off the CPU for up to 30 ms; docs/system.md)
  status1_per_cycle: 2         # motors whose error flags (0x9A) are read each cycle, round robin
  max_temperature: 70.0        # degC: at or above -> fault (over-temperature)
  warn_temperature: 60.0       # degC: diagnostics WARN
  command_timeout: 0.1         # s: while streaming on ~command, a gap longer than this -> fault; stream at >= 50 Hz
                               # (5 periods: rospy and a loaded PC jitter by tens of ms)
  max_motor_speed_deg: 50.0    # deg/s, motor shaft; the real arm's cap
  brake_release_delay: 0.10    # s: a motor holds position this long before its brake releases
  brake_engage_lead: 0.15      # s: a brake engages this long before its motor is switched off
  home_file: "~/.ros/snake_arm_home.yaml"    # motor angles of the zero pose, written by ~home
  cable_motor_ids: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24]
  feed:
    motor_id: 25
    metres_per_motor_rev: 0.020  # rack and pinion after the gearhead: feed travel per motor revolution
  trajectory:
    default_path_tolerance_deg: 2.0    # per joint, when a goal gives none (0)
    default_goal_tolerance_deg: 0.5
    default_goal_time_tolerance: 2.0   # s after the last point's time to reach the goal tolerance
