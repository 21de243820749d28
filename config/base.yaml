# Mobile base geometry (SPEC section 2).  base_link lies on the floor under the base centre
# (REP-105: x forward, y left, z up); the arm mount is given in config/arm.yaml.
base:
  frame: base_link
  length: 0.660         # m, along x
  width: 0.500          # m, along y
  height: 0.255         # m, body top above the floor
  ground_clearance: 0.040
  mass: 60.0            # kg, body only (payload 75 kg)
  wheels:
    radius: 0.085       # m
    width: 0.040        # m
    separation: 0.420   # m, between wheel contact centres
    x: 0.0              # m, axle position along x from the base centre
    left_joint: left_wheel_joint
    right_joint: right_wheel_joint
  casters:              # passive casters, fixed in the description
    radius: 0.030
    positions: [[0.250, 0.0], [-0.250, 0.0]]   # m, (x, y) from the base centre
  # The mast that carries the feed unit up to the arm mount height.
  mast: {size: [0.160, 0.160], x: 0.040}
  # The 2-D lidar (SPEC section 2) on top of the body at its front, facing forward: the URDF's laser link (drawn as
  # a cylinder of this radius standing on the body top); config/sim_lidar.yaml mounts the simulated one the same.
  lidar: {frame: laser, xyz: [0.250, 0.0, 0.305], rpy_deg: [0.0, 0.0, 0.0], radius: 0.030}
  limits:
    max_linear_velocity: 1.0    # m/s
    max_angular_velocity: 1.0   # rad/s
