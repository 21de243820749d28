/**
 * @file spine.h
 * @brief Spines for FTL and the hybrid solver: the spine of a configuration, and spine generation by a virtual path
 *        (thesis section 3.4.2 part 2, eq. 3-34 and 3-35; SPEC section 5).
 *
 * All spines are in the mount frame (arm_mount), like ftl.h.
 */
#ifndef SNAKE_KINEMATICS_SPINE_H
#define SNAKE_KINEMATICS_SPINE_H

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/bspline.h"
#include "snake_kinematics/ftl.h"
#include "snake_kinematics/kinematics.h"

namespace snake_kinematics {

/// @brief Why a spine or virtual path was refused.
enum class SpineErrorKind {
  kInvalidInput,    ///< NaN, non-positive length, options out of range
  kRadiusTooSmall,  ///< r_v below the minimum radius (150 mm)
  kUnfollowable,    ///< the arm's joint limits cannot follow the arc
};

/// @brief Typed error of the spine tools.
class SpineError : public std::runtime_error {
 public:
  /// @param kind why  @param what description
  SpineError(SpineErrorKind kind, const std::string& what) : std::runtime_error("spine: " + what), kind_(kind) {}
  /// @brief Why the spine or path was refused.
  SpineErrorKind kind() const { return kind_; }

 private:
  SpineErrorKind kind_;
};

/// @brief How far spineFromConfiguration() extends the arm's own shape.
struct SpineExtension {
  double backward = 0.55;  ///< m along the mount x axis behind the arm base (the feed travels 0.5 m)
  double forward = 0.5;    ///< m beyond tool0 along its x axis
  double step = 0.05;      ///< m between extension points

  /// @brief Throws SpineError(kInvalidInput) naming the bad field.
  void validate() const;
};

/**
 * @brief The spine a configuration lies on: interpolates (CubicBSpline::interpolate) points on the mount x axis
 *        behind the base, the arm base, the node of every segment (FtlSolver::nodePoint(): joints 3, 5, ..., 15 and
 *        tool0) and points beyond tool0 along its x axis.  FtlSolver::place() at the same feed reproduces the joints
 *        of @p x (the nodes are on the curve).
 * @param model arm model
 * @param x configuration
 * @param extension how far to extend behind and ahead
 * @param[out] nodes if not null, the spine parameters of the base and of every node (a warm start for FTL and the
 *        hybrid solver that spares them the projection)
 * @throws SpineError for a non-finite configuration or invalid extension
 */
CubicBSpline spineFromConfiguration(const ArmModel& model, const DofVector& x,
                                    const SpineExtension& extension = SpineExtension(), FtlNodes* nodes = nullptr);

/// @brief A virtual path C_v (eq. 3-34): a circular arc tangent to the tip x axis, in the tip frame.
struct VirtualPath {
  double alpha = 0.0;   ///< rad, angle between the arc's plane and the tip's xy plane
  double radius = 0.5;  ///< r_v, m
  double length = 0.3;  ///< l_v, m (arc length)

  /**
   * @brief Point of the arc at angle beta (eq. 3-34), in the tip frame:
   *        (r sin(beta), r cos(alpha) (1 - cos(beta)), r sin(alpha) (1 - cos(beta))).
   * @param beta in [0, length / radius]
   */
  Eigen::Vector3d point(double beta) const;
  /// @brief The arc's end point p_v in the tip frame.
  Eigen::Vector3d end() const { return point(length / radius); }
};

/// @brief Parameters of spine generation.
struct VirtualPathOptions {
  double min_radius = 0.150;           ///< m, smallest r_v accepted (thesis: r_v >= 150 mm)
  double control_point_spacing = 0.2;  ///< m: p_t becomes permanent once this far from the last permanent point
  double angle_margin = 0.0;           ///< rad kept free below each joint limit when checking followability
  /// Points of C_v appended after p_t: C_v at l_v j / arc_samples for j = 1 ... arc_samples (the last is p_v).
  /// 1 is eq. 3-35 literally, [.., p_t, p_v]; that made the spine's end curl up while advancing (r_v = 0.6 m:
  /// the spine's curvature grew to 4-8 1/m within 0.3 m and the joints saturated), because one control point
  /// cannot hold the curve on the arc.  With 3 the spine keeps the arc's curvature (about 1.8 1/m, joints <= 8 deg).
  int arc_samples = 3;
  SpineExtension extension;  ///< base line behind the arm for the initial control points (forward unused)

  /// @brief Throws SpineError(kInvalidInput) naming the bad field.
  void validate() const;
};

/**
 * @brief Spine generation by virtual path (thesis Fig. 3.23, 3.24).
 *
 * Control points p = [p_0 ... p_n, p_t, (points of C_v), p_v] (eq. 3-35, with the arc sampled: see
 * VirtualPathOptions::arc_samples): p_0 ... p_n are permanent (initially points on the base line and the nodes of the
 * arm's segments, except the tip), p_t is the tip position and p_v the end of the virtual arc, both recomputed from
 * the tip pose on every update().  When p_t is control_point_spacing from p_n it becomes
 * p_(n+1).  The permanent part keeps its knots (CubicBSpline::appendControlPoint()), so the spine behind the last
 * three control points never changes shape.
 */
class VirtualPathSpine {
 public:
  /**
   * @param model arm model (copied; its segment geometry and joint limits decide followability)
   * @param options parameters (validated here)
   * @throws SpineError for invalid options
   */
  explicit VirtualPathSpine(const ArmModel& model, const VirtualPathOptions& options = VirtualPathOptions());

  /**
   * @brief Starts a spine from configuration @p x (permanent points: base line + segment nodes but the tip).
   * @param x configuration (finite)
   * @param path the first virtual path (checked as setVirtualPath())
   * @throws SpineError when the path is refused or x is not finite
   */
  void initialize(const DofVector& x, const VirtualPath& path);

  /**
   * @brief Replaces the virtual path (used from the next update() / curve()).
   * @throws SpineError(kRadiusTooSmall) below min_radius, SpineError(kUnfollowable) when the joint limits cannot
   *         follow the arc, SpineError(kInvalidInput) for NaN or non-positive values
   */
  void setVirtualPath(const VirtualPath& path);

  /**
   * @brief The arm moved: p_t = tip position, p_v = the virtual arc's end from the tip pose; p_t is made permanent
   *        when it is control_point_spacing from the last permanent point.
   * @param tip tool0 pose in the mount frame
   * @return true when a permanent control point was added
   */
  bool update(const Pose& tip);

  /// @brief The spine [p_0 ... p_n, p_t, C_v samples ..., p_v] as a cubic B-spline.
  /// @throws SpineError(kInvalidInput) before initialize()
  CubicBSpline curve() const;
  /// @brief Permanent control points p_0 ... p_n (empty before initialize()).
  CubicBSpline::Points permanentPoints() const;
  /// @brief The current virtual path.
  const VirtualPath& virtualPath() const { return path_; }

  /**
   * @brief Throws unless the arm can follow @p path: virtual segments with the arm's geometry and limits are placed
   *        along the arc from the tip (x forward, z the next yaw axis = tool0's z) with the FTL crossing of eq. 3-29;
   *        every angle they need must lie within the joint limits less angle_margin.
   * @throws SpineError as setVirtualPath()
   */
  void checkFollowable(const VirtualPath& path) const;

 private:
  ArmModel model_;
  VirtualPathOptions options_;
  VirtualPath path_;
  std::optional<CubicBSpline> permanent_;  ///< p_0 ... p_n with their knots (set by initialize())
  Eigen::Vector3d tip_point_ = Eigen::Vector3d::Zero();
  CubicBSpline::Points virtual_points_;  ///< C_v samples in the mount frame, the last is p_v
};

}  // namespace snake_kinematics

#endif  // SNAKE_KINEMATICS_SPINE_H
