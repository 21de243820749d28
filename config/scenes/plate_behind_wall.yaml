# Scene (a): a butt-welded steel plate (300 x 200 x 20 mm, weld cap along its middle) standing behind a wall
# with a 150 mm hole that the arm (90 mm) must pass through.  The robot base starts at the origin of `odom`;
# the straight arm runs along +x at z = 1.045 m (arm_mount, config/arm.yaml), so the hole is centred on it.
# Schema: src/snake_world/include/snake_world/scene.h.  Read by snake_world (camera, collision monitor) and
# snake_ut (ultrasonic emulator).
scene:
  name: plate_behind_wall
  frame: odom
  chord_tolerance: 5.0e-5
  specimen:
    name: welded_plate
    # Front (scanning) face centred at x = 1.80 m, facing the robot: specimen x = world y (along the weld),
    # y = world z, z = world x (into the plate).
    pose: {xyz: [1.80, 0.0, 1.00], rpy_deg: [90.0, 0.0, 90.0]}
    shape: plate
    plate: {length: 0.300, width: 0.200, thickness: 0.020}
    weld: {cap_width: 0.014, cap_height: 0.0025}
    material: {name: carbon_steel, c_l: 5900.0, c_s: 3230.0, density: 7850.0,
               attenuation: 2.3, reference_frequency: 5.0e6, attenuation_exponent: 1.0}
    defects:
      - {id: sdh_weld_2mm, type: side_drilled_hole, position: [-0.080, 0.0, 0.010], axis: [1, 0, 0],
         diameter: 0.002, length: 0.040}
      - {id: sdh_weld_1mm, type: side_drilled_hole, position: [0.050, 0.004, 0.015], axis: [1, 0, 0],
         diameter: 0.001, length: 0.020}
      - {id: sdh_base_3mm, type: side_drilled_hole, position: [0.100, -0.050, 0.008], axis: [0, 1, 0],
         diameter: 0.003, length: 0.030}
      - {id: fbh_2mm, type: flat_bottom_hole, position: [-0.020, 0.050, 0.012], axis: [0, 0, 1],
         diameter: 0.002, length: 0.008}
      - {id: root_notch, type: notch, position: [0.0, 0.0, 0.020], axis: [0, 0, -1], length_axis: [1, 0, 0],
         length: 0.020, height: 0.002, width: 0.0003}
  obstacles:
    - {name: floor, type: plane, pose: {xyz: [1.5, 0.0, 0.0]}, size: [6.0, 6.0], color: [0.3, 0.3, 0.32, 1.0]}
    # 20 mm steel wall across the arm's path, 1.2 m wide, 1.6 m tall, standing on the floor; wall x = world y,
    # wall y = world z, wall z = world x.  Hole centre at world z = 0.80 + 0.245 = 1.045 m.
    - {name: wall, type: wall_with_hole, pose: {xyz: [1.45, 0.0, 0.80], rpy_deg: [90.0, 0.0, 90.0]},
       size: [1.2, 1.6, 0.020], hole_diameter: 0.150, hole_center: [0.0, 0.245], color: [0.7, 0.68, 0.62, 1.0]}
    # Post holding the plate from behind.
    - {name: plate_post, type: box, pose: {xyz: [1.85, 0.0, 0.50]}, size: [0.060, 0.060, 1.00],
       color: [0.2, 0.3, 0.6, 1.0]}
