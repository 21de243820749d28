# Metadata that goes with a TFM image (sensor_msgs/Image, row = z, column = x, in the probe frame's x-z plane).
Header header                # stamp = acquisition time; frame_id = probe
uint32 frame_index
uint32 scan_point_index
float64 x0                   # m, first column centre along probe x
float64 z0                   # m, first row centre along probe z
float64 dx                   # m
float64 dz                   # m
uint32 nx
uint32 nz
float64 velocity             # m/s, specimen velocity used
string mode                  # e.g. LL (longitudinal-longitudinal)
string path                  # contact | wedge | immersion
bool coupled                 # front-wall gate saw the interface echo
float64 front_wall_amplitude # dB re full scale
float64 peak_amplitude       # linear, image maximum
geometry_msgs/PoseStamped probe_pose   # from tf at the acquisition stamp
