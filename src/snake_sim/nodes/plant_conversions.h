/**
 * @file plant_conversions.h
 * @brief Conversions between the simulator's Eigen types and ROS messages (the only place the snake_sim nodes do
 *        them).
 */
#pragma once

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>

#include <Eigen/Geometry>

namespace snake_sim {
namespace plant {

/** @brief Eigen isometry -> geometry_msgs/Pose. */
inline geometry_msgs::Pose toPoseMsg(const Eigen::Isometry3d& p) {
  geometry_msgs::Pose m;
  m.position.x = p.translation().x();
  m.position.y = p.translation().y();
  m.position.z = p.translation().z();
  const Eigen::Quaterniond q(p.linear());
  m.orientation.x = q.x();
  m.orientation.y = q.y();
  m.orientation.z = q.z();
  m.orientation.w = q.w();
  return m;
}

/** @brief Eigen isometry -> geometry_msgs/Transform. */
inline geometry_msgs::Transform toTransformMsg(const Eigen::Isometry3d& p) {
  const geometry_msgs::Pose pose = toPoseMsg(p);
  geometry_msgs::Transform t;
  t.translation.x = pose.position.x;
  t.translation.y = pose.position.y;
  t.translation.z = pose.position.z;
  t.rotation = pose.orientation;
  return t;
}

/** @brief geometry_msgs/Transform -> Eigen isometry. */
inline Eigen::Isometry3d fromTransformMsg(const geometry_msgs::Transform& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  const Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  p.linear() = q.normalized().toRotationMatrix();
  return p;
}

}  // namespace plant
}  // namespace snake_sim
