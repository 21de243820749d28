# ut_imaging node (snake_ut): instrument link, acquisition, TFM setup, coupling gate, display, storage, frames.
# Loaded by snake_ut's loadImagingNodeOptions(); unknown keys are refused. Units: SI (m, s, Hz), dB.
instrument:
  host: 127.0.0.1          # the phased-array module (sim: snake_sim's sim_instrument)
  port: 5600
  connect_timeout: 2.0     # s, TCP connect + hello/info
  io_timeout: 8.0          # s, each request until its full reply (16 MiB at 64 x 2048; the emulator synthesises it)
  client_name: ut_imaging
  reconnect:
    initial_delay: 0.5     # s before the first retry; doubles up to max_delay
    max_delay: 4.0
acquisition:               # sent with "configure" after every (re)connect
  elements: 64             # must equal the probe's element count
  samples: 2048
  sampling_rate: 60.0e6    # Hz
  start_time: 0.0          # s after transmit
  gain_db: 12.0
  bits: 12
  prf: 25.0e3              # Hz
setup:                     # relative to this file's folder
  tfm: tfm.yaml
  probe: probe_5l64.yaml
gate:                      # coupling: see snake_ut/README.md (ut_imaging)
  enabled: true
  full_scale: 1.0          # physical amplitude of A/D full scale (int16 frames carry 1 / 2^(bits-1) per LSB)
  width: 1.5e-6            # s, interface window and margins
  interface_min_db: -30.0  # wedge / immersion: the interface echo must reach this (dB re full scale)
  part_min_db: -35.0       # all paths: the part echoes (up to the back wall) must reach this; above the noise
display:
  dynamic_range_db: 40.0   # ~image_db: 255 at the maximum, 0 at -40 dB
storage:
  enabled: true
  directory: /tmp/snake_ut # one MFMC file per run: FILE_PREFIX_YYYYMMDDTHHMMSSZ.mfmc
  file_prefix: ut_run
  images: true             # also the TFM images (group USER_TFM)
stream:
  rate: 0.0                # Hz at start-up (0: off; ~stream and ~stream_rate switch it)
  max_rate: 20.0           # Hz
  store: false             # also store every streamed frame in the run file (16 MiB each at 64 x 2048: mind the disk)
frames:
  probe: probe             # image frame_id and the tf source of the probe pose
  reference: odom          # frame of the stored probe pose
  tf_timeout: 0.2          # s, wait for tf at the acquisition stamp
