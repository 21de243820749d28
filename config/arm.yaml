# Snake-arm geometry: the single source for the kinematics library and the URDF.
# urdf/snake.urdf is generated from this file and config/base.yaml by
# `scripts/generate_urdf.py`; a test fails if the committed URDF is stale.
#
# Units: metres; angles carry a _deg suffix in degrees (converted to radians on load).
# D-H convention: Craig (modified), T(i-1 -> i) = Rx(alpha_(i-1)) * Tx(a_(i-1)) * Rz(theta_i + offset) * Tz(d_i).
# Frame snake_link_0 is the arm base: x along the straight arm, z up.  SPEC section 4.
arm:
  base_frame: snake_link_0
  tip_frame: tool0
  # base_link -> arm_mount: 120 mm ahead of the base centre, 1045 mm above the floor.
  mount: {xyz: [0.120, 0.0, 1.045], rpy_deg: [0.0, 0.0, 0.0]}
  # The drive unit feeds the arm base along its own x axis: F0' = F0 * Tx(d).
  feed:
    joint: feed_joint
    lower: 0.0          # m
    upper: 0.500        # m
    max_velocity: 0.05  # m/s
    weight: 200.0       # default IK weight against 1 per snake joint (SPEC section 5)
  link_diameter: 0.090  # m, every link is a cylinder of this diameter
  # One row per revolute joint, base to tip.  Odd joints yaw, even joints pitch.
  dh:
    - {joint: snake_joint_1, alpha_deg:    0.0, a: 0.000, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # yaw
    - {joint: snake_joint_2, alpha_deg:   90.0, a: 0.061, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # pitch
    - {joint: snake_joint_3, alpha_deg:  -90.0, a: 0.089, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # yaw
    - {joint: snake_joint_4, alpha_deg:   90.0, a: 0.061, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # pitch
    - {joint: snake_joint_5, alpha_deg:  -90.0, a: 0.089, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # yaw
    - {joint: snake_joint_6, alpha_deg:   90.0, a: 0.061, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # pitch
    - {joint: snake_joint_7, alpha_deg:  -90.0, a: 0.089, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # yaw
    - {joint: snake_joint_8, alpha_deg:   90.0, a: 0.061, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # pitch
    - {joint: snake_joint_9, alpha_deg:  -90.0, a: 0.089, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # yaw
    - {joint: snake_joint_10, alpha_deg:   90.0, a: 0.061, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # pitch
    - {joint: snake_joint_11, alpha_deg:  -90.0, a: 0.089, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # yaw
    - {joint: snake_joint_12, alpha_deg:   90.0, a: 0.061, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # pitch
    - {joint: snake_joint_13, alpha_deg:  -90.0, a: 0.089, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # yaw
    - {joint: snake_joint_14, alpha_deg:   90.0, a: 0.061, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # pitch
    - {joint: snake_joint_15, alpha_deg:  -90.0, a: 0.089, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # yaw
    - {joint: snake_joint_16, alpha_deg:   90.0, a: 0.061, d: 0.0, theta_offset_deg: 0.0, lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}  # pitch
  # After joint 16: 114 mm along x16 to the tool flange.  The alphas add up to +90 deg, so the roll of -90 deg
  # makes tool0 parallel to snake_link_0 on the straight arm (x along the arm, z up), which the end-effector
  # mounts below assume.
  tool: {xyz: [0.114, 0.0, 0.0], rpy_deg: [-90.0, 0.0, 0.0]}
  max_joint_velocity_deg: 10.0   # per joint, deg/s, for trajectory generation

# End effector: passive compliance (15 mm along tool x, +/-10 deg about y and z) carrying the
# 5L64 probe on its wedge, and the eye-in-hand depth camera.  Nominal transforms from tool0.
end_effector:
  compliance: {travel: 0.015, tilt_deg: 10.0}
  # probe frame: origin at the centre of the wedge's contact face, z into the part (= tool0 x),
  # x along the element row (= tool0 y), y = z cross x (= tool0 z).
  probe: {xyz: [0.072, 0.0, 0.0], rpy_deg: [90.0, 0.0, 90.0]}
  # camera_link (REP-103 body frame: x forward, y left, z up), 75 mm above the arm axis, pitched
  # 12 deg down towards the probe; camera_depth_optical_frame follows the optical convention.
  camera: {xyz: [-0.010, 0.0, 0.075], rpy_deg: [0.0, 12.0, 0.0]}

# Cable drive, SPEC section 6: 8 segments x 3 cables, holes on a 40 mm radius, 15 deg apart,
# the three cables of one segment 120 deg apart.  Cable k (0-based) of segment s (0-based) sits at
# angle  hole_angle_offset_deg + (s + 8 k) * hole_spacing_deg  around the disc (x axis).
cable_drive:
  hole_radius: 0.040             # m
  hole_spacing_deg: 15.0
  hole_angle_offset_deg: 0.0
  # disc_offset (m): distance from each joint axis to the cable-hole discs on either side of it.  Not given by
  # the thesis; when absent it is link radius * tan(15 deg) = 12.06 mm (the discs just touch at the +/-30 deg
  # limit).  Set it here once measured on the real arm.
  drum_pitch: 0.006              # m, drum groove pitch
  cable_diameter: 0.0025         # m
  drum_diameter: [0.027, 0.039, 0.055, 0.067, 0.067, 0.067, 0.064, 0.067]  # m, per segment
  gear_ratio: [25, 28, 28, 25, 16, 7, 4, 4]
  max_motor_speed_deg: 50.0      # deg/s, the real arm's cap
  max_joint_step_deg: 1.0        # the real arm moves in joint steps of at most 1 deg
  slack_fraction: 0.3            # slack let out at the end of a move, fraction of a step
