/**
 * @file collision_checker.h
 * @brief Collision checks and clearance of the arm's link cylinders (Ø90 mm plus a margin) against the world model,
 *        with FCL's OcTree over a snapshot of the OctoMap (issue 13, item 3).  The FCL headers stay in
 *        collision_checker.cpp.
 */
#ifndef SNAKE_MOTION_PLANNING_COLLISION_CHECKER_H
#define SNAKE_MOTION_PLANNING_COLLISION_CHECKER_H

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "snake_kinematics/arm_model.h"
#include "snake_motion_planning/world_model.h"

namespace snake_motion_planning {

/// @brief Parameters of the arm's collision body.
struct CollisionOptions {
  double margin = 0.010;       ///< m added to the link radius in collision checks (not in clearance), >= 0
  double tool_length = 0.072;  ///< m of tool beyond tool0 along its x axis, checked as a link (the probe), >= 0

  /// @brief Throws WorldModelError naming the first invalid field.
  void validate() const;
};

/**
 * @brief The arm's links as cylinders in the world frame: one per pair of consecutive distinct joint origins from the
 *        arm base (snake_link_0) to tool0, plus tool0 -> tool0 + tool_length x when tool_length > 0.
 * @param model arm model (link radius = link_diameter / 2)
 * @param mount arm_mount in the world frame
 * @param x feed and joints
 * @param tool_length m beyond tool0
 */
std::vector<LinkSegment> armLinkSegments(const snake_kinematics::ArmModel& model, const Eigen::Isometry3d& mount,
                                         const snake_kinematics::DofVector& x, double tool_length);

/// @brief Result of a body check.
struct BodyCheck {
  bool collision = false;  ///< some link (radius + margin) touches an occupied cell
  int first_link = -1;     ///< index of the first colliding link, -1 when none
};

/**
 * @brief Collision queries against one snapshot of the world model (immutable after construction; the const
 *        methods may be called from several threads only if FCL's are, so keep one checker per thread).
 */
class CollisionChecker {
 public:
  /**
   * @param tree OctoMap snapshot (WorldModel::snapshot()); must not be null
   * @param options validated here
   * @throws WorldModelError for a null tree or invalid options
   */
  CollisionChecker(std::shared_ptr<const octomap::OcTree> tree, const CollisionOptions& options);
  ~CollisionChecker();
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  /// @brief True if a sphere of @p radius at @p centre touches an occupied cell (no margin added).
  bool sphereInCollision(const Eigen::Vector3d& centre, double radius) const;
  /// @brief True if the cylinder of @p link grown by @p extra (in radius and at both ends) touches an occupied cell.
  bool linkInCollision(const LinkSegment& link, double extra) const;
  /// @brief Every link checked grown by the margin (radius and ends).
  BodyCheck checkBody(const std::vector<LinkSegment>& links) const;
  /**
   * @brief Smallest distance from the links' cylinder surfaces (no margin) to an occupied cell, m, found by bisection
   *        on the growth of the cylinders (linkInCollision()) with collision queries: a lower bound (exact side-on and
   *        end-on, up to 41 % low towards an end's rim), within @p precision, 0 when one touches, @p cap when
   *        everything is at least that far.
   */
  double clearance(const std::vector<LinkSegment>& links, double cap = 0.1, double precision = 2.5e-4) const;
  /// @brief The same by FCL's distance query (exact for the cell boxes, slower); +inf for an empty world.
  double distance(const std::vector<LinkSegment>& links) const;
  /// @brief Smallest distance from a sphere's surface to an occupied cell (0 when touching, +inf when empty).
  double sphereClearance(const Eigen::Vector3d& centre, double radius) const;
  /// @brief The options in use.
  const CollisionOptions& options() const { return options_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  CollisionOptions options_;
};

/// @brief Result of checking a whole joint-space motion (checkMotion()).
struct MotionCheck {
  bool collision = false;   ///< some intermediate configuration touches the world model
  std::size_t segment = 0;  ///< waypoint index i: the contact lies between waypoints i and i + 1 (or at i)
  double fraction = 0.0;    ///< of the way from waypoint i to i + 1, [0, 1]
  int link = -1;            ///< first colliding link (armLinkSegments() index; the last one is the tool)
  Eigen::Vector3d link_start = Eigen::Vector3d::Zero();  ///< that link's axis at the contact, world frame, m
  Eigen::Vector3d link_end = Eigen::Vector3d::Zero();
  std::size_t checks = 0;  ///< body checks made
  double max_step = 0.0;   ///< largest displacement of any link end between two checked configurations, m
  /// @brief "" when free, else e.g. "link 15 (of 17, the last is the tool) touches the world model between
  ///        waypoints 3 and 4 of 40 (at 40 % of that step), its axis from (x y z) to (x y z) m".
  std::string describe(std::size_t waypoints) const;
};

/**
 * @brief Checks the joint-space motion through @p waypoints (linear interpolation between consecutive ones) against
 *        the world model: every segment is subdivided so that no link end (nor the tool end) moves more than
 *        @p max_displacement between two checked configurations, and each configuration is checked grown by the
 *        margin (checkBody()).  With max_displacement <= the margin, every cell the cylinders sweep lies within the
 *        margin of some checked configuration (up to the chord of a rotation over that step).
 * @param waypoints at least one configuration
 * @param max_displacement m, > 0
 * @throws std::invalid_argument for no waypoints or a non-positive step
 */
MotionCheck checkMotion(const CollisionChecker& checker, const snake_kinematics::ArmModel& model,
                        const Eigen::Isometry3d& mount, const std::vector<snake_kinematics::DofVector>& waypoints,
                        double max_displacement);

}  // namespace snake_motion_planning

#endif  // SNAKE_MOTION_PLANNING_COLLISION_CHECKER_H
