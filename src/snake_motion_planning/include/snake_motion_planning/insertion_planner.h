/**
 * @file insertion_planner.h
 * @brief Insertion through narrow openings (issue 13, item 4): a collision-free, curvature-bounded spine from the
 *        arm base to a goal tip pose, planned with OMPL in R^3, and the FTL motion of the whole arm along it.
 *
 * Method (README "Insertion planner" gives the measurements behind the choices):
 * 1. The spine starts at the arm base and runs straight along the feed axis for as far as the base will feed
 *    (the base only moves along the mount's x axis, SPEC section 5), then OMPL (RRTConnect by default) finds a
 *    path from the end of that lead-in to a point lead_out before the goal on the goal's x axis for a thin sphere
 *    (search_radius): that finds the opening.  Where the full sphere (the arm's radius + margin + path_clearance)
 *    does not fit, the path is moved sideways to the nearest place where it does (centring), then shortcut by line
 *    of sight with the full sphere.
 * 2. The polyline is then shortcut by a curvature-aware rule: a vertex is dropped when the path without it can
 *    still be rounded (tip_path.h) with arcs of planning_bend_radius and stays collision-free.
 * 3. The rounded path, sampled, is interpolated into a cubic B-spline spine (snake_kinematics::CubicBSpline) in the
 *    mount frame, extended behind the base; its curvature is checked on every sample against 1 / min_bend_radius
 *    (min_bend_radius >= the virtual-path minimum of SPEC section 5, 150 mm).
 * 4. The arm is placed on the spine at the start feed (FTL placement: the pre-insertion configuration) and moved
 *    along it by Algorithm 3 (snake_kinematics::FtlSolver) in steps of ftl_step until tool0 reaches the goal, with
 *    every link cylinder checked at every step.  A failed step, a limited joint or a collision rejects the spine and
 *    planning starts again (up to max_attempts within time_limit).
 * The result is a typed status: a blocked opening is kNoPath, never a path through the obstacle.  Retrace: the
 * insertion waypoints reversed run back along the same spine (InsertionPlan::retraceWaypoints()).
 */
#ifndef SNAKE_MOTION_PLANNING_INSERTION_PLANNER_H
#define SNAKE_MOTION_PLANNING_INSERTION_PLANNER_H

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/bspline.h"
#include "snake_kinematics/ftl.h"
#include "snake_motion_planning/collision_checker.h"
#include "snake_motion_planning/tip_path.h"

namespace snake_motion_planning {

/// @brief OMPL planners offered (all geometric, in R^3).
enum class PlannerType { kRrtConnect, kRrtStar, kBitStar };

/// @brief Name of a planner as in the YAML ("rrt_connect", "rrt_star", "bit_star").
const char* toString(PlannerType type);

/// @brief Parameters of insertion planning.
struct InsertionOptions {
  PlannerType planner = PlannerType::kRrtConnect;  ///< OMPL planner
  double time_limit = 2.0;                         ///< s for the whole request (every attempt together), > 0
  double attempt_time = 0.5;                       ///< s of OMPL time per attempt, (0, time_limit]
  int max_attempts = 8;                            ///< plan / smooth / follow attempts, >= 1
  double range = 0.15;                             ///< m, RRT extension length, > 0
  double validity_resolution = 0.005;              ///< m between checked states along an OMPL motion, > 0
  double workspace_margin = 0.35;                  ///< m around the box of start and goal that bounds the search, > 0
  double path_clearance = 0.005;              ///< m added to link radius + margin for the tip sphere (chord sag), >= 0
  double search_radius = 0.02;                ///< m, sphere of the OMPL search (thin: finds narrow openings), >= 0
  double centring_radius = 0.06;              ///< m, how far a path point may move sideways to fit the full sphere, > 0
  double min_bend_radius = 0.30;              ///< m, smallest spine bend radius accepted, >= 0.150 (SPEC section 5)
  double planning_bend_radius = 0.36;         ///< m, radius of the rounding arcs, >= min_bend_radius
  double sample_spacing = 0.02;               ///< m between spine interpolation points, > 0
  double lead_out = 0.10;                     ///< m of straight path before the goal along its x axis, > 0
  double lead_in_margin = 0.05;               ///< m of extra straight lead-in beyond the estimated feed travel, >= 0
  double goal_tolerance = 0.002;              ///< m, tool0 error accepted at the end of the FTL motion, > 0
  double ftl_step = 0.01;                     ///< m of tip travel per FTL step (one waypoint each), > 0
  double approach_step = 0.5 * M_PI / 180.0;  ///< rad, largest joint change per approach waypoint, > 0
  snake_kinematics::FtlOptions ftl;           ///< Algorithm 3 parameters
  unsigned int seed = 0;                      ///< OMPL random seed (0: OMPL's own seed)

  /// @brief Throws WorldModelError naming the first invalid field.
  void validate() const;
};

/// @brief Outcome of a request.
enum class InsertionStatus {
  kSuccess,           ///< a spine and a collision-free FTL motion to the goal
  kInvalidInput,      ///< NaN / inf, a configuration outside the limits
  kStartInCollision,  ///< the arm at its start configuration touches the world
  kGoalInCollision,   ///< the goal tip position (sphere of the arm's radius + margin) touches the world
  kOutOfReach,        ///< the goal is farther than the arm plus its feed travel can follow
  kNoPath,            ///< no collision-free, curvature-bounded spine followed by the whole body within the limits
  kApproachBlocked,   ///< a spine exists but the arm cannot move from its start onto it without a collision
};

/// @brief Upper-case name ("SUCCESS", "NO_PATH", ...).
const char* toString(InsertionStatus status);

/// @brief One insertion request (world frame = the world model's frame).
struct InsertionRequest {
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();                  ///< arm_mount in the world frame
  snake_kinematics::DofVector start = snake_kinematics::DofVector::Zero();  ///< current feed and joints
  Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();  ///< tool0 goal in the world frame (its x: the heading)
};

/// @brief Result of a request.
struct InsertionPlan {
  InsertionStatus status = InsertionStatus::kInvalidInput;  ///< outcome
  std::string message;                                      ///< what went wrong, in words (empty on success)
  std::optional<snake_kinematics::CubicBSpline> spine;      ///< the spine in the mount frame (on success)
  Points tip_path;                                          ///< rounded tip path samples, world frame (base to goal)
  Points raw_path;                                          ///< OMPL's polyline after shortcutting, world frame
  /// Joint-space moves from the start configuration onto the spine (first = start, last = pre-insertion).
  std::vector<snake_kinematics::DofVector> approach;
  /// FTL motion along the spine: first = pre-insertion configuration, last = at the goal.
  std::vector<snake_kinematics::DofVector> insertion;
  double planning_time = 0.0;        ///< s, wall clock of the whole request
  int attempts = 0;                  ///< attempts used
  double min_clearance = 0.0;        ///< m, smallest link-surface clearance along approach + insertion (<= 0.25)
  double max_spine_curvature = 0.0;  ///< 1/m over the spine from the base to the goal
  double goal_error = 0.0;           ///< m, tool0 position error at the end of the insertion
  double goal_angle_error = 0.0;     ///< rad, angle between tool0's x axis and the goal's at the end
  int body_checks = 0;               ///< whole-body collision checks made on the accepted motion

  /// @brief True when status is kSuccess.
  bool success() const { return status == InsertionStatus::kSuccess; }
  /// @brief The way back out: insertion reversed (along the same spine), then approach reversed.
  std::vector<snake_kinematics::DofVector> retraceWaypoints() const;
  /// @brief approach followed by insertion (the pre-insertion configuration once).
  std::vector<snake_kinematics::DofVector> forwardWaypoints() const;
};

/**
 * @brief Insertion planning against one world snapshot.  Not thread-safe (one request at a time).
 */
class InsertionPlanner {
 public:
  /**
   * @param model arm model (copied)
   * @param checker collision checker over the world snapshot (kept by reference: must outlive the planner)
   * @param options validated here
   * @throws WorldModelError for invalid options, snake_kinematics::FtlError for an arm FTL cannot handle
   */
  InsertionPlanner(const snake_kinematics::ArmModel& model, const CollisionChecker& checker,
                   const InsertionOptions& options = InsertionOptions());
  ~InsertionPlanner();
  InsertionPlanner(const InsertionPlanner&) = delete;
  InsertionPlanner& operator=(const InsertionPlanner&) = delete;

  /// @brief Plans a request (never throws for a bad request: the status says why).
  InsertionPlan plan(const InsertionRequest& request);

  /**
   * @brief FTL along @p spine from configuration @p from by @p distance of tip arc length (negative: back out),
   *        in steps of ftl_step, checking the whole body at every step.
   * @param[out] waypoints every step's configuration (first = from)
   * @return empty on success, else why it stopped
   */
  std::string follow(const snake_kinematics::CubicBSpline& spine, const Eigen::Isometry3d& mount,
                     const snake_kinematics::DofVector& from, double distance,
                     std::vector<snake_kinematics::DofVector>* waypoints) const;

  /// @brief The options in use.
  const InsertionOptions& options() const { return options_; }

 private:
  /// True if a sphere of @p radius moved along a -> b stays free (checked every validity_resolution).
  bool segmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) const;
  /// Moves every point of @p dense whose sphere collides sideways (perpendicular to the path) to the nearest free
  /// place within centring_radius; false (and why) when one cannot be placed.
  bool centre(Points* dense, double radius, std::string* why) const;
  /// Greedy line-of-sight shortcut of a dense path with spheres of @p radius (first and last point kept).
  Points lineOfSight(const Points& dense, double radius) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
  snake_kinematics::ArmModel model_;
  const CollisionChecker& checker_;
  InsertionOptions options_;
  snake_kinematics::FtlSolver ftl_;
};

}  // namespace snake_motion_planning

#endif  // SNAKE_MOTION_PLANNING_INSERTION_PLANNER_H
