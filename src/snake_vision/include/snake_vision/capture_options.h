/**
 * @file capture_options.h
 * @brief Options of the capture node (config/vision_capture.yaml, map `capture:`): frames and topics, the arm moves,
 *        settling and frame averaging, the default viewpoints around the region of interest, and the part model
 *        (crop box, scan region) run on the merged cloud. ROS-free, so a gtest loads the shipped file.
 */
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "snake_vision/scan_plan.h"
#include "snake_vision/segmentation.h"

namespace snake_vision {

/** @brief Default viewpoints: camera positions on a cone around the approach direction, looking at the target. */
struct DefaultViewpointOptions {
  Eigen::Vector3d target = Eigen::Vector3d(1.80, 0.0, 1.0);  ///< m, world: the region of interest's centre
  Eigen::Vector3d approach = -Eigen::Vector3d::UnitX();      ///< from the target towards the camera (unit)
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();             ///< world up: the image's rows stay level with it
  std::vector<double> distances = {0.45};                    ///< m from the target, each in [0.3, 0.6]
  std::vector<double> angles = {0.0};                        ///< rad off the approach (cone half angles)
  int around = 4;                                            ///< views around each non-zero cone angle
};

/** @brief The part model run on the merged cloud. */
struct PartModelOptions {
  bool enabled = true;       ///< segment, fit the surface and plan the scan after each capture
  CropBox box;               ///< world frame: the region the part lies in
  ScanRegion region;         ///< world frame: the scan region on the part
  double mesh_step = 0.005;  ///< m, vertex spacing of the surface mesh marker
  /// tf frame of the fitted part ("" = none): origin the region centre on the surface, z the inward normal, x along
  /// the region's line direction (the scene files' specimen convention: x along the weld, z into the part)
  std::string specimen_frame = "specimen";
};

/** @brief Everything the capture node reads from config/vision_capture.yaml. */
struct CaptureNodeOptions {
  std::string world_frame = "odom";                         ///< frame of the poses, the merged cloud and the plan
  std::string tool_frame = "tool0";                         ///< the frame move_tool moves (tip_frame)
  std::string camera_frame = "camera_depth_optical_frame";  ///< nominal optical frame (hand-eye from tf)
  std::string cloud_topic = "camera/depth/points";          ///< organised depth clouds
  std::string joint_states_topic = "joint_states";          ///< settling is judged on its velocities
  std::string move_action = "arm_motion/move_tool";         ///< snake_msgs/MoveTool server
  double speed_scale = 1.0;                                 ///< of the arm's speed limits, (0, 1]
  double move_timeout_s = 240.0;                            ///< longest move to one viewpoint
  double server_wait_s = 10.0;                              ///< for the move action server
  double settle_velocity = 0.002;                           ///< rad/s: every joint slower than this is settled
  int settle_samples = 3;                                   ///< consecutive joint states below settle_velocity
  double settle_timeout_s = 20.0;                           ///< longest wait for the arm to settle
  int frames_per_view = 3;                                  ///< clouds averaged per view
  double cloud_timeout_s = 20.0;                            ///< longest wait for frames_per_view clouds
  double tf_timeout_s = 1.0;                                ///< longest wait for a transform
  std::string merged_topic = "merged_cloud";                ///< latched PointCloud2 (node namespace)
  DefaultViewpointOptions viewpoints;                       ///< `default_viewpoints:`
  PartModelOptions part_model;                              ///< `part_model:`
};

/**
 * @brief Loads the capture options (map `capture:`), every key required, unknown keys refused.
 * @throws snake_common::OptionsError naming the file and key path
 */
CaptureNodeOptions loadCaptureNodeOptions(const std::string& path);

/** @brief The same from YAML text. @param yaml_text document @param source name used in errors */
CaptureNodeOptions loadCaptureNodeOptionsFromString(const std::string& yaml_text, const std::string& source);

/**
 * @brief A camera pose (optical frame: z forward, x right, y down) at @p position looking at @p target, its x axis
 *        level (perpendicular to @p up). @throws std::invalid_argument when target and position coincide or the
 *        view direction is along up
 */
Eigen::Isometry3d lookAt(const Eigen::Vector3d& position, const Eigen::Vector3d& target, const Eigen::Vector3d& up);

/** @brief The default camera poses (world frame): per distance the axis view, then `around` views per cone angle. */
std::vector<Eigen::Isometry3d> defaultViewpoints(const DefaultViewpointOptions& options);

}  // namespace snake_vision
