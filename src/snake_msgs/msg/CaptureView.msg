# One view of a multi-view capture as the capture node keeps it (published on capture/views as each view is taken,
# so `rosbag record` of capture/views, capture/merged_cloud, capture/scan_plan and capture/surface_marker holds one
# capture whole and vision_offline --bag registers it again without the robot).
Header header                   # stamp: the last averaged frame's; frame_id: the world frame of the poses (odom)
uint32 capture                  # the node's capture count (1, 2, ...): views of one capture share it
uint32 index                    # this view's place among the capture's viewpoints (0, 1, ...)
uint32 viewpoints               # how many viewpoints the capture has
string id                       # view_000, view_001, ...
uint32 frames                   # depth frames averaged into cloud
sensor_msgs/PointCloud2 cloud   # the averaged cloud in the camera's optical frame (organised, NaN where no return)
geometry_msgs/Pose fk_pose      # world_T_optical from forward kinematics at the stamp x hand_eye
geometry_msgs/Pose hand_eye     # tool_T_optical the FK pose was made with
string tool_frame               # the tool frame hand_eye hangs from (tool0)
