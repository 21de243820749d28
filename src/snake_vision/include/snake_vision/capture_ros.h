/**
 * @file capture_ros.h
 * @brief The ROS side of a capture (library snake_vision_ros; the core stays ROS-free): the messages the capture node
 *        publishes (snake_msgs/CaptureView per view, the scan plan, the surface mesh marker), made by one code for the
 *        node and for whoever compares with them, and a recorded bag of a capture read back into a Capture so that it
 *        can be registered and modelled again without the robot (vision_offline --bag, test_capture_bag).
 */
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <ros/time.h>
#include <snake_msgs/CaptureView.h>
#include <snake_msgs/ScanPlan.h>
#include <visualization_msgs/Marker.h>

#include "snake_vision/capture_io.h"
#include "snake_vision/scan_plan.h"
#include "snake_vision/surface.h"

namespace snake_vision {

/** @brief One captured view as a message (the cloud in @p camera_frame, the poses in @p world_frame). */
snake_msgs::CaptureView toViewMsg(const CapturedView& view, int capture, std::size_t index, std::size_t viewpoints,
                                  std::size_t frames, const ros::Time& stamp, const Eigen::Isometry3d& tool_T_camera,
                                  const std::string& world_frame, const std::string& camera_frame,
                                  const std::string& tool_frame);

/** @brief The scan plan as published on capture/scan_plan (points line by line, in @p frame). */
snake_msgs::ScanPlan toScanPlanMsg(const ScanPlanResult& plan, const std::string& frame, const ros::Time& stamp);

/** @brief The surface mesh as the TRIANGLE_LIST marker of capture/surface_marker (in @p frame). */
visualization_msgs::Marker toMeshMarker(const SurfaceMesh& mesh, const std::string& frame, const ros::Time& stamp);

/** @brief One capture found in a bag. */
struct RecordedCapture {
  int number = 0;                                  ///< the node's capture count (CaptureView.capture)
  std::size_t viewpoints = 0;                      ///< viewpoints the capture had (views that failed are missing)
  std::string tool_frame;                          ///< the frame the hand-eye hangs from
  Capture capture;                                 ///< the views (id, cloud, FK pose), frame, hand-eye; merged: as
                                                   ///< recorded on merged_cloud after the views (null if none)
  std::optional<snake_msgs::ScanPlan> plan;        ///< scan_plan recorded after the views
  std::optional<visualization_msgs::Marker> mesh;  ///< surface_marker recorded after the views
};

/**
 * @brief The captures of a bag recorded from the capture node: every snake_msgs/CaptureView on @p ns/views grouped by
 *        its capture count, and the merged cloud, scan plan and surface marker that followed each capture's views
 *        (latched messages of an earlier capture, recorded before any view, are not taken).
 * @throws std::runtime_error naming the bag and the message that cannot be read (no view at all is one)
 */
std::vector<RecordedCapture> readCaptureBag(const std::string& file, const std::string& ns = "/capture");

}  // namespace snake_vision
