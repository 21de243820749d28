# The simulated arm plant (snake_sim sim_arm_plant; options in src/snake_sim/include/snake_sim/plant/plant_options.h).
# True joint angles come from the TRUE motor shaft angles of the emulated motors through the nominal cable map plus
# the error sources below, so the open-loop tip error is of the thesis's order (absolute ~20 mm, repeatability
# ~10 mm; SPEC section 3).  Keys carry their unit; angles in degrees are converted to radians on load.  Unknown keys
# are errors.  Ground truth is published only under sim/.
sim_arm_plant:
  # Seed of the random errors (zero offsets, link lengths), fixed for a run.  With these defaults the mean open-loop
  # tip error over 40 poses is 19.8 mm for seed 1 and 11-32 mm over seeds 1..8; repeatability (ISO 9283) ~8.7 mm.
  seed: 1
  rate_hz: 100.0               # update and publish rate of the node
  feed:
    metres_per_motor_rev: 0.020  # true feed per motor revolution (the driver's nominal value: arm_driver.yaml)
  zero_offsets:                # joint zero error left by homing against the straight-arm jig
    enabled: true
    std_dev_deg: 0.3
  link_lengths:                # machining / assembly error of every D-H length a_(i-1) and of the tool length
    enabled: true
    std_dev_m: 0.0003
  # Cables stretch under the gravity torque of the links and the payload: joint stiffness K = J^T diag(EA / length) J
  # (J = dL/dq of the cable drive).  These values give 21.6 mm of tip sag on the straight horizontal arm.
  elasticity:
    enabled: true
    cable_axial_stiffness_n: 1.2e5   # E*A of one cable (2.5 mm 7x19 steel wire rope: ~2.4 mm^2 x ~50 GPa)
    cable_lead_length_m: 0.6         # free cable from the drum in the drive unit to the arm base
    link_mass_kg: 0.25               # every one of the 16 links
    payload_mass_kg: 1.5             # tip payload (SPEC section 2)
    payload_com_m: [0.05, 0.0, 0.0]  # payload centre of mass in tool0
    gravity_m_s2: 9.81               # along -z of arm_mount
    iterations: 3
  backlash:                    # per-joint dead band with hysteresis (cable slack, disc clearance)
    enabled: true
    dead_band_deg: 0.2
  # The true arm against the limits of config/arm.yaml (sim_arm_plant's diagnostics and sim/limit_violations): a
  # joint commanded exactly to its limit reads a little past it through the errors above (zero offset, 3 sigma
  # 0.9 deg; half the dead band, 0.1 deg; the elastic sag), so only what lies beyond this allowance is a violation.
  limit_monitor:
    joint_tolerance_deg: 1.5
    feed_tolerance_m: 0.002
