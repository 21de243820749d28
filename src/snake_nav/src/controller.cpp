#include "snake_nav/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "snake_common/options.h"

namespace snake_nav {

namespace {

double clampAbs(double v, double m) { return std::max(-m, std::min(m, v)); }

/// Distance from p to segment a-b and the parameter of the nearest point.
double segmentDistance(const Point2& p, const Point2& a, const Point2& b, double* t_out) {
  const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2 : 0.0;
  t = std::max(0.0, std::min(1.0, t));
  if (t_out) *t_out = t;
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

}  // namespace

void validate(const ControllerOptions& o) {
  using snake_common::finiteIn;
  using snake_common::require;
  require(finiteIn(o.max_linear, 0.01, 1.0), "controller.max_linear_m_s", "must be in [0.01, 1.0] (SPEC section 2)");
  require(finiteIn(o.max_angular, 0.01, 1.0), "controller.max_angular_rad_s",
          "must be in [0.01, 1.0] (SPEC section 2)");
  require(finiteIn(o.linear_deceleration, 0.01, 1.0), "controller.linear_deceleration_m_s2", "must be in [0.01, 1]");
  require(finiteIn(o.min_linear, 0.0, o.max_linear), "controller.min_linear_m_s", "must be in [0, max_linear_m_s]");
  require(finiteIn(o.lookahead, 0.05, 5.0), "controller.lookahead_m", "must be in [0.05, 5]");
  require(finiteIn(o.rotate_in_place_angle, 0.05, M_PI), "controller.rotate_in_place_deg", "must be in [3, 180]");
  require(finiteIn(o.heading_gain, 0.01, 20.0), "controller.heading_gain", "must be in [0.01, 20]");
  require(finiteIn(o.xy_tolerance, 0.001, 1.0), "controller.xy_tolerance_m", "must be in [0.001, 1]");
  require(finiteIn(o.yaw_tolerance, 0.0001, 1.0), "controller.yaw_tolerance_deg", "must be in [0.006, 57]");
  require(finiteIn(o.footprint_front, 0.0, 2.0), "controller.footprint_front_m", "must be in [0, 2]");
  require(finiteIn(o.footprint_half_width, 0.0, 2.0), "controller.footprint_half_width_m", "must be in [0, 2]");
  require(finiteIn(o.stop_distance, 0.0, 2.0), "controller.stop_distance_m", "must be in [0, 2]");
  require(finiteIn(o.slow_distance, o.stop_distance, 10.0), "controller.slow_distance_m",
          "must be in [stop_distance_m, 10]");
  require(finiteIn(o.blocked_distance, 0.0, 20.0), "controller.blocked.distance_m", "must be in [0, 20]");
  require(finiteIn(o.blocked_margin, -0.5, 1.0), "controller.blocked.margin_m", "must be in [-0.5, 1]");
  require(o.blocked_points >= 1 && o.blocked_points <= 1000, "controller.blocked.points", "must be in [1, 1000]");
}

PathFollower::PathFollower(const ControllerOptions& options, double robot_radius)
    : options_(options), robot_radius_(robot_radius) {
  validate(options);
}

void PathFollower::setPath(const std::vector<Point2>& path, double goal_yaw) {
  path_ = path;
  goal_yaw_ = goal_yaw;
  segment_ = 0;
  final_heading_ = false;
}

double PathFollower::freeDistance(const std::vector<Point2>& scan_base) const {
  double free = std::numeric_limits<double>::infinity();
  const double half = options_.footprint_half_width + 0.03;
  for (const Point2& p : scan_base) {
    if (p.x > 0.0 && std::abs(p.y) <= half) free = std::min(free, p.x - options_.footprint_front);
  }
  return std::max(0.0, free);
}

std::size_t PathFollower::pointsOnPath(const std::vector<Point2>& scan_map, const Pose2& pose) const {
  if (path_.size() < 2) return 0;
  // The path ahead: from the projection of the pose on segment_ over blocked_distance.
  std::vector<Point2> ahead;
  double t = 0.0;
  const std::size_t s = std::min(segment_, path_.size() - 2);
  segmentDistance({pose.x, pose.y}, path_[s], path_[s + 1], &t);
  ahead.push_back({path_[s].x + t * (path_[s + 1].x - path_[s].x), path_[s].y + t * (path_[s + 1].y - path_[s].y)});
  double left = options_.blocked_distance;
  for (std::size_t k = s + 1; k < path_.size() && left > 0; ++k) {
    const Point2& a = ahead.back();
    const double l = std::hypot(path_[k].x - a.x, path_[k].y - a.y);
    if (l > left) {
      ahead.push_back({a.x + (path_[k].x - a.x) * left / l, a.y + (path_[k].y - a.y) * left / l});
      break;
    }
    ahead.push_back(path_[k]);
    left -= l;
  }
  const double r = robot_radius_ + options_.blocked_margin;
  std::size_t n = 0;
  for (const Point2& p : scan_map) {
    for (std::size_t k = 0; k + 1 < ahead.size(); ++k) {
      if (segmentDistance(p, ahead[k], ahead[k + 1], nullptr) < r) {
        ++n;
        break;
      }
    }
  }
  return n;
}

ControlCommand PathFollower::update(const Pose2& pose, const std::vector<Point2>& scan_base,
                                    const std::vector<Point2>& scan_map) {
  ControlCommand c;
  c.free_distance = freeDistance(scan_base);
  if (path_.empty()) {
    c.reached = true;
    c.state = "reached";
    return c;
  }
  const ControllerOptions& o = options_;
  const Point2 goal = path_.back();
  const double d_goal = std::hypot(goal.x - pose.x, goal.y - pose.y);
  if (d_goal < o.xy_tolerance) final_heading_ = true;
  if (final_heading_ && d_goal > 2.0 * o.xy_tolerance + 0.02) final_heading_ = false;
  if (final_heading_) {
    const double err = wrapAngle(goal_yaw_ - pose.yaw);
    if (std::abs(err) <= o.yaw_tolerance) {
      c.reached = true;
      c.state = "reached";
      return c;
    }
    c.w = clampAbs(o.heading_gain * err, o.max_angular);
    if (std::abs(c.w) < 0.05) c.w = std::copysign(0.05, err);
    c.state = "final heading";
    return c;
  }
  // Progress: the nearest of the next few segments (the index never goes back).
  if (path_.size() >= 2) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_k = segment_;
    for (std::size_t k = segment_; k + 1 < path_.size() && k < segment_ + 4; ++k) {
      const double d = segmentDistance({pose.x, pose.y}, path_[k], path_[k + 1], nullptr);
      if (d < best - 1e-9) {
        best = d;
        best_k = k;
      }
    }
    segment_ = best_k;
  }
  c.progress = segment_;
  c.blocked = pointsOnPath(scan_map, pose) >= static_cast<std::size_t>(o.blocked_points);
  // Look-ahead point: lookahead along the path from the projection on the current segment.
  Point2 look = goal;
  if (path_.size() >= 2) {
    const std::size_t s = std::min(segment_, path_.size() - 2);
    double t = 0.0;
    segmentDistance({pose.x, pose.y}, path_[s], path_[s + 1], &t);
    Point2 a{path_[s].x + t * (path_[s + 1].x - path_[s].x), path_[s].y + t * (path_[s + 1].y - path_[s].y)};
    double left = o.lookahead;
    for (std::size_t k = s + 1; k < path_.size(); ++k) {
      const double l = std::hypot(path_[k].x - a.x, path_[k].y - a.y);
      if (l >= left) {
        look = {a.x + (path_[k].x - a.x) * left / l, a.y + (path_[k].y - a.y) * left / l};
        break;
      }
      left -= l;
      a = path_[k];
    }
  }
  const double ld = std::max(1e-3, std::hypot(look.x - pose.x, look.y - pose.y));
  const double alpha = wrapAngle(std::atan2(look.y - pose.y, look.x - pose.x) - pose.yaw);
  if (std::abs(alpha) > o.rotate_in_place_angle) {
    c.w = clampAbs(o.heading_gain * alpha, o.max_angular);
    c.state = "turning";
    return c;
  }
  const double kappa = 2.0 * std::sin(alpha) / ld;
  double v = o.max_linear * std::max(0.0, std::cos(alpha));
  v = std::min(v, std::sqrt(2.0 * o.linear_deceleration * d_goal));
  if (std::abs(kappa) > 1e-6) v = std::min(v, o.max_angular / std::abs(kappa));
  const double scale = (c.free_distance - o.stop_distance) / std::max(1e-6, o.slow_distance - o.stop_distance);
  v *= std::max(0.0, std::min(1.0, scale));
  if (c.free_distance < o.stop_distance) {
    c.stopped_for_obstacle = true;
    c.state = "obstacle";
    return c;
  }
  v = std::max(v, o.min_linear);
  c.v = v;
  c.w = clampAbs(v * kappa, o.max_angular);
  c.state = "following";
  return c;
}

}  // namespace snake_nav
