/**
 * @file docking.h
 * @brief Docking of the base at the work pose by the local geometry (ROS-free).  The dock frame is the work pose
 *        itself; the geometry near it (the part's wall face and a perpendicular room wall) is a set of line segments
 *        given in the dock frame.  DockEstimator registers the scan's end points against those segments
 *        (point-to-line ICP: Gauss-Newton on x, y, yaw with a shrinking association gate, started from the
 *        localisation's estimate) and gives the base's pose in the dock frame, independent of the map's errors.
 *        DockPlanner turns an averaged estimate into a turn - drive - turn move executed on the wheel odometry.
 */
#ifndef SNAKE_NAV_DOCKING_H
#define SNAKE_NAV_DOCKING_H

#include <string>
#include <vector>

#include "snake_nav/planner.h"
#include "snake_nav/slam.h"

namespace snake_nav {

/// @brief A straight piece of the local geometry in the dock frame (the lidar sees it from either side).
struct DockSegment {
  std::string name;  ///< for messages
  Point2 a;          ///< m, end point in the dock frame
  Point2 b;          ///< m
};

/// @brief Docking options (navigator.yaml `docking`).
struct DockingOptions {
  bool enabled = true;                 ///< goals near the dock pose end with docking
  Pose2 dock_pose{3.0, 4.3, 0.0};      ///< the dock (work) pose in the map frame: where navigation aims
  double capture_radius = 0.3;         ///< m: a goal within this of dock_pose (and capture_yaw) docks
  double capture_yaw = 0.35;           ///< rad
  std::vector<DockSegment> segments;   ///< the local geometry in the dock frame
  double gate_initial = 0.25;          ///< m, first association gate (point-to-line distance)
  double gate_final = 0.05;            ///< m, last gate
  double segment_extension = 0.02;     ///< m: points projecting this far beyond a segment's ends still belong to it
  int iterations = 15;                 ///< Gauss-Newton iterations
  int min_points_per_segment = 20;     ///< a segment with fewer inliers is not seen
  int min_segments = 2;                ///< needed (two non-parallel segments fix x, y and yaw)
  double max_range = 6.0;              ///< m, longer ranges are not used
  int average_scans = 15;              ///< scans averaged standing before a decision
  double xy_tolerance = 0.002;         ///< m: the dock is reached within this (target of the servo)
  double yaw_tolerance = 0.0017;       ///< rad (0.1 deg)
  int max_moves = 8;                   ///< turn-drive-turn corrections before docking fails
  double max_correction = 0.6;         ///< m: a larger offset from the dock than this fails (wrong registration)
  double move_linear = 0.08;           ///< m/s, top speed of a correction
  double move_angular = 0.25;          ///< rad/s
  double odom_xy_tolerance = 0.0005;   ///< m, a correction step on odometry stops within this
  double odom_yaw_tolerance = 0.0005;  ///< rad
};

/// @brief Checks @p o. @throws snake_common::OptionsError naming the key
void validate(const DockingOptions& o);

/// @brief One registration of a scan against the dock geometry.
struct DockEstimate {
  bool ok = false;           ///< enough segments seen, converged
  Pose2 dock_T_base;         ///< the base in the dock frame
  double rms = 0.0;          ///< m, point-to-line residual of the inliers
  std::vector<int> inliers;  ///< per segment
  int segments_seen = 0;     ///< segments with enough inliers
  std::string reason;        ///< why not ok
};

/// @brief Point-to-line registration of scans against DockingOptions::segments.
class DockEstimator {
 public:
  /// @brief @throws snake_common::OptionsError for invalid options (no or degenerate segments)
  explicit DockEstimator(const DockingOptions& options);
  /**
   * @brief Registers @p scan_base (end points in the base frame) starting from @p prior (the base in the dock frame,
   *        e.g. from the localisation).
   */
  DockEstimate estimate(const std::vector<Point2>& scan_base, const Pose2& prior) const;

 private:
  DockingOptions options_;
};

/// @brief Mean of estimates (positions averaged, headings by their mean sine and cosine).
Pose2 averagePoses(const std::vector<Pose2>& poses);

/// @brief A correction: turn to @p first_yaw_delta, drive @p distance (negative: backwards), turn @p last_yaw_delta.
struct DockMove {
  double first_turn = 0.0;  ///< rad
  double distance = 0.0;    ///< m along the heading after the first turn
  double last_turn = 0.0;   ///< rad
  bool done = false;        ///< already within the tolerances: no move
};

/// @brief The move from @p dock_T_base to the dock origin (driving backwards when that turns less).
DockMove planDockMove(const Pose2& dock_T_base, double xy_tolerance, double yaw_tolerance);

/// @brief Scan end points in the base frame (finite ranges in [range_min, min(range_max, max_range)]).
std::vector<Point2> scanPoints(const PlanarScan& scan, double max_range);

}  // namespace snake_nav

#endif  // SNAKE_NAV_DOCKING_H
