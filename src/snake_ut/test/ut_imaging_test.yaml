# ut_imaging rostests: a 16-element probe on the wedge of config/tfm.yaml, a small grid, the test's own
# instrument (test_ut_imaging_node.cpp) on a free port. Loaded by test_ut_imaging_node (the node under test).
instrument:
  host: 127.0.0.1
  port: 5600               # the tests pass ~port (a free one)
  connect_timeout: 1.0
  io_timeout: 2.0
  client_name: ut_imaging_test
  reconnect: {initial_delay: 0.2, max_delay: 1.0}
acquisition: {elements: 16, samples: 1600, sampling_rate: 60.0e6, start_time: 0.0, gain_db: 12.0, bits: 12, prf: 25.0e3}
setup: {tfm: ut_imaging_test_tfm.yaml, probe: ut_imaging_test_probe.yaml}
gate: {enabled: true, full_scale: 1.0, width: 1.5e-6, interface_min_db: -30.0, part_min_db: -35.0}
display: {dynamic_range_db: 40.0}
storage: {enabled: true, directory: /tmp/snake_ut_imaging_rostest, file_prefix: test_run, images: true}
stream: {rate: 0.0, max_rate: 20.0}
frames: {probe: probe, reference: odom, tf_timeout: 0.5}
