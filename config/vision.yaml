# snake_vision core options: the part's B-spline surface and the raster scan plan over a region of interest.
# Every key is optional (the values below are the defaults); units are SI (m, Hz, m/s).
surface:
  base: plane              # plane (a plate, a wall) | cylinder (the outer wall of a pipe)
  knot_spacing: 0.02       # m between knots along u and v
  max_control_points: 40   # per direction
  smoothing: 1.0e-4        # weight of the bending term (squared second differences of the control net)
  # axis_hint: [1, 0, 0]   # cylinder: approximate axis direction; absent: tried along the cloud's principal axes
  cylinder_iterations: 30  # Levenberg-Marquardt iterations of the base cylinder
  support_cell: 0.01       # m, cell of the mask of where the fit has data (a scan point outside it is clipped)
scan_plan:
  coverage_width: 0.0384   # m one pass covers across its line: the 5L64's active aperture (64 x 0.6 mm)
  overlap: 0.10            # of neighbouring swaths, >= 0.10 (ASME V)
  element_length: 0.010    # m, element elevation (sets the beam width along the line)
  centre_frequency: 5.0e6  # Hz
  velocity: 5900.0         # m/s, longitudinal in steel
  deepest_depth: 0.040     # m, deepest depth of interest
  max_step: 0.005          # m, longest step along a line
  standoff: 0.10           # m, approach / retreat above the first / last point of a line
