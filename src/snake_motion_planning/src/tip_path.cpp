/**
 * @file tip_path.cpp
 * @brief Corner rounding and curvature checks (see tip_path.h).
 */
#include "snake_motion_planning/tip_path.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace snake_motion_planning {

namespace {

/// Appends points from @p a (excluded) to @p b (included), at most spacing apart.
void appendLine(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double spacing, Points* out) {
  const double len = (b - a).norm();
  if (len < 1e-9) return;
  const int n = std::max(1, static_cast<int>(std::ceil(len / spacing)));
  for (int i = 1; i <= n; ++i) out->push_back(a + (b - a) * (static_cast<double>(i) / n));
}

}  // namespace

RoundedPath roundCorners(const Points& polyline, double radius, double spacing, double max_turn) {
  RoundedPath out;
  const std::size_t n = polyline.size();
  if (n < 2 || !(radius > 0.0) || !(spacing > 0.0)) {
    out.why = "needs 2 points, a radius and a spacing > 0";
    return out;
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (!polyline[i].allFinite() || (polyline[i + 1] - polyline[i]).norm() < 1e-9) {
      out.why = "repeated or non-finite vertex " + std::to_string(i);
      return out;
    }
  }
  std::vector<double> turn(n, 0.0);
  out.tangent_length.assign(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector3d din = (polyline[i] - polyline[i - 1]).normalized();
    const Eigen::Vector3d dout = (polyline[i + 1] - polyline[i]).normalized();
    turn[i] = std::acos(std::clamp(din.dot(dout), -1.0, 1.0));
    if (turn[i] > max_turn) {
      std::ostringstream o;
      o << "turn of " << turn[i] * 180.0 / M_PI << " deg at vertex " << i;
      out.why = o.str();
      return out;
    }
    out.tangent_length[i] = radius * std::tan(0.5 * turn[i]);
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double leg = (polyline[i + 1] - polyline[i]).norm();
    if (out.tangent_length[i] + out.tangent_length[i + 1] > leg + 1e-12) {
      std::ostringstream o;
      o << "leg " << i << " (" << leg << " m) is shorter than its arcs need ("
        << out.tangent_length[i] + out.tangent_length[i + 1] << " m)";
      out.why = o.str();
      return out;
    }
  }
  out.samples.push_back(polyline[0]);
  Eigen::Vector3d cursor = polyline[0];
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector3d din = (polyline[i] - polyline[i - 1]).normalized();
    const Eigen::Vector3d dout = (polyline[i + 1] - polyline[i]).normalized();
    const Eigen::Vector3d t1 = polyline[i] - out.tangent_length[i] * din;
    appendLine(cursor, t1, spacing, &out.samples);
    out.length += (t1 - cursor).norm();
    cursor = t1;
    if (turn[i] < 1e-9) continue;
    const Eigen::Vector3d normal = (dout - dout.dot(din) * din).normalized();
    const Eigen::Vector3d centre = t1 + radius * normal;
    const double arc = radius * turn[i];
    const int m = std::max(1, static_cast<int>(std::ceil(arc / spacing)));
    for (int k = 1; k <= m; ++k) {
      const double th = turn[i] * static_cast<double>(k) / m;
      out.samples.push_back(centre + radius * (-normal * std::cos(th) + din * std::sin(th)));
    }
    out.length += arc;
    cursor = out.samples.back();
  }
  appendLine(cursor, polyline[n - 1], spacing, &out.samples);
  out.length += (polyline[n - 1] - cursor).norm();
  out.feasible = true;
  return out;
}

double maxCurvature(const snake_kinematics::CubicBSpline& curve, double u0, double u1, double step, double* at) {
  double best = 0.0;
  double best_u = u0;
  const double len = std::fabs(curve.arcLength(u0, u1));
  const int n = std::max(2, static_cast<int>(std::ceil(len / step)));
  for (int i = 0; i <= n; ++i) {
    const double u = u0 + (u1 - u0) * static_cast<double>(i) / n;
    const double k = curve.curvature(u);
    if (k > best) {
      best = k;
      best_u = u;
    }
  }
  if (at != nullptr) *at = best_u;
  return best;
}

double maxDiscreteCurvature(const Points& samples) {
  double best = 0.0;
  for (std::size_t i = 1; i + 1 < samples.size(); ++i) {
    const Eigen::Vector3d a = samples[i] - samples[i - 1];
    const Eigen::Vector3d b = samples[i + 1] - samples[i];
    const double la = a.norm(), lb = b.norm();
    if (la < 1e-12 || lb < 1e-12) continue;
    const double turn = std::acos(std::clamp(a.dot(b) / (la * lb), -1.0, 1.0));
    // The chord of an arc of radius r and angle phi is 2 r sin(phi / 2); consecutive chords turn by phi.
    best = std::max(best, 2.0 * std::sin(0.5 * turn) / (0.5 * (la + lb)));
  }
  return best;
}

}  // namespace snake_motion_planning
