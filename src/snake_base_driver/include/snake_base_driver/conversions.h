/**
 * @file conversions.h
 * @brief Every ROS <-> core conversion of the base driver node.
 */
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <sensor_msgs/JointState.h>
#include <snake_base_driver/driver_core.h>
#include <snake_common/status.h>

#include <Eigen/Geometry>
#include <string>

namespace snake_base_driver {

/** @brief The planar pose as a 3-D isometry (z = 0: base_link lies on the floor). */
Eigen::Isometry3d toIsometry(const Pose2D& p);

/** @brief ROS time of a snapshot's steady-clock instant, given one pair of readings of both clocks. */
ros::Time toRosTime(Snapshot::Clock::time_point t, Snapshot::Clock::time_point steady_now, const ros::Time& ros_now);

/** @brief odom (odom_frame -> base_frame, twist in base_frame) with the pose and twist covariances. */
nav_msgs::Odometry toOdometry(const Snapshot& s, const BaseDriverOptions& o, const ros::Time& stamp);

/** @brief The tf odom_frame -> base_frame of a snapshot. */
geometry_msgs::TransformStamped toTransform(const Snapshot& s, const BaseDriverOptions& o, const ros::Time& stamp);

/**
 * @brief joint_states of the two wheel joints, named by the options (config/base.yaml base.wheels): position since
 *        start-up, velocity reported by the motors.
 */
sensor_msgs::JointState toJointState(const Snapshot& s, const BaseDriverOptions& o, const ros::Time& stamp);

/**
 * @brief Checks a cmd_vel before it reaches the core.
 * @param[out] ignored the non-zero components a differential drive cannot follow ("linear.y = 0.2"), or ""
 * @return ok, or kInvalidArgument naming the first non-finite field as the subject ("linear.x", message
 *         "nan, not a finite number")
 *         when the command must be rejected
 */
snake_common::Status checkTwist(const geometry_msgs::Twist& t, std::string* ignored);

}  // namespace snake_base_driver
