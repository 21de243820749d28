# Metadata of one full-matrix-capture frame (the samples travel separately or go to MFMC storage).
Header header                # stamp = acquisition time; frame_id = probe
uint32 frame_index
uint32 scan_point_index
uint16 n_tx
uint16 n_rx
uint32 n_samples
float64 sampling_rate        # Hz
float64 start_time           # s, time of the first sample after the transmit
string sample_type           # int16 | float32
geometry_msgs/PoseStamped probe_pose
