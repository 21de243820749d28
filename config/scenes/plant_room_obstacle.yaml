# Scene plant_room with an obstacle that appears at run time: the same room (a copy of plant_room.yaml: keep the two
# equal) plus a 0.5 x 0.5 m box on the straight line from the start to (4.5, -1.0) in the south room.  sim_lidar's
# ~obstacle_scene names it and ~obstacle (std_srvs/SetBool) switches it in: the navigator's blocked-path rostest
# (src/snake_nav/test/navigation_blocked.test) places it after the plan.
scene:
  name: plant_room_obstacle
  frame: odom
  chord_tolerance: 5.0e-5
  specimen:
    name: welded_plate
    pose: {xyz: [4.80, 4.30, 1.00], rpy_deg: [90.0, 0.0, 90.0]}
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
    - {name: floor, type: plane, pose: {xyz: [2.5, 2.0, 0.0]}, size: [9.0, 9.0], color: [0.3, 0.3, 0.32, 1.0]}
    # Outer walls: inside faces at x = -2.0 and 7.0, y = -2.5 and 6.5.
    - {name: wall_south, type: box, pose: {xyz: [2.5, -2.55, 1.0]}, size: [9.2, 0.10, 2.0],
       color: [0.85, 0.85, 0.8, 1.0]}
    - {name: wall_north, type: box, pose: {xyz: [2.5, 6.55, 1.0]}, size: [9.2, 0.10, 2.0],
       color: [0.85, 0.85, 0.8, 1.0]}
    - {name: wall_west, type: box, pose: {xyz: [-2.05, 2.0, 1.0]}, size: [0.10, 9.0, 2.0],
       color: [0.85, 0.85, 0.8, 1.0]}
    - {name: wall_east, type: box, pose: {xyz: [7.05, 2.0, 1.0]}, size: [0.10, 9.0, 2.0],
       color: [0.85, 0.85, 0.8, 1.0]}
    # The partition along y = 2.0 (faces at y = 1.95 and 2.05), the doorway between x = -1.0 and 0.2.
    - {name: partition_west, type: box, pose: {xyz: [-1.5, 2.0, 1.0]}, size: [1.0, 0.10, 2.0],
       color: [0.85, 0.85, 0.8, 1.0]}
    - {name: partition_east, type: box, pose: {xyz: [3.6, 2.0, 1.0]}, size: [6.8, 0.10, 2.0],
       color: [0.85, 0.85, 0.8, 1.0]}
    # South room: a cabinet against the south wall, a pillar, a crate.
    - {name: cabinet, type: box, pose: {xyz: [3.5, -2.2, 0.9]}, size: [1.2, 0.6, 1.8], color: [0.4, 0.45, 0.5, 1.0]}
    - {name: pillar, type: cylinder, pose: {xyz: [2.5, 1.0, 1.0]}, radius: 0.15, length: 2.0,
       color: [0.6, 0.6, 0.6, 1.0]}
    - {name: crate, type: box, pose: {xyz: [5.5, 0.3, 0.4]}, size: [0.8, 0.8, 0.8], color: [0.6, 0.45, 0.25, 1.0]}
    # North room: a shelf against the north wall, a drum between the doorway and the part.
    - {name: shelf, type: box, pose: {xyz: [0.5, 6.25, 1.0]}, size: [2.0, 0.5, 2.0], color: [0.4, 0.45, 0.5, 1.0]}
    - {name: drum, type: cylinder, pose: {xyz: [1.2, 3.2, 0.45]}, radius: 0.30, length: 0.9,
       color: [0.2, 0.5, 0.3, 1.0]}
    # The part's wall with the 150 mm hole (hole centre at z = 0.80 + 0.245 = 1.045 m, y = 4.3 m) and the post
    # holding the plate from behind, as in plate_behind_wall.yaml.
    - {name: wall, type: wall_with_hole, pose: {xyz: [4.45, 4.30, 0.80], rpy_deg: [90.0, 0.0, 90.0]},
       size: [1.2, 1.6, 0.020], hole_diameter: 0.150, hole_center: [0.0, 0.245], color: [0.7, 0.68, 0.62, 1.0]}
    - {name: plate_post, type: box, pose: {xyz: [4.85, 4.30, 0.50]}, size: [0.060, 0.060, 1.00],
       color: [0.2, 0.3, 0.6, 1.0]}
    # The obstacle that appears (not in the map): on the planned path, the south room leaves room round it.
    - {name: late_box, type: box, pose: {xyz: [2.0, -0.45, 0.4]}, size: [0.5, 0.5, 0.8], color: [0.9, 0.2, 0.2, 1.0]}
