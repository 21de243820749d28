/**
 * @file conversions.h
 * @brief Every ROS <-> core conversion of the base driver node.
 */
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/JointState.h>
#include <snake_base_driver/driver_core.h>

#include <string>

namespace snake_base_driver {

/** @brief odom (odom_frame -> base_frame, twist in base_frame) with the pose and twist covariances. */
nav_msgs::Odometry toOdometry(const Snapshot& s, const BaseDriverOptions& o, const ros::Time& stamp);

/** @brief The tf odom_frame -> base_frame of a snapshot. */
geometry_msgs::TransformStamped toTransform(const Snapshot& s, const BaseDriverOptions& o, const ros::Time& stamp);

/** @brief joint_states of the two wheel joints (position since start-up, velocity reported by the motors). */
sensor_msgs::JointState toJointState(const Snapshot& s, const BaseDriverOptions& o, const ros::Time& stamp);

/**
 * @brief Checks a cmd_vel before it reaches the core.
 * @param[out] problem the first non-finite field by name ("linear.x = nan"), when the command is unusable
 * @param[out] ignored the non-zero components a differential drive cannot follow ("linear.y = 0.2"), or ""
 * @return false when a field is not finite (the command must be rejected)
 */
bool checkTwist(const geometry_msgs::Twist& t, std::string* problem, std::string* ignored);

}  // namespace snake_base_driver
