# The simulated mobile base plant (snake_sim sim_base_plant; options in
# src/snake_sim/include/snake_sim/plant/base_plant.h).  A differential drive fed by two emulated RMD-L wheel drives
# (0xA2 speed control) on the base's own simulated CAN bus.  The TRUE planar pose (x, y, yaw in odom) is integrated
# exactly (arc per step) from the emulated motors' true speeds, with wheel slip noise; it is published only under
# sim/.  Keys carry their unit.  Unknown keys are errors.
sim_base_plant:
  seed: 1                      # seed of the slip noise
  rate_hz: 100.0               # update and publish rate of the node
  wheels:                      # must agree with config/base.yaml base.wheels (the gtest checks it)
    radius_m: 0.085
    separation_m: 0.420
  motors:
    gear_ratio: 10.0           # motor revolutions per wheel revolution
    left_id: 1                 # left wheel drive, mounted mirrored: a POSITIVE motor speed drives it BACKWARDS
    right_id: 2                # right wheel drive: a positive motor speed drives the right wheel forwards
    # Applied to the two emulated motors (the other motor parameters come from config/sim_motors.yaml).
    # 7200 deg/s at gear 10 = 12.6 rad/s at the wheel = 1.07 m/s (SPEC section 2: v <= 1.0 m/s).
    max_speed_deg_s: 7200.0
    acceleration_deg_s2: 10000.0   # 1.48 m/s^2 at the wheel rim
  # Wheel slip: every wheel's ground speed is r * omega_wheel * (1 + e), e a first-order Gauss-Markov process
  # (standard deviation speed_std, correlation time correlation_time_s); the base also slides sideways at
  # lateral_std * |v| (its own Gauss-Markov process).  With these values the odometry-vs-truth drift over a 10 m
  # straight run at 1 m/s is 2.4 % of the distance for seed 1, 1.7 % mean (0.1-4.7 %) over seeds 1..20.
  slip:
    enabled: true
    speed_std: 0.02            # 2 % per wheel
    lateral_std: 0.005         # 0.5 % of |v| sideways
    correlation_time_s: 0.01   # s
