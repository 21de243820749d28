# Scene (b): a steel pipe section (OD 168 mm, wall 11 mm) with a girth weld, lying across the robot's path on two
# saddles behind a steel portal frame the arm must reach through.  The robot base starts at the origin of `odom`;
# the straight arm runs along +x at z = 1.045 m.
# Schema: src/snake_world/include/snake_world/scene.h.  Read by snake_world and snake_ut.
scene:
  name: pipe_girth_weld
  frame: odom
  chord_tolerance: 5.0e-5
  specimen:
    name: pipe
    # Pipe axis along world y at x = 1.75 m, z = 1.0 m; specimen x = world y (the axis), y = world z,
    # z = world x, so the side facing the robot is at specimen z = -0.084 m.
    pose: {xyz: [1.75, 0.0, 1.00], rpy_deg: [90.0, 0.0, 90.0]}
    shape: pipe
    pipe: {outer_diameter: 0.168, wall_thickness: 0.011, length: 0.800}
    weld: {cap_width: 0.016, cap_height: 0.003}
    material: {name: carbon_steel, c_l: 5900.0, c_s: 3230.0, density: 7850.0,
               attenuation: 2.3, reference_frequency: 5.0e6, attenuation_exponent: 1.0}
    defects:
      # In the weld, 6 mm below the outer surface on the robot's side, parallel to the pipe axis.
      - {id: sdh_weld_2mm, type: side_drilled_hole, position: [0.0, 0.0, -0.078], axis: [1, 0, 0],
         diameter: 0.002, length: 0.010}
      # Drilled from the bore, bottom 5 mm below the outer surface.
      - {id: fbh_2mm, type: flat_bottom_hole, position: [0.030, 0.0, -0.079], axis: [0, 0, 1],
         diameter: 0.002, length: 0.006}
      # Root notch breaking the bore at the weld, running circumferentially.
      - {id: root_notch, type: notch, position: [0.0, 0.0, -0.073], axis: [0, 0, -1], length_axis: [0, 1, 0],
         length: 0.010, height: 0.0015, width: 0.0003}
  obstacles:
    - {name: floor, type: plane, pose: {xyz: [1.5, 0.0, 0.0]}, size: [6.0, 6.0], color: [0.3, 0.3, 0.32, 1.0]}
    # Saddles under the pipe (top at z = 1.0 - 0.084 = 0.916 m).
    - {name: saddle_left, type: box, pose: {xyz: [1.75, 0.30, 0.458]}, size: [0.12, 0.06, 0.916],
       color: [0.2, 0.3, 0.6, 1.0]}
    - {name: saddle_right, type: box, pose: {xyz: [1.75, -0.30, 0.458]}, size: [0.12, 0.06, 0.916],
       color: [0.2, 0.3, 0.6, 1.0]}
    # Portal frame of 80 mm square sections at x = 1.45 m: opening y in [-0.31, 0.31], z in [0.79, 1.26].
    - {name: frame_post_left, type: box, pose: {xyz: [1.45, 0.35, 0.80]}, size: [0.08, 0.08, 1.60],
       color: [0.8, 0.5, 0.1, 1.0]}
    - {name: frame_post_right, type: box, pose: {xyz: [1.45, -0.35, 0.80]}, size: [0.08, 0.08, 1.60],
       color: [0.8, 0.5, 0.1, 1.0]}
    - {name: frame_beam_top, type: box, pose: {xyz: [1.45, 0.0, 1.30]}, size: [0.08, 0.62, 0.08],
       color: [0.8, 0.5, 0.1, 1.0]}
    - {name: frame_beam_bottom, type: box, pose: {xyz: [1.45, 0.0, 0.75]}, size: [0.08, 0.62, 0.08],
       color: [0.8, 0.5, 0.1, 1.0]}
    # Cross brace behind the pipe.
    - {name: frame_brace, type: cylinder, pose: {xyz: [2.0, 0.0, 1.0], rpy_deg: [90.0, 0.0, 0.0]},
       radius: 0.03, length: 0.70, color: [0.8, 0.5, 0.1, 1.0]}
