# TFM imaging setup for snake_ut (loaded with loadTfmConfigFiles(tfm.yaml, probe_5l64.yaml)).
# Image plane: x along the element row, z into the part, origin on the front surface under the array
# centre. Units: SI (m, m/s, Hz, Np/m); angles in degrees where the key ends in _deg.
tfm:
  grid:                    # pixel centres; 0.1 mm ~ lambda_L / 12 in steel at 5 MHz
    x_min: -0.020
    x_max: 0.020
    z_min: 0.002
    z_max: 0.042
    nx: 401
    nz: 401
  matrix: half             # half: reciprocity (h_ij + h_ji imaged once); full: all N^2 A-scans
  threads: 0               # 0: all hardware threads
  tile_pixels: 1024        # pixels per cache tile (multiple of 8)
  band_pass: {enabled: true, low: 1.5e6, high: 8.5e6, taper: 1.0e6}
  interpolation: nearest   # nearest | linear: sample read at tau_i + tau_j (nearest: round half up)
  upsample: 2              # 1..8: analytic record upsampled (zero-padded spectrum) first; nearest on x2 is both
                           # faster and more accurate than linear on x1 (src/snake_ut/README.md "TFM engine")
wave_mode: longitudinal    # or shear
couplant:                  # the probe sits on a Rexolite wedge
  type: wedge              # contact | wedge | immersion
  velocity: 2330.0         # m/s
  density: 1180.0          # kg/m^3
  angle_deg: 10.0          # element row tilt; elements rise with their index
  height: 0.008            # m, first element's centre above the front surface
front_surface:
  type: planar             # planar | polyline (points: [[x, z], ...]) | arc (radius, x_min, x_max, segments)
specimen:
  material: steel
  c_l: 5900.0              # m/s
  c_s: 3230.0              # m/s
  density: 7850.0          # kg/m^3
  attenuation: 2.0         # Np/m at reference_frequency (amplitude)
  reference_frequency: 5.0e6
  attenuation_exponent: 1.0
  thickness: 0.040         # m, back wall
forward_model:             # the instrument emulator's FMC synthesis
  sampling_rate: 60.0e6    # Hz, 12-bit A/D
  samples: 2048
  start_time: 0.0
  bits: 12
  noise_rms: 2.0e-3        # fraction of full scale
  gain_db: 12.0
  front_wall: true
  back_wall: true
  coupling_loss: false
  seed: 1
