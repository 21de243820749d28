#include "snake_nav/navigator_options.h"

#include <cmath>

#include "snake_common/options.h"

namespace snake_nav {

namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

void NavigatorOptions::validate() const {
  using snake_common::finiteIn;
  using snake_common::require;
  require(!frames.map.empty() && !frames.odom.empty() && !frames.base.empty(), "frames", "must not be empty");
  require(finiteIn(control_rate, 1.0, 200.0), "navigator.control_rate_hz", "must be in [1, 200]");
  require(finiteIn(scan_timeout, 0.05, 10.0), "navigator.scan_timeout_s", "must be in [0.05, 10]");
  require(finiteIn(pose_timeout, 0.05, 10.0), "navigator.pose_timeout_s", "must be in [0.05, 10]");
  require(finiteIn(goal_timeout, 1.0, 3600.0), "navigator.goal_timeout_s", "must be in [1, 3600]");
  require(max_replans >= 0 && max_replans <= 1000, "navigator.max_replans", "must be in [0, 1000]");
  require(finiteIn(blocked_wait, 0.0, 60.0), "navigator.blocked_wait_s", "must be in [0, 60]");
  require(finiteIn(stall_timeout, 0.5, 60.0), "navigator.stall.timeout_s", "must be in [0.5, 60]");
  require(finiteIn(stall_distance, 0.0001, 0.5), "navigator.stall.distance_m", "must be in [0.0001, 0.5]");
  require(finiteIn(stall_angle, 0.0001, 0.5), "navigator.stall.angle_deg", "must be in [0.006, 28]");
  require(finiteIn(warn_std_xy, 0.0, 10.0), "navigator.warn_std_xy_m", "must be in [0, 10]");
  require(finiteIn(planner.robot_radius, 0.05, 2.0), "navigator.planner.robot_radius_m", "must be in [0.05, 2]");
  require(finiteIn(planner.inflation_margin, 0.0, 1.0), "navigator.planner.inflation_margin_m", "must be in [0, 1]");
  require(finiteIn(planner.cost_distance, 0.0, 5.0), "navigator.planner.cost_distance_m", "must be in [0, 5]");
  require(finiteIn(planner.cost_weight, 0.0, 100.0), "navigator.planner.cost_weight", "must be in [0, 100]");
  require(planner.occupied_threshold >= 1 && planner.occupied_threshold <= 100, "navigator.planner.occupied_threshold",
          "must be in [1, 100]");
  snake_nav::validate(controller);
  snake_nav::validate(docking);
}

NavigatorOptions loadNavigatorOptions(const std::string& path) {
  const snake_common::OptionsReader file = snake_common::OptionsReader::fromFile(path);
  const snake_common::OptionsReader r = file.map("navigator");
  NavigatorOptions o;
  const snake_common::OptionsReader f = r.map("frames");
  o.frames.map = f.getNonEmpty("map");
  o.frames.odom = f.getNonEmpty("odom");
  o.frames.base = f.getNonEmpty("base");
  o.control_rate = r.getInRange("control_rate_hz", 1.0, 200.0);
  o.scan_timeout = r.getInRange("scan_timeout_s", 0.05, 10.0);
  o.pose_timeout = r.getInRange("pose_timeout_s", 0.05, 10.0);
  o.goal_timeout = r.getInRange("goal_timeout_s", 1.0, 3600.0);
  o.max_replans = r.getInt("max_replans", 0, 1000);
  o.blocked_wait = r.getInRange("blocked_wait_s", 0.0, 60.0);
  o.warn_std_xy = r.getInRange("warn_std_xy_m", 0.0, 10.0);
  const snake_common::OptionsReader st = r.map("stall");
  o.stall_timeout = st.getInRange("timeout_s", 0.5, 60.0);
  o.stall_distance = st.getInRange("distance_m", 0.0001, 0.5);
  o.stall_angle = st.getInRange("angle_deg", 0.006, 28.0) * kDeg;

  const snake_common::OptionsReader p = r.map("planner");
  o.planner.robot_radius = p.getInRange("robot_radius_m", 0.05, 2.0);
  o.planner.inflation_margin = p.getInRange("inflation_margin_m", 0.0, 1.0);
  o.planner.cost_distance = p.getInRange("cost_distance_m", 0.0, 5.0);
  o.planner.cost_weight = p.getInRange("cost_weight", 0.0, 100.0);
  o.planner.unknown_is_obstacle = p.get<bool>("unknown_is_obstacle");
  o.planner.occupied_threshold = p.getInt("occupied_threshold", 1, 100);

  const snake_common::OptionsReader c = r.map("controller");
  ControllerOptions& k = o.controller;
  k.max_linear = c.getInRange("max_linear_m_s", 0.01, 1.0);
  k.max_angular = c.getInRange("max_angular_rad_s", 0.01, 1.0);
  k.linear_deceleration = c.getInRange("linear_deceleration_m_s2", 0.01, 1.0);
  k.min_linear = c.getInRange("min_linear_m_s", 0.0, 1.0);
  k.lookahead = c.getInRange("lookahead_m", 0.05, 5.0);
  k.rotate_in_place_angle = c.getInRange("rotate_in_place_deg", 3.0, 180.0) * kDeg;
  k.heading_gain = c.getInRange("heading_gain", 0.01, 20.0);
  k.xy_tolerance = c.getInRange("xy_tolerance_m", 0.001, 1.0);
  k.yaw_tolerance = c.getInRange("yaw_tolerance_deg", 0.006, 57.0) * kDeg;
  const snake_common::OptionsReader fp = c.map("footprint");
  k.footprint_front = fp.getInRange("front_m", 0.0, 2.0);
  k.footprint_half_width = fp.getInRange("half_width_m", 0.0, 2.0);
  k.stop_distance = c.getInRange("stop_distance_m", 0.0, 2.0);
  k.slow_distance = c.getInRange("slow_distance_m", 0.0, 10.0);
  const snake_common::OptionsReader b = c.map("blocked");
  k.blocked_distance = b.getInRange("distance_m", 0.0, 20.0);
  k.blocked_margin = b.getInRange("margin_m", -0.5, 1.0);
  k.blocked_points = b.getInt("points", 1, 1000);

  const snake_common::OptionsReader d = r.map("docking");
  DockingOptions& g = o.docking;
  g.enabled = d.get<bool>("enabled");
  const snake_common::OptionsReader dp = d.map("dock_pose");
  g.dock_pose = {dp.getFinite("x_m"), dp.getFinite("y_m"), dp.getInRange("yaw_deg", -180.0, 180.0) * kDeg};
  g.capture_radius = d.getInRange("capture_radius_m", 0.0, 10.0);
  g.capture_yaw = d.getInRange("capture_yaw_deg", 0.0, 180.0) * kDeg;
  for (const snake_common::OptionsReader& s : d.mapList("segments")) {
    DockSegment seg;
    seg.name = s.getNonEmpty("name");
    const std::vector<double> a = s.getFiniteList("a_m", 2), bb = s.getFiniteList("b_m", 2);
    seg.a = {a[0], a[1]};
    seg.b = {bb[0], bb[1]};
    g.segments.push_back(seg);
  }
  g.gate_initial = d.getInRange("gate_initial_m", 0.005, 2.0);
  g.gate_final = d.getInRange("gate_final_m", 0.005, 2.0);
  g.segment_extension = d.getInRange("segment_extension_m", 0.0, 1.0);
  g.iterations = d.getInt("iterations", 1, 200);
  g.min_points_per_segment = d.getInt("min_points_per_segment", 3, 100000);
  g.min_segments = d.getInt("min_segments", 2, 100);
  g.max_range = d.getInRange("max_range_m", 0.1, 100.0);
  g.average_scans = d.getInt("average_scans", 1, 1000);
  g.xy_tolerance = d.getInRange("xy_tolerance_m", 1e-5, 0.5);
  g.yaw_tolerance = d.getInRange("yaw_tolerance_deg", 0.0006, 28.0) * kDeg;
  g.max_moves = d.getInt("max_moves", 1, 100);
  g.max_correction = d.getInRange("max_correction_m", 0.001, 5.0);
  g.move_linear = d.getInRange("move_linear_m_s", 0.005, 0.5);
  g.move_angular = d.getInRange("move_angular_rad_s", 0.01, 1.0);
  g.odom_xy_tolerance = d.getInRange("odom_xy_tolerance_m", 1e-5, 0.1);
  g.odom_yaw_tolerance = d.getInRange("odom_yaw_tolerance_deg", 0.0006, 5.7) * kDeg;
  file.finish();
  snake_common::validateIn(r, [&] { o.validate(); });
  return o;
}

}  // namespace snake_nav
