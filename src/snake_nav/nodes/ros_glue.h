// ROS <-> snake_nav conversions shared by the nodes (header-only, nodes only).
#ifndef SNAKE_NAV_NODES_ROS_GLUE_H
#define SNAKE_NAV_NODES_ROS_GLUE_H

#include <cmath>
#include <string>

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2/utils.h>
#include <tf2_ros/buffer.h>

#include "snake_nav/grid_map.h"
#include "snake_nav/slam.h"

namespace snake_nav_nodes {

/// @brief Planar pose of a transform (its yaw; roll and pitch ignored).
inline snake_nav::Pose2 toPose2(const geometry_msgs::Transform& t) {
  return {t.translation.x, t.translation.y, tf2::getYaw(t.rotation)};
}

/// @brief A planar pose as a transform message.
inline geometry_msgs::Transform toTransform(const snake_nav::Pose2& p) {
  geometry_msgs::Transform t;
  t.translation.x = p.x;
  t.translation.y = p.y;
  t.rotation.z = std::sin(0.5 * p.yaw);
  t.rotation.w = std::cos(0.5 * p.yaw);
  return t;
}

/// @brief The scan with its mounting pose @p base_T_laser.
inline snake_nav::PlanarScan toScan(const sensor_msgs::LaserScan& msg, const snake_nav::Pose2& base_T_laser) {
  snake_nav::PlanarScan s;
  s.ranges = msg.ranges;
  s.angle_min = msg.angle_min;
  s.angle_increment = msg.angle_increment;
  s.range_min = msg.range_min;
  s.range_max = msg.range_max;
  s.mount = base_T_laser;
  return s;
}

/// @brief nav_msgs/OccupancyGrid of @p map.
inline void toMsg(const snake_nav::GridMap& map, const std::string& frame, const ros::Time& stamp,
                  nav_msgs::OccupancyGrid* msg) {
  msg->header.frame_id = frame;
  msg->header.stamp = stamp;
  msg->info.map_load_time = stamp;
  msg->info.resolution = static_cast<float>(map.resolution);
  msg->info.width = static_cast<std::uint32_t>(map.width);
  msg->info.height = static_cast<std::uint32_t>(map.height);
  msg->info.origin.position.x = map.origin_x;
  msg->info.origin.position.y = map.origin_y;
  msg->info.origin.orientation.w = 1.0;
  msg->data = map.data;
}

/**
 * @brief The poses a scan needs from tf: the laser's mount in the base frame (looked up once, kept in
 *        @p base_T_laser with @p have_mount set) and the odometry pose odom -> base at the scan's stamp.
 * @return false with the reason in @p error when tf has not got them (the scan is to be skipped)
 */
inline bool lookupScanPoses(const tf2_ros::Buffer& buffer, const std::string& odom_frame, const std::string& base_frame,
                            const sensor_msgs::LaserScan& scan, bool* have_mount, snake_nav::Pose2* base_T_laser,
                            snake_nav::Pose2* odom_T_base, std::string* error) {
  try {
    if (!*have_mount) {
      *base_T_laser =
          toPose2(buffer.lookupTransform(base_frame, scan.header.frame_id, ros::Time(0), ros::Duration(1.0)).transform);
      *have_mount = true;
    }
    *odom_T_base =
        toPose2(buffer.lookupTransform(odom_frame, base_frame, scan.header.stamp, ros::Duration(0.2)).transform);
    return true;
  } catch (const tf2::TransformException& e) {
    *error = std::string("tf: ") + e.what();
    return false;
  }
}

/// @brief String parameter @p name of @p pnh, or a ConfigError-like runtime_error naming it.
inline std::string requiredPath(const ros::NodeHandle& pnh, const std::string& name, const std::string& example) {
  std::string path;
  if (!pnh.getParam(name, path) || path.empty()) {
    throw std::runtime_error("~" + name + ": missing: the path of a file such as " + example);
  }
  return path;
}

}  // namespace snake_nav_nodes

#endif  // SNAKE_NAV_NODES_ROS_GLUE_H
