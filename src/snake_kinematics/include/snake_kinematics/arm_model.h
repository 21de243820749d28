/**
 * @file arm_model.h
 * @brief Geometry and parameters of the 16-DOF snake arm, loaded from config/arm.yaml (SPEC section 4).
 *
 * Conventions used throughout snake_kinematics:
 * - SI units (m, rad).  Angles given in the YAML with a `_deg` suffix are converted to radians on load.
 * - Craig (modified) D-H: T(i-1 -> i) = Rx(alpha_(i-1)) * Tx(a_(i-1)) * Rz(theta_i + offset_i) * Tz(d_i).
 * - Configuration vector (DofVector, 17 entries) in chain order from the arm mount to the tool:
 *   index 0 (kFeedIndex) is the feed d in metres, index i = 1..16 is snake_joint_i in radians.
 * - The "mount frame" is arm_mount.  The feed translates the arm base along the mount's x axis:
 *   snake_link_0 = arm_mount * Tx(d)  (F0' = F0 * Tx(d)).
 */
#ifndef SNAKE_KINEMATICS_ARM_MODEL_H
#define SNAKE_KINEMATICS_ARM_MODEL_H

#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace snake_common {
class OptionsReader;
}  // namespace snake_common

namespace snake_kinematics {

/// Number of revolute snake joints.
constexpr int kNumJoints = 16;
/// Number of two-joint segments (each moved by three cables).
constexpr int kNumSegments = 8;
/// Cables per segment.
constexpr int kCablesPerSegment = 3;
/// Number of cables / cable motors (segment-major: motor index = 3 * segment + cable).
constexpr int kNumCables = kNumSegments * kCablesPerSegment;
/// Degrees of freedom used by IK: feed + 16 joints.
constexpr int kNumDof = kNumJoints + 1;
/// Index of the feed in a DofVector; snake_joint_i (1-based) sits at index i.
constexpr int kFeedIndex = 0;

using Pose = Eigen::Isometry3d;
/// Joint angles of snake_joint_1..16 (index 0 = snake_joint_1), rad.
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
/// Feed (index 0, m) followed by snake_joint_1..16 (rad).
using DofVector = Eigen::Matrix<double, kNumDof, 1>;

/// @brief One Craig D-H row (joint i, parameters alpha_(i-1), a_(i-1) of the preceding link).
struct DhRow {
  std::string joint;          ///< joint name, e.g. "snake_joint_1"
  double alpha = 0.0;         ///< alpha_(i-1), rad
  double a = 0.0;             ///< a_(i-1), m
  double d = 0.0;             ///< d_i, m
  double theta_offset = 0.0;  ///< added to the joint variable, rad
  double lower = 0.0;         ///< joint lower limit, rad (< 0)
  double upper = 0.0;         ///< joint upper limit, rad (> 0)
  double weight = 1.0;        ///< default IK weight w_di (>= 0; 0 freezes the joint)
  double cos_alpha = 1.0;     ///< cached cos(alpha)
  double sin_alpha = 0.0;     ///< cached sin(alpha)
};

/// @brief The prismatic feed of the drive unit along the mount's x axis.
struct FeedAxis {
  std::string joint = "feed_joint";  ///< joint name
  double lower = 0.0;                ///< m
  double upper = 0.0;                ///< m (> lower)
  double max_velocity = 0.0;         ///< m/s (> 0)
  double weight = 1.0;               ///< default IK weight against 1 per snake joint (>= 0)
};

/// @brief Cable-drive parameters (SPEC section 6, arm.yaml `cable_drive`).
struct CableDriveParams {
  double hole_radius = 0.0;           ///< m, radius of the hole circle on every disc
  double hole_spacing = 0.0;          ///< rad, angular spacing of adjacent holes
  double hole_angle_offset = 0.0;     ///< rad, angle of cable 0 of segment 0
  /// m, distance of the proximal and the distal hole disc from each joint axis along the arm (see cable_drive.h).
  /// Optional key `disc_offset`; when absent it is link radius * tan(largest |joint limit| / 2), the smallest gap
  /// at which the link faces of a joint just touch at its limit.
  double disc_offset = 0.0;
  double drum_pitch = 0.0;            ///< m, drum groove pitch
  double cable_diameter = 0.0;        ///< m
  std::array<double, kNumSegments> drum_diameter{};  ///< m, per segment
  std::array<double, kNumSegments> gear_ratio{};     ///< motor turns per drum turn, per segment
  double max_motor_speed = 0.0;       ///< rad/s
  double max_joint_step = 0.0;        ///< rad
  double slack_fraction = 0.0;        ///< fraction of a step let out at the end of a move, [0, 1)
};

/// @brief Nominal end-effector mounts relative to tool0.
struct EndEffector {
  double compliance_travel = 0.0;  ///< m, passive travel along tool x
  double compliance_tilt = 0.0;    ///< rad, passive tilt about tool y and z
  Pose probe = Pose::Identity();   ///< tool0 -> probe
  Pose camera = Pose::Identity();  ///< tool0 -> camera_link
};

/**
 * @brief Everything kinematics needs to know about the arm; a plain value type.
 *
 * Build it with loadArmModel() / parseArmModel(), which validate every value.
 */
struct ArmModel {
  std::string base_frame = "snake_link_0";  ///< arm base frame name
  std::string tip_frame = "tool0";          ///< tool frame name
  Pose mount = Pose::Identity();            ///< base_link -> arm_mount
  FeedAxis feed;                            ///< prismatic feed
  double link_diameter = 0.0;               ///< m
  std::array<DhRow, kNumJoints> dh;         ///< rows for snake_joint_1..16
  Pose tool = Pose::Identity();             ///< snake_link_16 -> tool0
  double max_joint_velocity = 0.0;          ///< rad/s per joint
  EndEffector end_effector;                 ///< probe / camera mounts
  CableDriveParams cable_drive;             ///< cable-drive parameters

  /// @brief Lower limits of the feed (index 0) and joints (1..16).
  DofVector lowerLimits() const;
  /// @brief Upper limits of the feed (index 0) and joints (1..16).
  DofVector upperLimits() const;
  /// @brief Default IK weights W_d: feed weight at index 0, joint weights at 1..16.
  DofVector defaultWeights() const;
  /// @brief True if every entry of @p x lies within [lower, upper] (inclusive, no tolerance).
  bool withinLimits(const DofVector& x) const;
  /// @brief Largest amount by which @p x exceeds a limit (0 when all limits hold); rad for joints, m for feed.
  double limitViolation(const DofVector& x) const;
  /// @brief Joint names in DofVector order: the feed joint, then snake_joint_1..16 as the D-H rows name them.
  std::vector<std::string> jointNames() const;
};

/**
 * @brief Loads and validates the arm model from a YAML file (config/arm.yaml: top-level maps `arm`, `end_effector`,
 *        `cable_drive` and nothing else).
 * @param path file path
 * @throws snake_common::OptionsError naming the file and the dotted key path ("arm.dh[3].lower_deg") on a missing
 *         key, a wrong type or row count, a NaN/inf or out-of-range value or an unknown key; kind kFile (empty key
 *         path) when the file cannot be read or parsed
 */
ArmModel loadArmModel(const std::string& path);

/**
 * @brief Parses and validates an arm model from YAML text (same format as config/arm.yaml).
 * @param yaml_text the document  @param source names the text in errors
 * @throws snake_common::OptionsError as loadArmModel()
 */
ArmModel parseArmModel(const std::string& yaml_text, const std::string& source = "<string>");

/**
 * @brief Reads the URDF-style origin `{xyz: [x, y, z], rpy_deg: [roll, pitch, yaw]}` of map @p key (the form of
 *        arm.yaml's mounts and of the scene files' poses); another key in it fails the document's finish().
 * @param parent map holding @p key  @param key name of the pose map
 * @param rpy_optional true: a missing `rpy_deg` is the identity rotation
 * @throws snake_common::OptionsError naming "key.xyz[i]" etc.
 */
Pose readOrigin(const snake_common::OptionsReader& parent, const std::string& key, bool rpy_optional = false);

/**
 * @brief URDF-style fixed-axis roll-pitch-yaw rotation, R = Rz(yaw) * Ry(pitch) * Rx(roll).
 * @param roll rad  @param pitch rad  @param yaw rad
 */
Eigen::Matrix3d rpyToRotation(double roll, double pitch, double yaw);

}  // namespace snake_kinematics

#endif  // SNAKE_KINEMATICS_ARM_MODEL_H
