/**
 * @file kinematics.h
 * @brief Forward kinematics and the differential-operator Jacobian of the snake arm (SPEC section 4).
 *
 * All functions are allocation-free and work on fixed-size Eigen types.  See arm_model.h for the
 * configuration layout (index 0 = feed, index i = snake_joint_i) and the frame conventions.
 */
#ifndef SNAKE_KINEMATICS_KINEMATICS_H
#define SNAKE_KINEMATICS_KINEMATICS_H

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "snake_kinematics/arm_model.h"

namespace snake_kinematics {

/// Number of frames returned by linkFrames(): snake_link_0..16 and tool0.
constexpr int kNumFrames = kNumJoints + 2;
/// Index of tool0 in LinkFrames.
constexpr int kToolFrameIndex = kNumJoints + 1;

/// Frames in the mount frame: [0] = snake_link_0 (= Tx(feed)), [i] = snake_link_i, [17] = tool0.
using LinkFrames = std::array<Pose, kNumFrames>;
/// 6 x 17 Jacobian; rows [v; w] (linear first), columns in DofVector order (0 = feed).
using Jacobian = Eigen::Matrix<double, 6, kNumDof>;
/// Spatial vector [v; w] (linear first).
using Twist = Eigen::Matrix<double, 6, 1>;

/**
 * @brief Craig D-H link transform T(i-1 -> i) = Rx(alpha) * Tx(a) * Rz(q + offset) * Tz(d).
 * @param row the D-H row of joint i
 * @param q joint variable, rad (the row's theta_offset is added)
 */
Pose dhTransform(const DhRow& row, double q);
/**
 * @brief dhTransform() for a known cosine and sine of theta = q + theta_offset.
 * @param row the D-H row of joint i  @param cos_theta cos(q + offset)  @param sin_theta sin(q + offset)
 */
Pose dhTransform(const DhRow& row, double cos_theta, double sin_theta);

/**
 * @brief a * b for rigid transforms, without Eigen's general 4 x 4 product.
 * @param a left transform  @param b right transform
 */
EIGEN_ALWAYS_INLINE Pose composeRigid(const Pose& a, const Pose& b) {
  Pose out;
  out.linear().noalias() = a.linear() * b.linear();
  out.translation().noalias() = a.linear() * b.translation();
  out.translation() += a.translation();
  return out;
}

/**
 * @brief Packs a feed and 16 joint angles into a DofVector.
 * @param feed m  @param joints rad, snake_joint_1..16
 */
DofVector makeDof(double feed, const JointVector& joints);

/// @brief The 16 joint angles of a DofVector (drops the feed).
JointVector jointsOf(const DofVector& x);

/**
 * @brief Pose of tool0 in the mount frame (arm_mount), feed included: Tx(d) * T01 * ... * T(15,16) * T_tool.
 * @param model arm model
 * @param x feed and joints
 */
Pose forwardKinematics(const ArmModel& model, const DofVector& x);

/**
 * @brief Pose of tool0 in the arm base frame snake_link_0 (no feed).
 * @param model arm model
 * @param q joints snake_joint_1..16
 */
Pose forwardKinematicsBase(const ArmModel& model, const JointVector& q);

/**
 * @brief Every link frame and the tool in the mount frame.
 * @param model arm model
 * @param x feed and joints
 * @param[out] frames [0] = snake_link_0, [i] = snake_link_i (its z axis is joint i's axis), [17] = tool0
 */
void linkFrames(const ArmModel& model, const DofVector& x, LinkFrames* frames);

/**
 * @brief Jacobian by the differential-operator method (Paul; thesis eq. 2-8 ... 2-16), in the TOOL frame.
 *
 * Column i (revolute joint i, axis z_i) is built from iT_n = [n o a p] (tool0 relative to frame i) as
 * [(p x n)_z, (p x o)_z, (p x a)_z, n_z, o_z, a_z]^T; the feed column (prismatic along the mount's x) is
 * [n_x, o_x, a_x, 0, 0, 0]^T of mountT_n.  So J * dx is the tool twist [v; w] expressed in tool0:
 * v = velocity of the tool origin, w = angular velocity, both in tool0 coordinates.
 *
 * @param model arm model
 * @param x feed and joints
 * @param[out] tool_pose if not null, receives forwardKinematics(model, x) (computed on the way)
 */
Jacobian toolJacobian(const ArmModel& model, const DofVector& x, Pose* tool_pose = nullptr);

/**
 * @brief Re-expresses a tool-frame Jacobian in the mount frame: [R 0; 0 R] * J, R = tool rotation.
 * @param tool_jacobian Jacobian from toolJacobian()
 * @param tool_pose pose of tool0 in the mount frame at the same configuration
 */
Jacobian toBaseFrame(const Jacobian& tool_jacobian, const Pose& tool_pose);

/**
 * @brief Pose error of Algorithm 1: E = current^-1 * target written as [t; theta * n] in the current tool frame.
 *
 * t is E's translation, theta * n E's rotation as an axis-angle vector (|theta| <= pi).  For small errors this
 * is the tool-frame twist that moves @p current onto @p target, consistent with toolJacobian().
 * @param current current tool pose
 * @param target desired tool pose (same reference frame)
 */
Twist poseError(const Pose& current, const Pose& target);

/**
 * @brief Rotation angle (rad, in [0, pi]) of R_a^T * R_b, robust near 0 and pi.
 * @param a first pose  @param b second pose
 */
double rotationDistance(const Pose& a, const Pose& b);

}  // namespace snake_kinematics

#endif  // SNAKE_KINEMATICS_KINEMATICS_H
