/**
 * @file planner.h
 * @brief Global path planning of the base on the occupancy grid (ROS-free): the grid's obstacles (occupied and,
 *        optionally, unknown cells) inflated by the robot's radius plus a margin, a clearance cost that keeps the
 *        path away from walls, and A* on the 4-connected grid (boost::astar_search on boost::grid_graph, Boost
 *        Graph Library) followed by line-of-sight shortcutting on the inflated grid (any-angle polyline).
 */
#ifndef SNAKE_NAV_PLANNER_H
#define SNAKE_NAV_PLANNER_H

#include <cstdint>
#include <string>
#include <vector>

#include "snake_nav/grid_map.h"

namespace snake_nav {

/// @brief A point on the floor (map frame, m).
struct Point2 {
  double x = 0.0;  ///< m
  double y = 0.0;  ///< m
};

/// @brief Planner options (navigator.yaml `planner`).
struct PlannerOptions {
  double robot_radius = 0.414;      ///< m, circumscribed radius of the footprint (660 x 500 mm)
  double inflation_margin = 0.08;   ///< m added to the radius: cells nearer an obstacle are not traversable
  double cost_distance = 0.5;       ///< m beyond the inflation over which the clearance cost falls to zero
  double cost_weight = 4.0;         ///< extra cost per metre at the inflation boundary (linear fall-off)
  bool unknown_is_obstacle = true;  ///< unknown cells are obstacles
  int occupied_threshold = 50;      ///< a cell value >= this is an obstacle
};

/// @brief The grid with obstacle distances: what the planner searches and the collision checks read.
class CostGrid {
 public:
  /// @brief Computes obstacle distances of @p map (brushfire from every obstacle cell, Euclidean to its source).
  CostGrid(const GridMap& map, const PlannerOptions& options);
  /// @brief Adds obstacle points (e.g. scan end points in the map frame) and updates the distances near them.
  void addObstacles(const std::vector<Point2>& points);
  /// @brief m from the cell's centre to the nearest obstacle cell's centre (0 on an obstacle; large far away).
  double distance(int i, int j) const;
  /// @brief Distance at a point (cell lookup); 0 off the map.
  double distanceAt(const Point2& p) const;
  /// @brief True when the robot's centre may be at @p p (on the map and farther than radius + margin).
  bool traversable(const Point2& p) const;
  /// @brief True when every point of the segment a-b (sampled at half a cell) is traversable.
  bool segmentFree(const Point2& a, const Point2& b) const;
  const GridMap& map() const { return map_; }                 ///< the static map plus added obstacles
  const PlannerOptions& options() const { return options_; }  ///< the options
  double clearance() const { return options_.robot_radius + options_.inflation_margin; }  ///< m

 private:
  void propagate(std::vector<int> seeds);
  GridMap map_;
  PlannerOptions options_;
  std::vector<float> dist_;
  std::vector<int> source_;
};

/// @brief Why a plan failed (or ok).
enum class PlanStatus { kOk, kStartBlocked, kGoalOffMap, kGoalBlocked, kNoPath };

/// @brief Text of @p s (for the action result and diagnostics).
std::string toString(PlanStatus s);

/// @brief The outcome of a plan.
struct PlanResult {
  PlanStatus status = PlanStatus::kNoPath;  ///< kOk with a path
  std::vector<Point2> path;                 ///< start ... goal (polyline, shortcut)
  double length = 0.0;                      ///< m
  std::size_t expanded = 0;                 ///< A* vertices examined
  double milliseconds = 0.0;                ///< wall time of the plan
  std::string reason;                       ///< human-readable reason for a failure
};

/**
 * @brief Plans from @p start to @p goal on @p grid.  A start inside the inflation (the robot close to a wall) is
 *        allowed while it is not on an obstacle: the search leaves it by the cells of growing distance.
 */
PlanResult planPath(const CostGrid& grid, const Point2& start, const Point2& goal);

}  // namespace snake_nav

#endif  // SNAKE_NAV_PLANNER_H
