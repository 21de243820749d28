/**
 * @file conversions.h
 * @brief Every ROS <-> core conversion of the arm driver node.
 */
#pragma once

#include <sensor_msgs/JointState.h>
#include <snake_arm_driver/driver_core.h>
#include <snake_msgs/FollowJointTrajectoryAction.h>
#include <snake_msgs/MotorStateArray.h>

namespace snake_arm_driver {

/** @brief joint_states from a snapshot; @p names the arm model's jointNames() (DofVector order). */
sensor_msgs::JointState toJointState(const Snapshot& s, const std::vector<std::string>& names, const ros::Time& stamp);

/** @brief Motor states of a snapshot. */
snake_msgs::MotorStateArray toMotorStates(const Snapshot& s, const ros::Time& stamp);

/** @brief The goal's points in the driver's RawPoint form. */
std::vector<RawPoint> toRawPoints(const trajectory_msgs::JointTrajectory& t);

/** @brief Per-DOF tolerances of a goal (0 / missing = default, negative = no check -> infinite). */
Tolerances toTolerances(const snake_msgs::FollowJointTrajectoryGoal& goal, const std::vector<std::string>& names);

/** @brief FollowJointTrajectory error code of an outcome. */
int32_t toErrorCode(TrajectoryOutcome o);

/** @brief Feedback message of a trajectory status. */
snake_msgs::FollowJointTrajectoryFeedback toFeedback(const TrajectoryStatus& s, const std::vector<std::string>& names,
                                                     const ros::Time& stamp);

}  // namespace snake_arm_driver
