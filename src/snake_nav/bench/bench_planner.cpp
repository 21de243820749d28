// bench_planner: the global planner choice, measured on the shipped plant_room map (417 x 411 cells of 25 mm) from the
// start to the work pose and across the south room.  Compares snake_nav::planPath (A* of the Boost Graph Library on
// the 4-connected grid with a clearance cost, line-of-sight shortcut) with MRPT's grid planner
// mrpt::nav::PlannerSimple2D (libmrpt-nav-dev: wavefront on the grid grown by the robot radius), both with the
// robot radius + margin of config/navigator.yaml: wall time (median of 10), path length, the closest approach of the
// path to an obstacle cell.  Prints JSON.
// Usage: bench_planner [map.yaml] [navigator.yaml]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <string>
#include <vector>

#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/nav/planners/PlannerSimple2D.h>
#include <mrpt/poses/CPose2D.h>

#include "snake_nav/grid_map.h"
#include "snake_nav/navigator_options.h"
#include "snake_nav/planner.h"

namespace sn = snake_nav;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Length and the smallest obstacle distance along a polyline (sampled at 1 cm).
void measure(const sn::CostGrid& grid, const std::vector<sn::Point2>& path, double* length, double* clearance) {
  *length = 0.0;
  *clearance = 1e9;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const double l = std::hypot(path[k].x - path[k - 1].x, path[k].y - path[k - 1].y);
    *length += l;
    const int n = std::max(1, static_cast<int>(l / 0.01));
    for (int m = 0; m <= n; ++m) {
      const double t = static_cast<double>(m) / n;
      *clearance = std::min(*clearance, grid.distanceAt({path[k - 1].x + t * (path[k].x - path[k - 1].x),
                                                         path[k - 1].y + t * (path[k].y - path[k - 1].y)}));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string map_path = argc > 1 ? argv[1] : "config/maps/plant_room.yaml";
  const std::string config = argc > 2 ? argv[2] : "config/navigator.yaml";
  try {
    const sn::GridMap map = sn::loadMapFile(map_path);
    const sn::NavigatorOptions o = sn::loadNavigatorOptions(config);
    const auto t_grid = std::chrono::steady_clock::now();
    const sn::CostGrid grid(map, o.planner);
    const double grid_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_grid).count();
    mrpt::maps::COccupancyGridMap2D mg;
    mg.setSize(static_cast<float>(map.origin_x), static_cast<float>(map.origin_x + map.width * map.resolution),
               static_cast<float>(map.origin_y), static_cast<float>(map.origin_y + map.height * map.resolution),
               static_cast<float>(map.resolution), 0.5f);
    for (int j = 0; j < map.height; ++j)
      for (int i = 0; i < map.width; ++i) {
        const int v = map.at(i, j);
        mg.setCell(i, j, v < 0 ? 0.5f : (v >= o.planner.occupied_threshold ? 0.0f : 1.0f));  // p(free)
      }
    mrpt::nav::PlannerSimple2D mp;
    mp.robotRadius = static_cast<float>(o.planner.robot_radius + o.planner.inflation_margin);
    mp.occupancyThreshold = 0.5f;
    mp.minStepInReturnedPath = 0.05f;
    struct Case {
      const char* name;
      sn::Point2 a, b;
    };
    const Case cases[] = {{"start_to_work_pose", {0.0, 0.0}, {3.0, 4.3}}, {"south_room", {-1.0, 0.5}, {5.5, -1.5}}};
    std::printf(
        "{\"map\": \"%s\", \"cells\": [%d, %d], \"resolution_m\": %.3f, \"clearance_m\": %.3f, "
        "\"distance_transform_ms\": %.1f, \"cases\": [",
        map_path.c_str(), map.width, map.height, map.resolution, grid.clearance(), grid_ms);
    bool first = true;
    for (const Case& c : cases) {
      std::vector<double> t_bgl, t_mrpt;
      sn::PlanResult r;
      std::deque<mrpt::math::TPoint2D> mpath;
      bool not_found = true;
      for (int k = 0; k < 10; ++k) {
        r = sn::planPath(grid, c.a, c.b);
        t_bgl.push_back(r.milliseconds);
        mpath.clear();
        const auto t0 = std::chrono::steady_clock::now();
        mp.computePath(mg, mrpt::poses::CPose2D(c.a.x, c.a.y, 0), mrpt::poses::CPose2D(c.b.x, c.b.y, 0), mpath,
                       not_found);
        t_mrpt.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      }
      std::vector<sn::Point2> mp2;
      for (const auto& p : mpath) mp2.push_back({p.x, p.y});
      double l1 = 0, c1 = 0, l2 = 0, c2 = 0;
      measure(grid, r.path, &l1, &c1);
      if (!not_found) measure(grid, mp2, &l2, &c2);
      std::printf(
          "%s{\"case\": \"%s\", \"boost_astar\": {\"status\": \"%s\", \"ms\": %.2f, \"points\": %zu, "
          "\"length_m\": %.3f, \"min_clearance_m\": %.3f}, \"mrpt_planner_simple_2d\": {\"found\": %s, "
          "\"ms\": %.2f, \"points\": %zu, \"length_m\": %.3f, \"min_clearance_m\": %.3f}}",
          first ? "" : ", ", c.name, sn::toString(r.status).c_str(), median(t_bgl), r.path.size(), l1, c1,
          not_found ? "false" : "true", median(t_mrpt), mpath.size(), l2, c2);
      first = false;
    }
    std::printf("]}\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_planner: %s\n", e.what());
    return 1;
  }
  return 0;
}
