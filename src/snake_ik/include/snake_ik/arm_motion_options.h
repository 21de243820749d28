/**
 * @file arm_motion_options.h
 * @brief Typed, validated options of the arm_motion node (config/arm_motion.yaml, top-level map `arm_motion`),
 *        read with snake_common::OptionsReader: every key required, unknown keys refused, errors name file and key.
 */
#ifndef SNAKE_IK_ARM_MOTION_OPTIONS_H
#define SNAKE_IK_ARM_MOTION_OPTIONS_H

#include <string>
#include <vector>

namespace snake_ik {

/// @brief One arm configuration the world capture looks from (`world.capture_views[]`).
struct CaptureView {
  std::string name;            ///< for messages
  double feed = 0.0;           ///< m
  std::vector<double> joints;  ///< rad, snake_joint_1..16
};

/// @brief World model input and publication (`world`).
struct WorldInputOptions {
  std::string camera_topic = "camera/depth/points";  ///< depth cloud (sensor_msgs/PointCloud2)
  int point_stride = 16;                             ///< every n-th point is inserted, >= 1
  double max_point_range = 1.0;                      ///< m, camera points farther from the camera dropped; 0: none
  double capture_timeout = 60.0;                     ///< s, ~capture_world waits this long for a cloud
  bool auto_capture = false;                         ///< insert camera clouds periodically while the arm stands
  double auto_capture_period = 5.0;                  ///< s
  double publish_period = 1.0;                       ///< s between publications of the occupied cells
  /// ~capture_world inserts a cloud from the configuration the arm stands in first (when true) ...
  bool capture_at_current = true;
  /// ... then from each of these (free joint moves there, checked against the model built so far), and returns to
  /// where it started.  Views that put the wall ahead beyond the camera's minimum range (0.25 m).
  std::vector<CaptureView> capture_views;
  double capture_settle = 1.0;       ///< s: a view's cloud must be stamped this long after its move ended
  double capture_speed_scale = 1.0;  ///< of the speed limits, (0, 1]
};

/// @brief Tool moves (`move`).
struct MoveOptions {
  std::string driver_action = "snake_arm_driver/follow_joint_trajectory";  ///< FollowJointTrajectory server
  std::string halt_service = "snake_arm_driver/halt";                      ///< std_srvs/Trigger
  std::string init_service = "snake_arm_driver/init";                      ///< std_srvs/Trigger
  double server_wait = 5.0;                                                ///< s
  double joint_step = 1.0 * 3.14159265358979323846 / 180.0;                ///< rad, free-move interpolation step
  double goal_time_tolerance = 2.0;                                        ///< s
  double feedback_rate = 10.0;                                             ///< Hz
  bool reenable_after_halt = true;                                         ///< init the driver after a preemption
  double max_check_step = 0.005;  ///< m: free / keep_spine motions are checked whenever a link end moved this far
};

/// @brief Tool paths (`tool_path`).
struct ToolPathOptions {
  double step = 0.002;                                           ///< m between interpolated poses
  double max_joint_step = 5.0 * 3.14159265358979323846 / 180.0;  ///< rad: above it, a joint jump
  int samples_per_piece = 4;                                     ///< FK samples per Hermite piece
};

/// @brief Everything of config/arm_motion.yaml.
struct ArmMotionOptions {
  std::string default_solver = "hybrid";  ///< pseudo_inverse | ftl | hybrid
  std::string world_frame = "odom";       ///< world model / planning frame
  std::string mount_frame = "arm_mount";  ///< the arm's mount frame
  double tf_timeout = 0.5;                ///< s
  double joint_state_timeout = 1.0;       ///< s
  double spine_rate = 2.0;                ///< Hz
  WorldInputOptions world;                ///< `world`
  MoveOptions move;                       ///< `move`
  ToolPathOptions tool_path;              ///< `tool_path`
};

/// @brief Reads the `arm_motion` map of a file.  @throws snake_common::OptionsError naming file and key
ArmMotionOptions loadArmMotionOptions(const std::string& path);
/// @brief The same from YAML text (@p source names it in errors).
ArmMotionOptions parseArmMotionOptions(const std::string& yaml_text, const std::string& source = "<string>");

}  // namespace snake_ik

#endif  // SNAKE_IK_ARM_MOTION_OPTIONS_H
