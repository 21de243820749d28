// Navigation core on synthetic grids and scans: the planner (inflation, clearance, refusals with their reason, a
// path closed by added obstacles), the path follower (a unicycle simulated along the plan within the base's limits,
// slowing and stopping for scan points ahead, blocked-path detection) and the docking estimator (scans ray-cast
// analytically against the dock geometry, with the lidar's noise) and its turn - drive - turn moves.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "snake_common/options.h"
#include "snake_nav/controller.h"
#include "snake_nav/docking.h"
#include "snake_nav/navigator_options.h"
#include "snake_nav/planner.h"

namespace sn = snake_nav;

namespace {

const std::string kRepo = SNAKE_REPO_ROOT;

/// 10 x 8 m room (outer walls), split at x = 5 by a wall with a 1.2 m gap at y in [5.5, 6.7].
sn::GridMap room(double res = 0.05) {
  sn::GridMap m;
  m.resolution = res;
  m.width = static_cast<int>(std::lround(10.0 / res));
  m.height = static_cast<int>(std::lround(8.0 / res));
  m.data.assign(static_cast<std::size_t>(m.width * m.height), sn::GridMap::kFree);
  for (int j = 0; j < m.height; ++j) {
    for (int i = 0; i < m.width; ++i) {
      const double x = (i + 0.5) * res, y = (j + 0.5) * res;
      const bool outer = x < 0.1 || y < 0.1 || x > 9.9 || y > 7.9;
      const bool wall = std::abs(x - 5.0) < 0.05 && !(y > 5.5 && y < 6.7);
      if (outer || wall) m.data[static_cast<std::size_t>(i + j * m.width)] = sn::GridMap::kOccupied;
    }
  }
  return m;
}

sn::PlannerOptions plannerOptions() {
  sn::PlannerOptions o;
  o.robot_radius = 0.414;
  o.inflation_margin = 0.06;
  return o;
}

}  // namespace

TEST(Planner, PathThroughTheGapKeepsClearance) {
  const sn::CostGrid grid(room(), plannerOptions());
  const sn::PlanResult r = sn::planPath(grid, {1.0, 1.0}, {8.5, 1.5});
  ASSERT_EQ(r.status, sn::PlanStatus::kOk) << r.reason;
  ASSERT_GE(r.path.size(), 3u);
  EXPECT_NEAR(r.path.front().x, 1.0, 1e-9);
  EXPECT_NEAR(r.path.back().y, 1.5, 1e-9);
  bool through_gap = false;
  for (std::size_t k = 1; k < r.path.size(); ++k) {
    EXPECT_TRUE(grid.segmentFree(r.path[k - 1], r.path[k])) << k;
    const sn::Point2& a = r.path[k - 1];
    const sn::Point2& b = r.path[k];
    if ((a.x - 5.0) * (b.x - 5.0) <= 0) {
      const double y = a.y + (b.y - a.y) * (5.0 - a.x) / (b.x - a.x);
      through_gap = y > 5.5 + 0.47 && y < 6.7 - 0.47;
    }
  }
  EXPECT_TRUE(through_gap);
  // Straight-line distance via the gap: about 5.2 + 5.6 m.
  EXPECT_GT(r.length, 10.0);
  EXPECT_LT(r.length, 13.5);
  std::printf("plan: %zu points, %.2f m, %zu cells expanded, %.1f ms (200 x 160 cells)\n", r.path.size(), r.length,
              r.expanded, r.milliseconds);
}

TEST(Planner, RefusesGoalsInWallsOffTheMapAndClosedPaths) {
  sn::CostGrid grid(room(), plannerOptions());
  sn::PlanResult r = sn::planPath(grid, {1.0, 1.0}, {5.0, 2.0});
  EXPECT_EQ(r.status, sn::PlanStatus::kGoalBlocked);
  EXPECT_NE(r.reason.find("from an obstacle"), std::string::npos) << r.reason;
  r = sn::planPath(grid, {1.0, 1.0}, {4.8, 2.0});  // free but within the inflation
  EXPECT_EQ(r.status, sn::PlanStatus::kGoalBlocked);
  r = sn::planPath(grid, {1.0, 1.0}, {12.0, 2.0});
  EXPECT_EQ(r.status, sn::PlanStatus::kGoalOffMap);
  EXPECT_NE(r.reason.find("off the map"), std::string::npos);
  // Close the gap with added obstacle points (as the live scan adds them): no path.
  std::vector<sn::Point2> pts;
  for (double y = 5.5; y <= 6.7; y += 0.02) pts.push_back({5.0, y});
  grid.addObstacles(pts);
  r = sn::planPath(grid, {1.0, 1.0}, {8.5, 1.5});
  EXPECT_EQ(r.status, sn::PlanStatus::kNoPath);
  EXPECT_NE(r.reason.find("no path"), std::string::npos);
}

TEST(Planner, StartInsideTheInflationLeavesIt) {
  const sn::CostGrid grid(room(), plannerOptions());
  const sn::PlanResult r = sn::planPath(grid, {0.45, 1.0}, {3.0, 3.0});  // 0.35 m from the west wall's cells
  ASSERT_EQ(r.status, sn::PlanStatus::kOk) << r.reason;
  EXPECT_TRUE(grid.traversable(r.path.back()));
}

namespace {

/// Unicycle simulation of the follower at 20 Hz with first-order limits; returns the final pose.
sn::Pose2 drive(sn::PathFollower& f, sn::Pose2 p, int max_steps, double* max_v, double* max_w, bool* reached) {
  *max_v = *max_w = 0.0;
  *reached = false;
  const double dt = 0.05;
  for (int k = 0; k < max_steps; ++k) {
    const sn::ControlCommand c = f.update(p, {}, {});
    if (c.reached) {
      *reached = true;
      break;
    }
    *max_v = std::max(*max_v, std::abs(c.v));
    *max_w = std::max(*max_w, std::abs(c.w));
    if (std::abs(c.w) > 1e-9) {
      const double r = c.v / c.w, y1 = p.yaw + c.w * dt;
      p.x += r * (std::sin(y1) - std::sin(p.yaw));
      p.y -= r * (std::cos(y1) - std::cos(p.yaw));
      p.yaw = sn::wrapAngle(y1);
    } else {
      p.x += c.v * dt * std::cos(p.yaw);
      p.y += c.v * dt * std::sin(p.yaw);
    }
  }
  return p;
}

}  // namespace

TEST(Controller, FollowsThePlanToTheGoalWithinLimitsAndTolerances) {
  const sn::CostGrid grid(room(), plannerOptions());
  const sn::PlanResult r = sn::planPath(grid, {1.0, 1.0}, {8.5, 1.5});
  ASSERT_EQ(r.status, sn::PlanStatus::kOk);
  sn::ControllerOptions o;
  sn::PathFollower f(o, 0.414);
  f.setPath(r.path, M_PI / 2);
  double max_v = 0, max_w = 0;
  bool reached = false;
  const sn::Pose2 end = drive(f, {1.0, 1.0, -M_PI / 2}, 4000, &max_v, &max_w, &reached);
  ASSERT_TRUE(reached);
  EXPECT_LT(std::hypot(end.x - 8.5, end.y - 1.5), o.xy_tolerance);
  EXPECT_LT(std::abs(sn::wrapAngle(end.yaw - M_PI / 2)), o.yaw_tolerance + 1e-9);
  EXPECT_LE(max_v, o.max_linear + 1e-9);
  EXPECT_LE(max_w, o.max_angular + 1e-9);
  EXPECT_GT(max_v, 0.9 * o.max_linear);
}

TEST(Controller, SlowsForAndStopsBeforeScanPointsAhead) {
  sn::ControllerOptions o;
  sn::PathFollower f(o, 0.414);
  f.setPath({{0, 0}, {5, 0}}, 0.0);
  const sn::Pose2 p{0.0, 0.0, 0.0};
  const sn::ControlCommand open = f.update(p, {}, {});
  EXPECT_NEAR(open.v, o.max_linear, 1e-9);
  // 0.5 m ahead of the front edge: between stop (0.12) and slow (0.8) distance.
  const sn::ControlCommand slow = f.update(p, {{0.33 + 0.5, 0.1}}, {});
  EXPECT_GT(slow.v, 0.0);
  EXPECT_LT(slow.v, 0.6 * o.max_linear);
  EXPECT_NEAR(slow.free_distance, 0.5, 1e-9);
  const sn::ControlCommand stop = f.update(p, {{0.33 + 0.08, -0.2}}, {});
  EXPECT_TRUE(stop.stopped_for_obstacle);
  EXPECT_EQ(stop.v, 0.0);
  EXPECT_EQ(stop.w, 0.0);
  // Beside the corridor: no effect.
  EXPECT_NEAR(f.update(p, {{0.4, 0.6}}, {}).v, o.max_linear, 1e-9);
}

TEST(Controller, DetectsABlockedPath) {
  sn::ControllerOptions o;
  o.blocked_points = 3;
  sn::PathFollower f(o, 0.414);
  f.setPath({{0, 0}, {5, 0}}, 0.0);
  std::vector<sn::Point2> on_path = {{1.5, 0.1}, {1.5, 0.15}, {1.5, 0.2}};
  EXPECT_TRUE(f.update({0, 0, 0}, {}, on_path).blocked);
  std::vector<sn::Point2> beside = {{1.5, 0.9}, {1.5, 0.95}, {1.5, 1.0}};
  EXPECT_FALSE(f.update({0, 0, 0}, {}, beside).blocked);
  std::vector<sn::Point2> far = {{3.5, 0.0}, {3.5, 0.05}, {3.5, 0.1}};  // beyond blocked_distance (2 m)
  EXPECT_FALSE(f.update({0, 0, 0}, {}, far).blocked);
}

namespace {

sn::DockingOptions dockOptions() { return sn::loadNavigatorOptions(kRepo + "/config/navigator.yaml").docking; }

/// The scan a lidar at base pose @p dock_T_base (mount 0.25 m ahead) sees of the dock segments plus a far wall.
std::vector<sn::Point2> dockScan(const sn::DockingOptions& o, const sn::Pose2& dock_T_base, double noise_std,
                                 double noise_fraction, std::mt19937* rng) {
  const sn::Pose2 mount{0.25, 0.0, 0.0};
  const sn::Pose2 laser = sn::compose(dock_T_base, mount);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<sn::Point2> pts;
  for (int b = 0; b < 541; ++b) {
    const double a = laser.yaw + (-135.0 + 0.5 * b) * M_PI / 180.0;
    const double dx = std::cos(a), dy = std::sin(a);
    double best = 20.0;
    for (const sn::DockSegment& s : o.segments) {
      const double ex = s.b.x - s.a.x, ey = s.b.y - s.a.y;
      const double den = dx * ey - dy * ex;
      if (std::abs(den) < 1e-12) continue;
      const double wx = s.a.x - laser.x, wy = s.a.y - laser.y;
      const double t = (wx * ey - wy * ex) / den, u = (wx * dy - wy * dx) / den;
      if (t > 0.05 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    if (best >= 20.0) continue;
    const double sigma = std::hypot(noise_std, noise_fraction * best);
    const double r = best + sigma * n01(*rng);
    const sn::Pose2 p_base = sn::compose(mount, {r * std::cos(a - laser.yaw), r * std::sin(a - laser.yaw), 0.0});
    pts.push_back({p_base.x, p_base.y});
  }
  return pts;
}

}  // namespace

TEST(Docking, EstimatorRecoversThePoseFromSyntheticScans) {
  const sn::DockingOptions o = dockOptions();
  const sn::DockEstimator est(o);
  std::mt19937 rng(7);
  const sn::Pose2 truth{-0.06, 0.04, 2.0 * M_PI / 180.0};
  const sn::Pose2 prior{truth.x + 0.10, truth.y - 0.08, truth.yaw - 3.0 * M_PI / 180.0};
  // Noise free: exact.
  sn::DockEstimate e = est.estimate(dockScan(o, truth, 0.0, 0.0, &rng), prior);
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_NEAR(e.dock_T_base.x, truth.x, 1e-6);
  EXPECT_NEAR(e.dock_T_base.y, truth.y, 1e-6);
  EXPECT_NEAR(e.dock_T_base.yaw, truth.yaw, 1e-7);
  EXPECT_EQ(e.segments_seen, 2);
  // The simulated lidar's noise (10 mm + 1 % of the range): single scans and the 15-scan average.
  double max_xy = 0, max_yaw = 0, avg_xy = 0, avg_yaw = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<sn::Pose2> poses;
    for (int k = 0; k < o.average_scans; ++k) {
      e = est.estimate(dockScan(o, truth, 0.010, 0.010, &rng), prior);
      ASSERT_TRUE(e.ok) << e.reason;
      poses.push_back(e.dock_T_base);
      max_xy = std::max(max_xy, std::hypot(e.dock_T_base.x - truth.x, e.dock_T_base.y - truth.y));
      max_yaw = std::max(max_yaw, std::abs(e.dock_T_base.yaw - truth.yaw));
    }
    const sn::Pose2 m = sn::averagePoses(poses);
    avg_xy = std::max(avg_xy, std::hypot(m.x - truth.x, m.y - truth.y));
    avg_yaw = std::max(avg_yaw, std::abs(m.yaw - truth.yaw));
  }
  std::printf("dock estimate, 300 scans: single max %.2f mm %.3f deg; %d-scan mean max %.2f mm %.3f deg\n",
              1e3 * max_xy, max_yaw * 180 / M_PI, o.average_scans, 1e3 * avg_xy, avg_yaw * 180 / M_PI);
  EXPECT_LT(max_xy, 0.010);
  EXPECT_LT(max_yaw, 0.25 * M_PI / 180.0);
  EXPECT_LT(avg_xy, 0.002);
  EXPECT_LT(avg_yaw, 0.06 * M_PI / 180.0);
}

TEST(Docking, OneSegmentIsNotEnough) {
  sn::DockingOptions o = dockOptions();
  const sn::DockEstimator est(o);
  std::mt19937 rng(3);
  sn::DockingOptions only_wall = o;
  only_wall.segments.resize(1);
  const sn::DockEstimate e = est.estimate(dockScan(only_wall, {0, 0, 0}, 0.01, 0.01, &rng), {0.02, 0.0, 0.0});
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.reason.find("segment"), std::string::npos) << e.reason;
}

TEST(Docking, TurnDriveTurnMovesReachTheDock) {
  for (const sn::Pose2& start : {sn::Pose2{-0.05, 0.03, 0.1}, sn::Pose2{0.04, -0.02, -0.05}, sn::Pose2{0.0, 0.004, 0.0},
                                 sn::Pose2{0.0005, 0.0, 0.01}}) {
    const sn::DockMove m = sn::planDockMove(start, 1e-5, 1e-5);
    ASSERT_FALSE(m.done);
    sn::Pose2 p = start;
    p.yaw += m.first_turn;
    p.x += m.distance * std::cos(p.yaw);
    p.y += m.distance * std::sin(p.yaw);
    p.yaw = sn::wrapAngle(p.yaw + m.last_turn);
    EXPECT_NEAR(p.x, 0.0, 1e-9);
    EXPECT_NEAR(p.y, 0.0, 1e-9);
    EXPECT_NEAR(p.yaw, 0.0, 1e-9);
    EXPECT_LE(std::abs(m.first_turn), M_PI / 2 + 1e-9);  // backwards rather than turning round
  }
  EXPECT_TRUE(sn::planDockMove({0.0005, 0.0, 0.0005}, 0.001, 0.001).done);
}

TEST(NavigatorOptions, ShippedFileLoadsAndBadKeysAreNamed) {
  const sn::NavigatorOptions o = sn::loadNavigatorOptions(kRepo + "/config/navigator.yaml");
  EXPECT_LE(o.controller.max_linear, 1.0);
  EXPECT_LE(o.controller.max_angular, 1.0);
  EXPECT_EQ(o.docking.segments.size(), 2u);
  const std::string bad = "/tmp/snake_nav_bad_navigator.yaml";
  {
    std::ifstream in(kRepo + "/config/navigator.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string key = "max_linear_m_s: 0.5";
    text.replace(text.find(key), key.size(), "max_linear_m_s: 1.5");
    std::ofstream(bad) << text;
  }
  try {
    sn::loadNavigatorOptions(bad);
    FAIL() << "accepted 1.5 m/s";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("navigator.controller.max_linear_m_s"), std::string::npos) << e.what();
  }
}
