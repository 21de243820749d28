/**
 * @file controller.h
 * @brief Local control of the differential base along a global path (ROS-free): pure pursuit on a look-ahead point,
 *        rotation in place when the path turns sharply, deceleration to the goal, speed scaled down by the free
 *        distance ahead in the live scan and a stop before a collision, the goal's position and heading tolerances,
 *        and the detection of a path blocked by something the map does not show (scan points on the path ahead).
 */
#ifndef SNAKE_NAV_CONTROLLER_H
#define SNAKE_NAV_CONTROLLER_H

#include <string>
#include <vector>

#include "snake_nav/planner.h"
#include "snake_nav/slam.h"

namespace snake_nav {

/// @brief Controller options (navigator.yaml `controller`).
struct ControllerOptions {
  double max_linear = 0.5;             ///< m/s (SPEC section 2: the base allows 1.0)
  double max_angular = 0.8;            ///< rad/s (the base allows 1.0)
  double linear_deceleration = 0.5;    ///< m/s^2 planned for the stop at the goal
  double min_linear = 0.03;            ///< m/s, the slowest forward speed while following
  double lookahead = 0.6;              ///< m, pure pursuit look-ahead distance along the path
  double rotate_in_place_angle = 0.6;  ///< rad: a larger heading error to the look-ahead point turns in place
  double heading_gain = 1.5;           ///< rad/s per rad for turns in place and the final heading
  double xy_tolerance = 0.05;          ///< m, goal position tolerance
  double yaw_tolerance = 0.035;        ///< rad, goal heading tolerance
  double footprint_front = 0.33;       ///< m, front edge of the footprint ahead of base_link
  double footprint_half_width = 0.25;  ///< m
  double stop_distance = 0.12;         ///< m of free space ahead of the front edge below which the base stops
  double slow_distance = 0.8;          ///< m of free space ahead below which the speed is scaled down
  double blocked_distance = 2.0;       ///< m of the path ahead checked against the scan
  double blocked_margin = 0.05;        ///< m: scan points within robot_radius + this of the path ahead block it
  int blocked_points = 4;              ///< scan points needed to call the path blocked
};

/// @brief What the controller asks for this cycle.
struct ControlCommand {
  double v = 0.0;                     ///< m/s
  double w = 0.0;                     ///< rad/s
  bool reached = false;               ///< within both tolerances: the goal is reached (v = w = 0)
  bool blocked = false;               ///< the path ahead is blocked by scan points (re-plan)
  bool stopped_for_obstacle = false;  ///< the free distance ahead is below stop_distance
  double free_distance = 0.0;         ///< m ahead of the front edge in the corridor of the footprint
  std::size_t progress = 0;           ///< index of the path segment being followed
  std::string state;                  ///< "following", "turning", "final heading", "reached", "obstacle"
};

/// @brief Follows a path to a goal pose.
class PathFollower {
 public:
  /// @brief @throws snake_common::OptionsError for invalid options
  explicit PathFollower(const ControllerOptions& options, double robot_radius);
  /// @brief A new path (start ... goal) and the goal's heading.
  void setPath(const std::vector<Point2>& path, double goal_yaw);
  /**
   * @brief One control cycle.
   * @param pose the base in the map frame
   * @param scan_base scan end points in the base frame (the live obstacles)
   * @param scan_map the same points in the map frame (blocked-path check)
   */
  ControlCommand update(const Pose2& pose, const std::vector<Point2>& scan_base, const std::vector<Point2>& scan_map);
  const std::vector<Point2>& path() const { return path_; }      ///< the path followed
  const ControllerOptions& options() const { return options_; }  ///< the options

  /// @brief Free distance ahead of the footprint's front edge in its corridor (m; large when nothing is seen).
  double freeDistance(const std::vector<Point2>& scan_base) const;
  /// @brief Scan points (map frame) within robot radius + blocked_margin of the path from @p from_index over
  ///        blocked_distance.
  std::size_t pointsOnPath(const std::vector<Point2>& scan_map, const Pose2& pose) const;

 private:
  ControllerOptions options_;
  double robot_radius_;
  std::vector<Point2> path_;
  double goal_yaw_ = 0.0;
  std::size_t segment_ = 0;
  bool final_heading_ = false;
};

/// @brief Checks @p o. @throws snake_common::OptionsError naming the key
void validate(const ControllerOptions& o);

}  // namespace snake_nav

#endif  // SNAKE_NAV_CONTROLLER_H
