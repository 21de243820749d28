# tfm_image setup template: linear array on a Rexolite WEDGE on a steel part (elements above the surface).
#   devel/lib/snake_ut/tfm_image --mfmc FILE --setup config/tfm_wedge.yaml --out PREFIX
# Image plane: x along the element row, z into the part, z = 0 on the front surface. Units: SI (m, m/s, Hz,
# Np/m); angles in degrees where the key ends in _deg. Every top-level key is optional (absent: the defaults
# below); within a map only the keys marked "required" must be given. An unknown key is refused with the list of
# the valid ones. The probe (element count, pitch, positions) comes from the MFMC file's PROBE group.
tfm:                       # optional: the engine's defaults; tfm_image's --grid, --threads, --interpolation and
                           # --upsample override these
  grid:                    # pixel centres (m); 0.1 mm ~ lambda_L / 12 in steel at 5 MHz
    x_min: -0.020
    x_max: 0.020
    z_min: 0.002
    z_max: 0.042
    nx: 401
    nz: 401
  matrix: half             # half: reciprocity (h_ij + h_ji imaged once); full: all N^2 A-scans
  threads: 0               # 0: all hardware threads
  band_pass: {enabled: true, low: 1.5e6, high: 8.5e6, taper: 1.0e6}   # Hz
  interpolation: nearest   # nearest | linear
  upsample: 2              # 1..8
wave_mode: longitudinal    # optional: longitudinal (default) | shear
couplant:                  # optional (default: contact)
  type: wedge              # required in the map: contact | wedge | immersion
  velocity: 2330.0         # required for a wedge: m/s, longitudinal velocity of the wedge
  density: 1180.0          # kg/m^3 (optional)
  angle_deg: 10.0          # required for a wedge: element row tilt; elements rise with their index
  height: 0.008            # required for a wedge: m, first element's centre above the front surface
                           # x_offset (optional): x of the first element (m); default: the file's first element
front_surface:             # optional (default: planar)
  type: planar             # planar | polyline (points: [[x, z], ...]) | arc (radius, x_min, x_max, segments)
specimen:                  # optional; without c_l (c_s for shear) the file's SPECIMEN_VELOCITY is used
  material: steel
  c_l: 5900.0              # m/s; tfm_image --velocity overrides it
  c_s: 3230.0              # m/s
  density: 7850.0          # kg/m^3
  attenuation: 2.0         # Np/m at reference_frequency (amplitude)
  reference_frequency: 5.0e6
  attenuation_exponent: 1.0
  thickness: 0.040         # m, back wall
