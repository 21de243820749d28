/**
 * @file conversions.h
 * @brief Every ROS <-> snake_kinematics conversion of snake_ik (statuses, poses, joint states).
 */
#ifndef SNAKE_IK_CONVERSIONS_H
#define SNAKE_IK_CONVERSIONS_H

#include <cstdint>

#include <geometry_msgs/Pose.h>
#include <sensor_msgs/JointState.h>
#include <snake_common/joint_state.h>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/differential_ik.h"
#include "snake_kinematics/ftl.h"

namespace snake_ik {

/// @brief snake_msgs::IkStatus value of a differential / hybrid IK status.
uint8_t toMsgStatus(snake_kinematics::IkStatus status);

/**
 * @brief snake_msgs::IkStatus value of an FTL status: feed limit and spine end are UNREACHABLE (the target lies
 *        beyond what advancing along the spine can give).
 */
uint8_t toMsgStatus(snake_kinematics::FtlStatus status);

/// @brief Name of a snake_msgs::IkStatus value ("SUCCESS", ..., "INVALID_INPUT"; "UNKNOWN" otherwise).
const char* msgStatusName(uint8_t status);

/// @brief geometry_msgs/Pose -> Eigen isometry (tf2_eigen; the quaternion is normalised, a zero one gives NaN).
snake_kinematics::Pose fromMsg(const geometry_msgs::Pose& msg);
/// @brief Eigen isometry -> geometry_msgs/Pose (tf2_eigen).
geometry_msgs::Pose toMsg(const snake_kinematics::Pose& pose);

/**
 * @brief Configuration from a JointState by joint name (ArmModel::jointNames(), any order, extra joints ignored).
 * @throws snake_common::JointStateError naming the joint when one is missing, duplicated or its position is not
 *         finite
 */
snake_kinematics::DofVector fromJointState(const sensor_msgs::JointState& msg, const snake_kinematics::ArmModel& model);

/// @brief JointState (names and positions, feed first) of a configuration.
sensor_msgs::JointState toJointState(const snake_kinematics::DofVector& x, const snake_kinematics::ArmModel& model);

}  // namespace snake_ik

#endif  // SNAKE_IK_CONVERSIONS_H
