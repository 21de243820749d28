# Motor emulators of the simulated CAN bus (snake_sim sim_motors; options in
# src/snake_sim/include/snake_sim/can/emulator_options.h).  Keys carry their unit; angles in degrees are
# converted to radians on load.  Unknown keys are errors.
sim_motors:
  bus_uri: "sim:///tmp/snake_can.sock"   # the bus sim_can_bus serves (--socket /tmp/snake_can.sock)
  # 24 cable motors (ids 1..24, segment s owns ids 3s+1..3s+3) and the feed motor (id 25).
  motor_ids: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25]
  brake_controller: true                 # brakes of motors 1..25 on CAN ids 0x120 (command) / 0x121 (status)
  reply_latency_s: [0.0001, 0.0003]      # firmware reply latency, uniform jitter
  seed: 1
  motor:                                 # RMD-L-7015 at 24 V, every motor unless overridden
    max_speed_deg_s: 720.0               # firmware cap (the arm driver limits itself to 50 deg/s)
    acceleration_deg_s2: 2000.0
    max_current_a: 20.0
    load_current_a: 0.3                  # holding current against the cable pretension, brake released
    viscous_current_a_per_deg_s: 0.00035
    inertia_current_a_per_deg_s2: 0.0001
    stall_gain_a_per_deg: 1.0            # position loop pushing against an engaged brake
    winding_resistance_ohm: 0.6
    thermal_resistance_c_per_w: 2.0
    thermal_time_constant_s: 300.0
    ambient_temperature_c: 25.0
    over_temperature_c: 80.0
    supply_voltage_v: 24.0
    low_voltage_v: 18.0
    initial_angle_deg: 0.0
    encoder_offset: 0
  overrides:
    - {id: 25, load_current_a: 1.2, acceleration_deg_s2: 1000.0}   # the feed motor carries the arm
  brakes:                                # WSB-1.5N power-off brakes
    engage_time_s: 0.02
    release_time_s: 0.03
  faults:                                # faults active from start (sim_motors --frame-loss ... overrides)
    frame_loss_rate: 0.0
    silent_motors: []
    over_temperature_motors: []
    encoder_error_motors: []
    bus_off_at_s: -1.0                   # < 0: never
    bus_off_duration_s: 0.1
