/**
 * @file navigator_options.h
 * @brief Options of the navigator node (config/navigator.yaml, root key `navigator`): the planner, the local
 *        controller, docking at the work pose and the node's own timing, loaded through
 *        snake_common::OptionsReader (keys carry their unit; a missing, mistyped, out-of-range or unknown key is one
 *        OptionsError naming the file and the dotted key).  SI and radians in memory.
 */
#ifndef SNAKE_NAV_NAVIGATOR_OPTIONS_H
#define SNAKE_NAV_NAVIGATOR_OPTIONS_H

#include <string>

#include "snake_nav/controller.h"
#include "snake_nav/docking.h"
#include "snake_nav/options.h"
#include "snake_nav/planner.h"

namespace snake_nav {

/// @brief navigator.yaml.
struct NavigatorOptions {
  Frames frames;                  ///< frames.{map, odom, base}
  double control_rate = 20.0;     ///< Hz of the control loop (control_rate_hz)
  double scan_timeout = 0.5;      ///< s without a scan: base stopped, ERROR, goal aborted (scan_timeout_s)
  double pose_timeout = 0.5;      ///< s: tf map -> base older than this stops the base (pose_timeout_s)
  double goal_timeout = 300.0;    ///< s a goal may take (goal_timeout_s)
  int max_replans = 10;           ///< re-plans for a blocked path before the goal is aborted
  double blocked_wait = 1.0;      ///< s the base waits, stopped, before re-planning around a blocked path
  double stall_timeout = 4.0;     ///< s a motion command may leave the odometry still before the goal aborts
  double stall_distance = 0.003;  ///< m of odometry motion that counts as following the command
  double stall_angle = 0.005;     ///< rad
  double warn_std_xy = 0.10;      ///< m, localisation spread above which diagnostics WARN (from localization/pose)
  PlannerOptions planner;         ///< planner.*
  ControllerOptions controller;   ///< controller.*
  DockingOptions docking;         ///< docking.*

  /// @brief Checks every field. @throws snake_common::OptionsError naming the key
  void validate() const;
};

/// @brief Loads config/navigator.yaml. @throws snake_common::OptionsError naming the file and key
NavigatorOptions loadNavigatorOptions(const std::string& path);

}  // namespace snake_nav

#endif  // SNAKE_NAV_NAVIGATOR_OPTIONS_H
