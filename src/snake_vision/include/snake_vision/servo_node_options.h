/**
 * @file servo_node_options.h
 * @brief Options of the visual_servo node (config/visual_servo.yaml): frames, topics, arm moves and settling, how
 *        many tracked frames make a measurement, the tracker's gates (`tracker:`) and the servo loop (`servo:`).
 *        ROS-free, so a gtest loads the shipped file.
 */
#pragma once

#include <string>

#include "snake_vision/pose_tracker.h"
#include "snake_vision/servo_correction.h"

namespace snake_vision {

/** @brief Everything under `visual_servo:`; every key is required, unknown keys are errors. */
struct ServoNodeOptions {
  std::string world_frame = "odom";                         ///< the model's frame: poses, targets, corrections
  std::string tool_frame = "tool0";                         ///< arm tip frame
  std::string probe_frame = "probe";                        ///< default tip frame of a goal
  std::string camera_frame = "camera_depth_optical_frame";  ///< nominal optical frame (hand-eye from tf)
  std::string cloud_topic = "camera/depth/points";          ///< live clouds
  std::string model_topic = "capture/merged_cloud";         ///< latched part model (world_frame)
  std::string joint_states_topic = "joint_states";          ///< settling is judged on its velocities
  std::string move_action = "arm_motion/move_tool";         ///< snake_msgs/MoveTool server
  double speed_scale = 1.0;                                 ///< default of a goal, (0, 1]
  double move_timeout_s = 240.0;                            ///< longest move
  double server_wait_s = 10.0;                              ///< for the move action server
  double settle_velocity = 0.002;                           ///< rad/s: every joint slower than this is settled
  int settle_samples = 3;                                   ///< consecutive joint states below settle_velocity
  double settle_timeout_s = 20.0;                           ///< longest wait for the arm to settle
  int measure_frames = 3;                                   ///< good tracked frames averaged into a measurement
  double measure_timeout_s = 10.0;                          ///< for them after settling (fewer: those; none: degraded)
  double tf_timeout_s = 0.2;                                ///< longest wait for a transform
  double region_radius = 0.15;                              ///< m around the target: the off-region gate (0: none)
  TrackerOptions tracker;                                   ///< `tracker:`
  ServoOptions servo;                                       ///< `servo:`
};

/** @brief Reads `visual_servo:` of @p path. @throws snake_common::OptionsError naming the file and key */
ServoNodeOptions loadServoNodeOptions(const std::string& path);
/** @brief The same from YAML text (@p source names it in errors). */
ServoNodeOptions loadServoNodeOptionsFromString(const std::string& yaml_text, const std::string& source);

}  // namespace snake_vision
