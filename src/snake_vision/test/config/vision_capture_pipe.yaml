# snake_vision capture node options for pipe_girth_weld (test/vision_capture_pipe.test): config/vision_capture.yaml with
# the region of interest on the pipe's girth weld (pipe axis along world y at x 1.75, z 1.0, outer radius 84 mm; the
# face towards the robot at x 1.666).  Read by
# snake_vision::loadCaptureNodeOptions() (include/snake_vision/capture_options.h); every key is required, unknown keys
# are errors.  The core's registration / segmentation / surface / scan plan options are config/vision.yaml.
capture:
  world_frame: odom                        # frame of the poses, the merged cloud, the surface and the scan plan
  tool_frame: tool0                        # the frame move_tool moves (camera pose x hand-eye^-1)
  camera_frame: camera_depth_optical_frame # nominal optical frame: the hand-eye is tool0 -> it in tf (URDF)
  cloud_topic: camera/depth/points         # organised depth clouds
  joint_states_topic: joint_states         # settling is judged on its velocities
  move_action: arm_motion/move_tool        # snake_msgs/MoveTool, FREE mode
  speed_scale: 1.0                         # of the arm's speed limits
  move_timeout_s: 240.0                    # longest move to one viewpoint
  server_wait_s: 10.0                      # for the move action server
  settle_velocity: 0.002                   # rad/s: every joint slower than this ...
  settle_samples: 3                        # ... in this many consecutive joint states: settled
  settle_timeout_s: 20.0
  frames_per_view: 3                       # clouds averaged per view (per pixel)
  cloud_timeout_s: 20.0                    # for frames_per_view clouds stamped after the arm settled
  tf_timeout_s: 1.0
  merged_topic: merged_cloud               # latched sensor_msgs/PointCloud2 in the node's namespace
  default_viewpoints:                      # used when a goal gives no viewpoints
    target: [1.666, 0.0, 1.00]             # m, world: the region of interest (the pipe's weld, towards the robot)
    approach: [-0.94, 0.0, 0.34]           # from the target towards the camera: towards the arm's start camera pose
                                           # (1.335, 0, 1.12)
    up: [0.0, 0.0, 1.0]                    # the image rows stay level
    distances: [0.35]                      # m from the target, each in [0.3, 0.6]
    angles_deg: [2.5]                      # cone half angles off the approach (0: the axis view only): +-21 mm
    around: 2                              # views per cone angle
  part_model:                              # run on the merged cloud after each capture
    enabled: true
    box:                                   # world frame, axis-aligned: the region the part lies in
      centre: [1.70, 0.0, 1.00]            # the pipe's front half (the saddles and the frame are other clusters)
      half_extents: [0.05, 0.20, 0.10]     # m
    region:                                # scan region on the part, world frame
      id: weld
      centre: [1.666, 0.0, 1.00]
      line_direction: [0.0, 0.0, 1.0]      # along the girth weld (round the pipe)
      length: 0.10                         # m along the lines
      width: 0.06                          # m across
    mesh_step: 0.005                       # m, vertex spacing of the surface marker
    specimen_frame: specimen               # tf odom -> it from the fitted part: origin the region centre on the
                                           # surface, z the inward normal, x along line_direction; "": none
