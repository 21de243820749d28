# The phased-array instrument emulator (snake_sim sim_instrument node; protocol in src/snake_sim/README.md).
# Loaded by snake_sim's loadSimInstrumentConfig(); test_instrument_options loads this file.
# Units in the key names: _s, _m, _deg, _hz, _bit_s, _c.
sim_instrument:
  bind_address: 127.0.0.1        # numeric IPv4; 0.0.0.0 to serve other machines
  port: 5600                     # TCP; 0 = any free port
  identity: {model: "snake_sim FMC emulator", serial: "SIM-0001", firmware: "1.0.0"}
  limits:                        # SPEC section 2: up to 128 channels, 60 MHz x 12 bit A/D, PRF 25 kHz
    max_elements: 64             # the 5L64 probe's elements (the module has 128 channels)
    max_samples: 16384
    max_sampling_rate_hz: 100.0e6
    max_prf_hz: 25.0e3
  link_rate_bit_s: 1.0e9         # Gigabit Ethernet: a 64 x 64 x 2048 frame (16 MiB) takes 134 ms
  emulate_timing: true           # answer a trigger after elements / PRF + frame bytes / link rate
  message_timeout_s: 2.0         # a started message must complete within this, else error "timeout"
  send_timeout_s: 5.0            # a client that takes no frame bytes this long is dropped
  temperature_c: 38.0
  refused_linger_s: 0.2          # a refused (busy) connection is drained this long so the error reaches it
  idle_timeout_s: 60.0           # a session without a request this long is closed (error idle_timeout)
  takeover_idle_s: 10.0          # a new client's hello takes over a session idle this long (error taken_over)
  geometry:
    compliance_m: 0.0075         # m either side of the nominal contact face: the end effector's 15 mm passive travel
                                 # along the probe z (config/arm.yaml), the probe frame at mid-travel; lifted
                                 # further: coupling lost; pressed further: bottomed out (counted in diagnostics)
    max_tilt_deg: 10.0           # probe z against the surface normal beyond this: coupling lost
    elevation_beam_width_m: 0.0  # one-way -6 dB beam width across the row; 0 = the probe's elevation (10 mm)
    min_elevation_factor: 1.0e-3 # defects weaker than this (two-way elevation factor) are left out
  faults:                        # also at run time: services ~drop_connection and ~set_fault
    stop_answering: false
    corrupt_frames: 0
