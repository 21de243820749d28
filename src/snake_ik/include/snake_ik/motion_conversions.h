/**
 * @file motion_conversions.h
 * @brief The arm_motion node's conversions and checks that need no running ROS: request validation, reach,
 *        spines and their rviz markers, point clouds, trajectories, joint-space interpolation and tool paths.
 *        The node (arm_motion_server.cpp) only wires them to topics, services and actions.
 */
#ifndef SNAKE_IK_MOTION_CONVERSIONS_H
#define SNAKE_IK_MOTION_CONVERSIONS_H

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <geometry_msgs/Pose.h>
#include <sensor_msgs/PointCloud2.h>
#include <snake_msgs/Spine.h>
#include <std_msgs/Header.h>
#include <trajectory_msgs/JointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>
#include <Eigen/Geometry>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/bspline.h"
#include "snake_motion_planning/trajectory.h"

namespace snake_ik {

/// @brief Empty if @p pose has a finite position and a finite, non-zero quaternion; else a message naming @p field.
std::string checkPose(const geometry_msgs::Pose& pose, const std::string& field);

/// @brief tool0 -> tip of a tip frame name: "" / "tool0" identity, "probe" the probe mount; false for another name.
bool tipOffset(const snake_kinematics::ArmModel& model, const std::string& tip_frame, snake_kinematics::Pose* offset);

/**
 * @brief How far (m) a tool0 position (arm_mount frame) lies beyond the straight arm's reach from any feed position:
 *        distance to the feed axis segment the arm base slides on minus the arm length base -> tool0; <= 0 inside.
 */
double outOfReach(const snake_kinematics::ArmModel& model, const Eigen::Vector3d& tool0_in_mount);

/// @brief The configuration clamped into the joint and feed limits (measured states sit a hair outside them).
snake_kinematics::DofVector clampToLimits(const snake_kinematics::ArmModel& model, snake_kinematics::DofVector x);

/// @brief Spine message of a B-spline: control points [0, committed) are permanent, the rest virtual.
snake_msgs::Spine toSpineMsg(const snake_kinematics::CubicBSpline& spine, std::uint32_t committed,
                             const std_msgs::Header& header);

/**
 * @brief rviz markers of a spine in namespace @p ns: the committed part (solid line strip), the virtual part
 *        (thinner, another colour) and the control points.  Sampled every 10 mm.
 * @param committed_parameter curve parameter where the committed part ends
 */
visualization_msgs::MarkerArray spineMarkers(const snake_kinematics::CubicBSpline& spine, double committed_parameter,
                                             const std_msgs::Header& header, const std::string& ns,
                                             const std::array<float, 3>& rgb);

/// @brief Points (x, y, z float32) as a PointCloud2.
sensor_msgs::PointCloud2 toCloud(const std::vector<Eigen::Vector3d>& points, const std_msgs::Header& header);

/**
 * @brief Every @p stride-th finite point of a cloud with float32 fields x, y, z, transformed by @p to_world.
 * @throws std::invalid_argument when the cloud has no x, y, z float32 fields
 */
std::vector<Eigen::Vector3d> fromCloud(const sensor_msgs::PointCloud2& cloud, int stride,
                                       const Eigen::Isometry3d& to_world);

/// @brief A time-parameterised trajectory as trajectory_msgs (positions, velocities, time_from_start).
trajectory_msgs::JointTrajectory toTrajectoryMsg(const snake_motion_planning::JointTrajectory& trajectory);

/// @brief Joint-space line a -> b with no coordinate changing more than @p step (rad; the feed by step x 0.1 m).
std::vector<snake_kinematics::DofVector> interpolateJoints(const snake_kinematics::DofVector& a,
                                                           const snake_kinematics::DofVector& b, double step);

/// @brief IK callback of a tool path: tool0 target (arm_mount) and seed -> solution; false with a reason.
using ToolPathIk = std::function<bool(const snake_kinematics::Pose& target, const snake_kinematics::DofVector& seed,
                                      snake_kinematics::DofVector* solution, std::string* why)>;

/// @brief Result of planToolPath().
struct ToolPathPlan {
  int error_code = 0;     ///< FollowToolPathResult codes: 0 SUCCESS, 1 INVALID_INPUT, 2 UNREACHABLE, 3 JOINT_JUMP
  std::string message;    ///< why, naming the point
  int failed_point = -1;  ///< plan point at fault
  std::vector<snake_kinematics::DofVector> configurations;  ///< seed first, then one per interpolated pose
  std::vector<snake_kinematics::Pose> desired;              ///< tip (not tool0) pose of each configuration, arm_mount
  std::vector<int> point_config;                            ///< index into configurations of every plan point
  double max_joint_step = 0.0;  ///< rad (feed: m x 10), largest change between configurations
};

/**
 * @brief Interpolates the tip poses (arm_mount) every @p step (position linear, orientation slerp), solves IK for
 *        each seeded by the previous solution (the first by @p seed: the move from the seed to point 0 included)
 *        and refuses a change of any joint larger than @p max_joint_step (JOINT_JUMP naming the point).
 * @param tip tool0 -> tip
 */
ToolPathPlan planToolPath(const snake_kinematics::ArmModel& model, const std::vector<snake_kinematics::Pose>& tips,
                          const snake_kinematics::Pose& tip, const snake_kinematics::DofVector& seed, double step,
                          double max_joint_step, const ToolPathIk& ik);

/**
 * @brief Largest distance (m) of the commanded tip path (FK of the trajectory sampled @p samples_per_piece times per
 *        piece) to the desired polyline of tip positions (@p desired, arm_mount).
 */
double pathDeviation(const snake_kinematics::ArmModel& model, const snake_motion_planning::JointTrajectory& trajectory,
                     const snake_kinematics::Pose& tip, const std::vector<snake_kinematics::Pose>& desired,
                     int samples_per_piece);

}  // namespace snake_ik

#endif  // SNAKE_IK_MOTION_CONVERSIONS_H
