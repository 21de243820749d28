# snake_vision core options: the part's B-spline surface and the raster scan plan over a region of interest.
# Every key is optional (the values below are the defaults); units are SI (m, Hz, m/s).
surface:
  base: plane              # plane (a plate, a wall) | cylinder (the outer wall of a pipe)
  knot_spacing: 0.02       # m between knots along u and v
  max_control_points: 40   # per direction
  smoothing: 1.0           # weight of the bending term (squared third differences of the control net; 1e-4 before
                           # the weld toes became creases: make bench-vision, docs/algorithms.md)
  # axis_hint: [1, 0, 0]   # cylinder: approximate axis direction; absent: tried along the cloud's principal axes
  cylinder_iterations: 30  # Levenberg-Marquardt iterations of the base cylinder
  support_cell: 0.01       # m, cell of the mask of where the fit has data (a scan point outside it is clipped)
  crease_angle_deg: 10.0   # a weld cap found in the data whose toes meet the base steeper than this: C0 lines
                           # (triple knots) at its toes (0: none)
scan_plan:
  coverage_width: 0.0384   # m one pass covers across its line: the 5L64's active aperture (64 x 0.6 mm)
  overlap: 0.10            # of neighbouring swaths, >= 0.10 (ASME V)
  element_length: 0.010    # m, element elevation (sets the beam width along the line)
  centre_frequency: 5.0e6  # Hz
  velocity: 5900.0         # m/s, longitudinal in steel
  deepest_depth: 0.040     # m, deepest depth of interest
  max_step: 0.005          # m, longest step along a line
  standoff: 0.10           # m, approach / retreat above the first / last point of a line
  # A weld the surface fit found (its two toe creases) puts the raster on it: lines parallel to the toes, centred
  # across on its centre line (the region, given in the world, is off the model by the arm's open-loop error). A weld
  # farther than weld_max_offset from the region's centre or turned more than weld_max_turn_deg is not the region's.
  weld_max_offset: 0.015   # m
  weld_max_turn_deg: 10.0
registration:              # multi-view registration (SPEC section 8 defaults)
  method: generalized      # point_to_point | point_to_plane | generalized (chosen by make bench-vision)
  voxel_size: 0.0035       # m, voxel of the registration and of the merged cloud
  max_correspondence: 0.010  # m, fine ICP stage
  coarse_correspondence: 0.040  # m, first ICP stage from the FK pose (0: none)
  coarse_iterations: 15
  max_iterations: 15       # fine stage (the joint stage below finishes the alignment)
  max_correction_angle_deg: 8.0     # a larger correction from the FK pose is a failed view
  max_correction_translation: 0.050 # m
  min_points: 200          # fewer points after the voxel filter: a blinded view
  min_overlap: 0.85        # fraction of a view's points on the model after registration, at least (bench: good views
                           # 0.98-1.0, a view shifted 60 mm along the weld 0.78, one through the wall 0.23)
  refine_rounds: 0         # rounds of every view against the model of all the others (the joint stage does it)
  normal_neighbours: 15    # k of the normals / GICP covariances
  max_range: 1.5           # m, camera points beyond are not registered
  max_source_points: 700   # of a view's voxels, evenly strided, aligned to the model (all of them form the model)
  joint_iterations: 10     # joint point-to-plane Gauss-Newton steps of all the views at the end (0: none)
  plane_correspondence: 0.004  # m, its correspondence distance
  joint_prior: 3.0e-3      # weight of the view-by-view ICP poses per pair (keeps what the pairs hardly fix)
  joint_symmetric: true    # residual along the mean of both normals
  plane_normal_angle_deg: 20.0 # pairs whose normals differ more are no correspondence
  plane_huber: 0.001       # m, Huber threshold of its residuals (0: plain least squares)
  plane_source_points: 1000    # of a view's voxels in it (evenly strided); outline points: at most half as many
  edge_weight: 1.0         # weight of the outline pairs (silhouettes of the organised image; 0: none)
  edge_view_angle_deg: 30.0    # outline points whose surface is seen more obliquely are limbs: not used
segmentation:              # part model: crop, floor planes (RANSAC), Euclidean clusters
  plane_distance: 0.005    # m
  plane_angle_deg: 10.0    # a floor's normal within this of up
  max_planes: 2
  min_plane_points: 0.05   # fraction of the cropped cloud
  cluster_tolerance: 0.008 # m
  min_cluster_points: 50
  up: [0, 0, 1]
  floor_clearance: 0.10    # m, a floor plane lies at least this far below the region's centre (not a pipe's top)
