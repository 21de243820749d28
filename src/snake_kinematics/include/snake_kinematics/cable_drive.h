/**
 * @file cable_drive.h
 * @brief Joint angles <-> 24 cable lengths <-> 24 cable-motor angles (SPEC section 6, thesis section 3.3.2).
 *
 * ## Indexing
 * Segment s = 0..7 is joints (2s+1, 2s+2) (1-based joint names).  Cable k = 0..2 of segment s is cable/motor
 * index 3 s + k (segment-major).  The feed motor is not part of this mapping.
 *
 * ## Geometric model
 * - Hole angle: cable k of segment s runs parallel to the arm axis at the angle
 *   phi_sk = hole_angle_offset + (s + 8 k) * hole_spacing around the arm, measured in the y-z plane of
 *   snake_link_0 on the straight arm, from +y towards +z (15 deg spacing: 24 holes, a segment's three 120 deg apart).
 * - Joint frames: let F_j be frame snake_link_j at theta_j + offset_j = 0 (the D-H frame of joint j before its
 *   rotation).  On the straight arm F_j is snake_link_0 turned about x by beta_j = alpha_0 + ... + alpha_(j-1), so
 *   the hole of angle phi sits at y = r cos(phi - beta_j), z = r sin(phi - beta_j) in F_j (r = hole_radius).
 * - Holes at a joint: every joint j has a proximal disc fixed to link j-1 and a distal disc fixed to link j, each
 *   h = disc_offset from the joint axis along the arm.  Cable holes: P = (-h, y, z) in F_j and D = (h, y, z) in
 *   snake_link_j, so the free cable across joint j is
 *       g_j = | Rz(theta_j) D - P | = 2 (h cos(theta_j / 2) - y sin(theta_j / 2))
 *   (positive for |theta| within the limits, checked on load; d_j cancels because Tz commutes with Rz).
 * - A cable of segment s crosses joints 1 ... 2s+2 and ends on the distal disc of joint 2s+2.  Its length is the
 *   polyline from its hole on the proximal disc of joint 1 to that end: the gaps g_1 ... g_(2s+2) plus the rigid
 *   runs inside the links between consecutive joints, (a_j - 2h) for j = 1 ... 2s+1.  Hence every upstream joint
 *   changes every downstream cable (coupling); on the straight arm the length is the joint spacing plus 2h.
 *
 * ## Motors
 * Motor angle (rad) of cable i in segment s:  m_i = 2 pi * ratio_s * dl_i / sqrt(pitch^2 + (pi (D_s + d))^2)
 * with dl_i = L_i(q) - L_i(0): the SPEC formula in radians.  Zero motor angles = all joints at 0 (the straight arm,
 * D-H offsets being 0 in arm.yaml); a positive angle pays cable out (lengthens it), a negative one winds it in.
 */
#ifndef SNAKE_KINEMATICS_CABLE_DRIVE_H
#define SNAKE_KINEMATICS_CABLE_DRIVE_H

#include <array>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "snake_kinematics/arm_model.h"

namespace snake_kinematics {

/// 24 values, one per cable / cable motor, index 3 * segment + cable.
using CableVector = Eigen::Matrix<double, kNumCables, 1>;
/// d(cable lengths) / d(joint angles), 24 x 16 (block lower-triangular: cable of segment s ignores joints > 2s+2).
using CableJacobian = Eigen::Matrix<double, kNumCables, kNumJoints>;

/// @brief Thrown when motorAnglesToJoints() cannot find joint angles for the given motor angles.
class CableDriveError : public std::runtime_error {
 public:
  explicit CableDriveError(const std::string& what) : std::runtime_error(what) {}
};

/// @brief Diagnostics of the motor -> joint inversion.
struct CableInverseInfo {
  int iterations = 0;         ///< Gauss-Newton iterations
  double residual_rms = 0.0;  ///< m, RMS of L(q) - L(requested) over the 24 cables
  bool converged = false;     ///< step below tolerance
};

/// @brief The cable-drive mapping of one arm (immutable, thread-safe).
class CableDrive {
 public:
  /// @param model arm model (uses dh, joint limits and cable_drive)
  explicit CableDrive(const ArmModel& model);

  /// @brief Cable lengths L(q), m.
  CableVector cableLengths(const JointVector& q) const;

  /// @brief L(q) - L(0), m.
  CableVector lengthChanges(const JointVector& q) const;

  /// @brief dL/dq (analytic).
  CableJacobian lengthJacobian(const JointVector& q) const;

  /**
   * @brief Joint angles -> the 24 cable-motor angles (rad; 0 = all joints at 0).
   * @param q snake_joint_1..16, rad
   */
  CableVector jointsToMotorAngles(const JointVector& q) const;

  /**
   * @brief Motor angles -> joint angles by Gauss-Newton on the 24 length equations (least squares).
   * @param motor_angles rad, index 3 * segment + cable
   * @param seed start of the iteration (the last known joints make it 2-3 iterations)
   * @throws CableDriveError when the iteration does not converge or the input is not finite
   */
  JointVector motorAnglesToJoints(const CableVector& motor_angles, const JointVector& seed = JointVector::Zero()) const;

  /// @brief As above, reporting iterations and the residual instead of throwing on a large residual.
  JointVector motorAnglesToJoints(const CableVector& motor_angles, const JointVector& seed,
                                  CableInverseInfo* info) const;

  /// @brief Motor rad per metre of cable for @p segment: 2 pi ratio / sqrt(pitch^2 + (pi (D + d))^2).
  double motorAnglePerMetre(int segment) const { return motor_per_metre_[segment]; }

  /// @brief y coordinate (lever) of cable @p cable (0..23) at joint @p joint (1-based) in F_joint, m.
  double holeLever(int joint, int cable) const { return lever_[joint - 1][cable]; }

  /// @brief Hole angle phi of cable @p cable around the arm, rad.
  double holeAngle(int cable) const;

  /// @brief Index of the last joint (1-based) that cable @p cable crosses: 2 * segment + 2.
  static int lastJoint(int cable) { return 2 * (cable / kCablesPerSegment) + 2; }

 private:
  CableDriveParams params_;
  std::array<double, kNumJoints> theta_offset_{};
  std::array<std::array<double, kNumCables>, kNumJoints> lever_{};  ///< y of each hole in F_j
  CableVector rigid_length_;                                        ///< sum of (a_j - 2h) along each cable
  CableVector straight_length_;                                     ///< L(straight arm)
  std::array<double, kNumSegments> motor_per_metre_{};
};

}  // namespace snake_kinematics

#endif  // SNAKE_KINEMATICS_CABLE_DRIVE_H
