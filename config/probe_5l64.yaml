# Olympus 5L64 linear phased array (SPEC section 2). Loaded by snake_ut's loadProbeFile().
# Units: SI (m, Hz). bandwidth is the fractional -6 dB bandwidth of the element response.
probe:
  name: 5L64
  elements: 64
  pitch: 0.6e-3            # m, 38.4 mm aperture
  element_width: 0.5e-3    # m, pitch minus a 0.1 mm kerf
  elevation: 10.0e-3       # m
  centre_frequency: 5.0e6  # Hz
  bandwidth: 0.6           # ~60 % at -6 dB
