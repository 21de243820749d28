#include "snake_nav/docking.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "snake_common/options.h"

namespace snake_nav {

void validate(const DockingOptions& o) {
  using snake_common::finiteIn;
  using snake_common::require;
  require(std::isfinite(o.dock_pose.x) && std::isfinite(o.dock_pose.y) && std::isfinite(o.dock_pose.yaw),
          "docking.dock_pose", "must be finite");
  require(finiteIn(o.capture_radius, 0.0, 10.0), "docking.capture_radius_m", "must be in [0, 10]");
  require(finiteIn(o.capture_yaw, 0.0, M_PI), "docking.capture_yaw_deg", "must be in [0, 180]");
  require(o.segments.size() >= 2, "docking.segments", "at least two segments (not parallel) are needed");
  for (const DockSegment& s : o.segments) {
    require(std::hypot(s.b.x - s.a.x, s.b.y - s.a.y) > 0.05, "docking.segments." + s.name,
            "a segment must be longer than 0.05 m");
  }
  require(finiteIn(o.gate_initial, 0.005, 2.0), "docking.gate_initial_m", "must be in [0.005, 2]");
  require(finiteIn(o.gate_final, 0.005, o.gate_initial), "docking.gate_final_m", "must be in [0.005, gate_initial_m]");
  require(finiteIn(o.segment_extension, 0.0, 1.0), "docking.segment_extension_m", "must be in [0, 1]");
  require(o.iterations >= 1 && o.iterations <= 200, "docking.iterations", "must be in [1, 200]");
  require(o.min_points_per_segment >= 3, "docking.min_points_per_segment", "must be at least 3");
  require(o.min_segments >= 2 && o.min_segments <= static_cast<int>(o.segments.size()), "docking.min_segments",
          "must be in [2, number of segments]");
  require(finiteIn(o.max_range, 0.1, 100.0), "docking.max_range_m", "must be in [0.1, 100]");
  require(o.average_scans >= 1 && o.average_scans <= 1000, "docking.average_scans", "must be in [1, 1000]");
  require(finiteIn(o.xy_tolerance, 1e-5, 0.5), "docking.xy_tolerance_m", "must be in [1e-5, 0.5]");
  require(finiteIn(o.yaw_tolerance, 1e-5, 0.5), "docking.yaw_tolerance_deg", "must be in [0.0006, 28]");
  require(o.max_moves >= 1 && o.max_moves <= 100, "docking.max_moves", "must be in [1, 100]");
  require(finiteIn(o.max_correction, 0.001, 5.0), "docking.max_correction_m", "must be in [0.001, 5]");
  require(finiteIn(o.move_linear, 0.005, 0.5), "docking.move_linear_m_s", "must be in [0.005, 0.5]");
  require(finiteIn(o.move_angular, 0.01, 1.0), "docking.move_angular_rad_s", "must be in [0.01, 1]");
  require(finiteIn(o.odom_xy_tolerance, 1e-5, 0.1), "docking.odom_xy_tolerance_m", "must be in [1e-5, 0.1]");
  require(finiteIn(o.odom_yaw_tolerance, 1e-5, 0.1), "docking.odom_yaw_tolerance_deg", "must be in [0.0006, 5.7]");
}

DockEstimator::DockEstimator(const DockingOptions& options) : options_(options) { validate(options); }

DockEstimate DockEstimator::estimate(const std::vector<Point2>& scan_base, const Pose2& prior) const {
  DockEstimate out;
  const std::size_t ns = options_.segments.size();
  // Segment frames: unit direction u, normal n, length.
  std::vector<Eigen::Vector2d> a(ns), u(ns), n(ns);
  std::vector<double> len(ns);
  for (std::size_t s = 0; s < ns; ++s) {
    const DockSegment& seg = options_.segments[s];
    a[s] = {seg.a.x, seg.a.y};
    const Eigen::Vector2d d(seg.b.x - seg.a.x, seg.b.y - seg.a.y);
    len[s] = d.norm();
    u[s] = d / len[s];
    n[s] = {-u[s].y(), u[s].x()};
  }
  Eigen::Vector3d x(prior.x, prior.y, prior.yaw);
  const int iters = options_.iterations;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  auto associate = [&](const Eigen::Vector2d& q, double gate, double* r_out) -> int {
    int best = -1;
    double best_r = gate;
    for (std::size_t s = 0; s < ns; ++s) {
      const Eigen::Vector2d v = q - a[s];
      const double t = v.dot(u[s]);
      if (t < -options_.segment_extension || t > len[s] + options_.segment_extension) continue;
      const double r = v.dot(n[s]);
      if (std::abs(r) < std::abs(best_r)) {
        best_r = r;
        best = static_cast<int>(s);
      }
    }
    *r_out = best_r;
    return best;
  };
  for (int it = 0; it <= iters; ++it) {
    const double f = iters > 1 ? std::min(1.0, static_cast<double>(it) / (iters - 1)) : 1.0;
    const double gate = options_.gate_initial * std::pow(options_.gate_final / options_.gate_initial, f);
    const double c = std::cos(x(2)), s = std::sin(x(2));
    H.setZero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    std::vector<int> inl(ns, 0);
    double sum2 = 0.0;
    int total = 0;
    for (const Point2& p : scan_base) {
      const Eigen::Vector2d rp(c * p.x - s * p.y, s * p.x + c * p.y);
      const Eigen::Vector2d q = rp + x.head<2>();
      double r = 0.0;
      const int k = associate(q, gate, &r);
      if (k < 0) continue;
      const Eigen::Vector2d& nk = n[static_cast<std::size_t>(k)];
      const Eigen::Vector3d J(nk.x(), nk.y(), nk.dot(Eigen::Vector2d(-rp.y(), rp.x())));
      H += J * J.transpose();
      g += J * r;
      ++inl[static_cast<std::size_t>(k)];
      sum2 += r * r;
      ++total;
    }
    if (it == iters) {
      out.inliers = inl;
      out.rms = total > 0 ? std::sqrt(sum2 / total) : 0.0;
      for (int m : inl) out.segments_seen += m >= options_.min_points_per_segment ? 1 : 0;
      break;
    }
    if (total < 3) break;
    const Eigen::Vector3d dx = H.ldlt().solve(-g);
    if (!dx.allFinite()) break;
    x += dx;
  }
  out.dock_T_base = {x(0), x(1), wrapAngle(x(2))};
  if (out.inliers.empty()) {
    out.reason = "registration diverged (too few scan points near the dock geometry)";
    return out;
  }
  // Observability: the seen segments must not all be parallel.
  bool spread = false;
  for (std::size_t i = 0; i < ns; ++i)
    for (std::size_t j = i + 1; j < ns; ++j)
      if (out.inliers[i] >= options_.min_points_per_segment && out.inliers[j] >= options_.min_points_per_segment &&
          std::abs(u[i].x() * u[j].y() - u[i].y() * u[j].x()) > 0.5)
        spread = true;
  if (out.segments_seen < options_.min_segments || !spread) {
    out.reason = "only " + std::to_string(out.segments_seen) + " dock segment(s) seen with " +
                 std::to_string(options_.min_points_per_segment) + "+ points (need " +
                 std::to_string(options_.min_segments) + ", not parallel)";
    return out;
  }
  out.ok = true;
  return out;
}

Pose2 averagePoses(const std::vector<Pose2>& poses) {
  Pose2 m{0, 0, 0};
  if (poses.empty()) return m;
  double sc = 0, ss = 0;
  for (const Pose2& p : poses) {
    m.x += p.x;
    m.y += p.y;
    sc += std::cos(p.yaw);
    ss += std::sin(p.yaw);
  }
  m.x /= static_cast<double>(poses.size());
  m.y /= static_cast<double>(poses.size());
  m.yaw = std::atan2(ss, sc);
  return m;
}

DockMove planDockMove(const Pose2& dock_T_base, double xy_tolerance, double yaw_tolerance) {
  DockMove m;
  const Pose2 base_T_dock = inverse(dock_T_base);
  const double d = std::hypot(base_T_dock.x, base_T_dock.y);
  if (d <= xy_tolerance) {
    m.last_turn = wrapAngle(-dock_T_base.yaw);
    m.done = std::abs(m.last_turn) <= yaw_tolerance;
    return m;
  }
  double phi = std::atan2(base_T_dock.y, base_T_dock.x);
  m.distance = d;
  if (std::abs(phi) > M_PI / 2) {
    phi = wrapAngle(phi - M_PI);
    m.distance = -d;
  }
  m.first_turn = phi;
  m.last_turn = wrapAngle(-dock_T_base.yaw - phi);
  return m;
}

std::vector<Point2> scanPoints(const PlanarScan& scan, double max_range) {
  std::vector<Point2> pts;
  pts.reserve(scan.ranges.size());
  const double hi = std::min(static_cast<double>(scan.range_max), max_range);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r < scan.range_min || r > hi) continue;
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const Pose2 p = compose(scan.mount, {r * std::cos(a), r * std::sin(a), 0.0});
    pts.push_back({p.x, p.y});
  }
  return pts;
}

}  // namespace snake_nav
