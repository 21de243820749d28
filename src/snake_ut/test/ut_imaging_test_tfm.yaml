# config/tfm.yaml's wedge and steel with a 41 x 61 grid at 0.25 mm (ut_imaging rostests).
tfm:
  grid: {x_min: -0.005, x_max: 0.005, z_min: 0.010, z_max: 0.025, nx: 41, nz: 61}
  matrix: half
  threads: 2
  tile_pixels: 1024
  band_pass: {enabled: true, low: 1.5e6, high: 8.5e6, taper: 1.0e6}
  interpolation: nearest
  upsample: 2
wave_mode: longitudinal
couplant: {type: wedge, velocity: 2330.0, density: 1180.0, angle_deg: 10.0, height: 0.008}
front_surface: {type: planar}
specimen: {material: steel, c_l: 5900.0, c_s: 3230.0, density: 7850.0, attenuation: 2.0, reference_frequency: 5.0e6, attenuation_exponent: 1.0, thickness: 0.040}
forward_model: {sampling_rate: 60.0e6, samples: 1600, start_time: 0.0, bits: 12, noise_rms: 2.0e-3, gain_db: 12.0, front_wall: true, back_wall: true, coupling_loss: false, seed: 1}
