# Same shape as control_msgs/JointTolerance (control_msgs is not packaged in Debian 12).
# A value of 0 means "use the default", a negative value means "no check".
string name
float64 position      # rad (m for feed_joint)
float64 velocity      # rad/s
float64 acceleration  # rad/s^2
