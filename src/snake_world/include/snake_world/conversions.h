/**
 * @file conversions.h
 * @brief Every ROS <-> core conversion of snake_world, used by the nodes only (the core library has no ROS
 *        dependency).
 */
#ifndef SNAKE_WORLD_CONVERSIONS_H
#define SNAKE_WORLD_CONVERSIONS_H

#include <string>

#include <diagnostic_msgs/DiagnosticStatus.h>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <ros/node_handle.h>
#include <ros/time.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include "snake_kinematics/arm_model.h"
#include "snake_world/collision.h"
#include "snake_world/depth_camera.h"
#include "snake_world/lidar.h"
#include "snake_world/scene.h"

namespace snake_world {

/// @brief geometry_msgs/Transform -> Eigen isometry.
Pose fromMsg(const geometry_msgs::Transform& msg);

/// @brief geometry_msgs/Pose -> Eigen isometry.
Pose fromMsg(const geometry_msgs::Pose& msg);

/// @brief Eigen isometry -> geometry_msgs/Pose.
geometry_msgs::Pose toPoseMsg(const Pose& pose);

/**
 * @brief Organised cloud -> PointCloud2 with float32 fields x, y, z (point_step 12), is_dense false.
 * @param cloud source  @param frame frame_id  @param stamp header stamp  @param[out] msg destination
 */
void toMsg(const OrganizedCloud& cloud, const std::string& frame, const ros::Time& stamp,
           sensor_msgs::PointCloud2* msg);

/**
 * @brief Organised cloud -> depth image as a RealSense driver publishes it: 16UC1, depth z in millimetres, 0 where
 *        there is no return (or beyond 65.535 m).
 * @param cloud source  @param frame frame_id  @param stamp header stamp  @param[out] msg destination
 */
void toDepthImage(const OrganizedCloud& cloud, const std::string& frame, const ros::Time& stamp,
                  sensor_msgs::Image* msg);

/**
 * @brief Intrinsics -> CameraInfo (plumb_bob, zero distortion).
 * @param k intrinsics  @param frame frame_id  @param stamp header stamp
 */
sensor_msgs::CameraInfo toCameraInfo(const Intrinsics& k, const std::string& frame, const ros::Time& stamp);

/**
 * @brief One lidar revolution -> LaserScan: angles and range limits from the options, scan_time = 1 / rate,
 *        time_increment 0 (every beam from the stamp's pose), ranges as the scan's (REP-117), no intensities.
 * @param scan source  @param options the lidar's options  @param frame frame_id  @param stamp header stamp
 * @param[out] msg destination
 */
void toMsg(const LidarScan& scan, const LidarOptions& options, const std::string& frame, const ros::Time& stamp,
           sensor_msgs::LaserScan* msg);

/**
 * @brief The scene as rviz markers: one TRIANGLE_LIST per solid (namespace "scene") and one marker per defect
 *        (namespace "defects", red; ground truth, published only under sim/).
 * @param scene scene  @param chord_tolerance m, tessellation of curved surfaces for display
 * @param stamp header stamp
 */
visualization_msgs::MarkerArray toMarkers(const Scene& scene, double chord_tolerance, const ros::Time& stamp);

/**
 * @brief Picks feed_joint and snake_joint_1..16 out of a JointState by name into @p x; entries the message lacks
 *        keep their value.
 * @param msg joint state  @param model joint names  @param[in,out] x configuration
 * @param[in,out] seen one flag per DofVector index, set for every joint found
 */
void updateFromJointState(const sensor_msgs::JointState& msg, const snake_kinematics::ArmModel& model,
                          snake_kinematics::DofVector* x, std::array<bool, snake_kinematics::kNumDof>* seen);

/**
 * @brief Collision report -> DiagnosticStatus: level OK when clear, ERROR in collision; values in_collision,
 *        min_distance (m), closest_link, closest_object, contacts (count) and contact_<i> = "link|object".
 * @param report report  @param name status name
 */
diagnostic_msgs::DiagnosticStatus toDiagnosticStatus(const CollisionReport& report, const std::string& name);

/**
 * @brief Reads the camera options from private parameters (keys as the CameraOptions fields; angles with _deg),
 *        defaults from CameraOptions, and validates them.
 * @param pnh private node handle
 * @throws ConfigError naming the parameter ("~<key>")
 */
CameraOptions readCameraOptions(const ros::NodeHandle& pnh);

/**
 * @brief Reads a pose offset from parameters <prefix>_xyz (m, 3 numbers) and <prefix>_rpy_deg (3 numbers).
 * @param pnh private node handle  @param prefix parameter prefix  @param default_xyz m  @param default_rpy_deg deg
 * @throws ConfigError naming the parameter when a list has the wrong length or a non-finite entry
 */
Pose readPoseOffset(const ros::NodeHandle& pnh, const std::string& prefix, const Eigen::Vector3d& default_xyz,
                    const Eigen::Vector3d& default_rpy_deg);

}  // namespace snake_world

#endif  // SNAKE_WORLD_CONVERSIONS_H
