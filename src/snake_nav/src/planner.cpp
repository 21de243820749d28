#include "snake_nav/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>

#include <boost/graph/astar_search.hpp>
#include <boost/graph/filtered_graph.hpp>
#include <boost/graph/grid_graph.hpp>
#include <boost/property_map/function_property_map.hpp>

namespace snake_nav {

namespace {

constexpr float kFar = 1e9f;

using Grid = boost::grid_graph<2>;
using Vertex = boost::graph_traits<Grid>::vertex_descriptor;

/// Vertex filter: the cells the robot's centre may pass.
struct Allowed {
  const std::vector<char>* ok = nullptr;
  const Grid* grid = nullptr;
  bool operator()(const Vertex& v) const { return (*ok)[get(boost::vertex_index, *grid, v)] != 0; }
};

struct FoundGoal {};

/// Stops the search at the goal.
struct GoalVisitor : boost::default_astar_visitor {
  Vertex goal;
  std::size_t* expanded;
  GoalVisitor(Vertex g, std::size_t* n) : goal(g), expanded(n) {}
  template <class G>
  void examine_vertex(const Vertex& v, const G&) {
    ++*expanded;
    if (v[0] == goal[0] && v[1] == goal[1]) throw FoundGoal();
  }
};

}  // namespace

std::string toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kStartBlocked: return "start blocked";
    case PlanStatus::kGoalOffMap: return "goal off the map";
    case PlanStatus::kGoalBlocked: return "goal in or too close to an obstacle";
    case PlanStatus::kNoPath: return "no path";
  }
  return "?";
}

CostGrid::CostGrid(const GridMap& map, const PlannerOptions& options) : map_(map), options_(options) {
  if (map.width <= 0 || map.height <= 0 || map.data.size() != static_cast<std::size_t>(map.width * map.height)) {
    throw MapError("CostGrid: empty or inconsistent map");
  }
  const std::size_t n = map.data.size();
  dist_.assign(n, kFar);
  source_.assign(n, -1);
  std::vector<int> seeds;
  for (std::size_t k = 0; k < n; ++k) {
    const int v = map.data[k];
    if (v >= options.occupied_threshold || (v < 0 && options.unknown_is_obstacle)) seeds.push_back(static_cast<int>(k));
  }
  propagate(seeds);
}

void CostGrid::propagate(std::vector<int> seeds) {
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  for (int k : seeds) {
    dist_[static_cast<std::size_t>(k)] = 0.0f;
    source_[static_cast<std::size_t>(k)] = k;
    open.push({0.0f, k});
  }
  const int w = map_.width, h = map_.height;
  const float res = static_cast<float>(map_.resolution);
  while (!open.empty()) {
    const auto [d, k] = open.top();
    open.pop();
    if (d > dist_[static_cast<std::size_t>(k)]) continue;
    const int i = k % w, j = k / w, s = source_[static_cast<std::size_t>(k)];
    const int si = s % w, sj = s / w;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const int ni = i + di, nj = j + dj;
        if ((di == 0 && dj == 0) || ni < 0 || nj < 0 || ni >= w || nj >= h) continue;
        const int nk = ni + nj * w;
        const float nd = res * std::hypot(static_cast<float>(ni - si), static_cast<float>(nj - sj));
        if (nd < dist_[static_cast<std::size_t>(nk)]) {
          dist_[static_cast<std::size_t>(nk)] = nd;
          source_[static_cast<std::size_t>(nk)] = s;
          open.push({nd, nk});
        }
      }
    }
  }
}

void CostGrid::addObstacles(const std::vector<Point2>& points) {
  std::vector<int> seeds;
  for (const Point2& p : points) {
    const int i = map_.column(p.x), j = map_.row(p.y);
    if (i < 0 || j < 0 || i >= map_.width || j >= map_.height) continue;
    const int k = i + j * map_.width;
    map_.data[static_cast<std::size_t>(k)] = GridMap::kOccupied;
    seeds.push_back(k);
  }
  propagate(seeds);
}

double CostGrid::distance(int i, int j) const {
  if (i < 0 || j < 0 || i >= map_.width || j >= map_.height) return 0.0;
  return dist_[static_cast<std::size_t>(i + j * map_.width)];
}

double CostGrid::distanceAt(const Point2& p) const { return distance(map_.column(p.x), map_.row(p.y)); }

bool CostGrid::traversable(const Point2& p) const { return distanceAt(p) > clearance(); }

bool CostGrid::segmentFree(const Point2& a, const Point2& b) const {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * map_.resolution))));
  for (int k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / n;
    if (!traversable({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)})) return false;
  }
  return true;
}

PlanResult planPath(const CostGrid& grid, const Point2& start, const Point2& goal) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult out;
  const GridMap& map = grid.map();
  const int si = map.column(start.x), sj = map.row(start.y), gi = map.column(goal.x), gj = map.row(goal.y);
  auto finish = [&](PlanStatus s, const std::string& reason) {
    out.status = s;
    out.reason = reason;
    out.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  char buf[200];
  if (gi < 0 || gj < 0 || gi >= map.width || gj >= map.height) {
    std::snprintf(buf, sizeof buf, "goal (%.3f, %.3f) is off the map", goal.x, goal.y);
    return finish(PlanStatus::kGoalOffMap, buf);
  }
  const double clearance = grid.clearance();
  if (grid.distance(gi, gj) <= clearance) {
    std::snprintf(buf, sizeof buf,
                  "goal (%.3f, %.3f) is %.3f m from an obstacle or unknown cell, the robot needs more than %.3f m",
                  goal.x, goal.y, grid.distance(gi, gj), clearance);
    return finish(PlanStatus::kGoalBlocked, buf);
  }
  const double start_dist = grid.distance(si, sj);
  if (si < 0 || sj < 0 || si >= map.width || sj >= map.height || start_dist <= 0.5 * grid.options().robot_radius) {
    std::snprintf(buf, sizeof buf, "start (%.3f, %.3f) is off the map or %.3f m from an obstacle", start.x, start.y,
                  start_dist);
    return finish(PlanStatus::kStartBlocked, buf);
  }
  // Traversable cells; near the start also those at least as clear as the start (to leave a wall's inflation).
  const int w = map.width, h = map.height;
  std::vector<char> ok(static_cast<std::size_t>(w * h), 0);
  const double near = clearance + map.resolution;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const double d = grid.distance(i, j);
      const double r = map.resolution * std::hypot(i - si, j - sj);
      ok[static_cast<std::size_t>(i + j * w)] =
          d > clearance || (r <= near && d >= std::min(start_dist, clearance) - 1e-9);
    }
  }
  Grid g(boost::array<std::size_t, 2>{{static_cast<std::size_t>(w), static_cast<std::size_t>(h)}});
  boost::filtered_graph<Grid, boost::keep_all, Allowed> fg(g, boost::keep_all(), Allowed{&ok, &g});
  const Vertex s = {{static_cast<std::size_t>(si), static_cast<std::size_t>(sj)}};
  const Vertex t = {{static_cast<std::size_t>(gi), static_cast<std::size_t>(gj)}};
  const double res = map.resolution;
  const PlannerOptions& o = grid.options();
  auto weight = boost::make_function_property_map<boost::graph_traits<Grid>::edge_descriptor, double>(
      [&](const boost::graph_traits<Grid>::edge_descriptor& e) {
        const Vertex v = e.second;
        const double d = grid.distance(static_cast<int>(v[0]), static_cast<int>(v[1]));
        const double fall = o.cost_distance > 0 ? std::max(0.0, 1.0 - (d - clearance) / o.cost_distance) : 0.0;
        return res * (1.0 + o.cost_weight * fall);
      });
  auto heuristic = [&](const Vertex& v) {
    return res * std::hypot(static_cast<double>(v[0]) - gi, static_cast<double>(v[1]) - gj);
  };
  const std::size_t n = static_cast<std::size_t>(w * h);
  std::vector<Vertex> pred(n);
  std::vector<double> dist(n, std::numeric_limits<double>::infinity()), rank(n);
  std::vector<boost::default_color_type> color(n);
  auto index = get(boost::vertex_index, g);
  dist[get(index, s)] = 0.0;
  rank[get(index, s)] = heuristic(s);
  bool found = false;
  try {
    boost::astar_search_no_init(fg, s, heuristic,
                                boost::visitor(GoalVisitor(t, &out.expanded))
                                    .predecessor_map(boost::make_iterator_property_map(pred.begin(), index))
                                    .distance_map(boost::make_iterator_property_map(dist.begin(), index))
                                    .rank_map(boost::make_iterator_property_map(rank.begin(), index))
                                    .color_map(boost::make_iterator_property_map(color.begin(), index))
                                    .weight_map(weight)
                                    .vertex_index_map(index)
                                    .distance_compare(std::less<double>())
                                    .distance_combine(std::plus<double>()));
  } catch (const FoundGoal&) {
    found = true;
  }
  if (!found) {
    std::snprintf(buf, sizeof buf, "no path from (%.3f, %.3f) to (%.3f, %.3f): %zu cells searched", start.x, start.y,
                  goal.x, goal.y, out.expanded);
    return finish(PlanStatus::kNoPath, buf);
  }
  std::vector<Point2> cells;
  for (Vertex v = t;; v = pred[get(index, v)]) {
    cells.push_back({map.origin_x + (static_cast<double>(v[0]) + 0.5) * res,
                     map.origin_y + (static_cast<double>(v[1]) + 0.5) * res});
    if (v[0] == s[0] && v[1] == s[1]) break;
  }
  std::reverse(cells.begin(), cells.end());
  cells.front() = start;
  cells.back() = goal;
  // Line-of-sight shortcutting: from each kept point, the farthest point reachable in a free straight line.  The
  // first points (the start may lie inside a wall's inflation) are kept until the path is clear.
  std::size_t k = 0;
  out.path.push_back(cells[0]);
  while (k + 1 < cells.size() && !grid.traversable(cells[k])) out.path.push_back(cells[++k]);
  while (k + 1 < cells.size()) {
    std::size_t best = k + 1;
    for (std::size_t m = cells.size() - 1; m > k + 1; --m) {
      if (grid.segmentFree(cells[k], cells[m])) {
        best = m;
        break;
      }
    }
    out.path.push_back(cells[best]);
    k = best;
  }
  for (std::size_t m = 1; m < out.path.size(); ++m)
    out.length += std::hypot(out.path[m].x - out.path[m - 1].x, out.path[m].y - out.path[m - 1].y);
  return finish(PlanStatus::kOk, "");
}

}  // namespace snake_nav
