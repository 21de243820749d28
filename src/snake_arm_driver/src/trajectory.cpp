#include "snake_arm_driver/trajectory.h"

#include <cmath>
#include <map>
#include <sstream>

namespace snake_arm_driver {

namespace {
constexpr double kStartTolerance = 1e-3;  ///< rad (m for the feed): a t = 0 point this close is the start
}  // namespace

bool Trajectory::build(const snake_kinematics::ArmModel& model, const std::vector<std::string>& names,
                       const std::vector<RawPoint>& points, const DofVector& start, TrajectoryError* error,
                       std::string* message) {
  auto refuse = [&](TrajectoryError e, const std::string& m) {
    *error = e;
    *message = m;
    times_.clear();
    positions_.clear();
    velocities_.clear();
    return false;
  };
  times_.clear();
  positions_.clear();
  velocities_.clear();
  named_.assign(kDof, false);

  const std::vector<std::string> dof_names = model.jointNames();
  std::map<std::string, int> index;
  for (int i = 0; i < kDof; ++i) index[dof_names[i]] = i;
  std::vector<int> column(names.size());
  for (size_t k = 0; k < names.size(); ++k) {
    auto it = index.find(names[k]);
    if (it == index.end()) return refuse(TrajectoryError::kInvalidJoints, "unknown joint '" + names[k] + "'");
    if (named_[it->second]) return refuse(TrajectoryError::kInvalidJoints, "joint '" + names[k] + "' named twice");
    named_[it->second] = true;
    column[k] = it->second;
  }
  if (names.empty()) return refuse(TrajectoryError::kInvalidJoints, "the goal names no joints");
  if (points.empty()) return refuse(TrajectoryError::kInvalidGoal, "the trajectory has no points");

  const DofVector lower = model.lowerLimits(), upper = model.upperLimits();

  double previous = 0.0;
  bool have_velocities = true;
  for (size_t p = 0; p < points.size(); ++p) {
    const RawPoint& pt = points[p];
    std::ostringstream where;
    where << "point " << p;
    if (!std::isfinite(pt.time_from_start) || pt.time_from_start < 0.0)
      return refuse(TrajectoryError::kInvalidGoal, where.str() + ": time_from_start must be finite and >= 0");
    if (p > 0 && pt.time_from_start <= previous)
      return refuse(TrajectoryError::kInvalidGoal, where.str() + ": times must increase strictly");
    if (pt.positions.size() != names.size())
      return refuse(TrajectoryError::kInvalidGoal, where.str() + ": " + std::to_string(pt.positions.size()) +
                                                       " positions for " + std::to_string(names.size()) + " joints");
    if (!pt.velocities.empty() && pt.velocities.size() != names.size())
      return refuse(TrajectoryError::kInvalidGoal, where.str() + ": velocities must be empty or one per joint");
    have_velocities = have_velocities && !pt.velocities.empty();
    DofVector q = positions_.empty() ? start : positions_.back();
    DofVector v = DofVector::Zero();
    for (size_t k = 0; k < names.size(); ++k) {
      const int c = column[k];
      const double x = pt.positions[k];
      if (!std::isfinite(x))
        return refuse(TrajectoryError::kInvalidGoal, where.str() + ": " + names[k] + " is not finite");
      if (x < lower[c] - 1e-9 || x > upper[c] + 1e-9) {
        std::ostringstream m;
        m << where.str() << ": " << names[k] << " = " << x << " is outside its limits [" << lower[c] << ", " << upper[c]
          << "]";
        return refuse(TrajectoryError::kInvalidGoal, m.str());
      }
      q[c] = x;
      if (!pt.velocities.empty()) {
        if (!std::isfinite(pt.velocities[k]))
          return refuse(TrajectoryError::kInvalidGoal, where.str() + ": velocity of " + names[k] + " is not finite");
        v[c] = pt.velocities[k];
      }
    }
    if (p == 0 && pt.time_from_start == 0.0 && (q - start).cwiseAbs().maxCoeff() > kStartTolerance) {
      return refuse(TrajectoryError::kInvalidGoal,
                    "point 0 at time 0 must be the current position (a step would have no time to happen)");
    }
    if (p == 0 && pt.time_from_start > 0.0) {
      times_.push_back(0.0);
      positions_.push_back(start);
      velocities_.push_back(DofVector::Zero());
    }
    times_.push_back(pt.time_from_start);
    positions_.push_back(q);
    velocities_.push_back(v);
    previous = pt.time_from_start;
  }
  if (!have_velocities) estimateVelocities();
  const std::string outside = checkPathLimits(lower, upper, dof_names);
  if (!outside.empty()) return refuse(TrajectoryError::kInvalidGoal, outside);
  *error = TrajectoryError::kNone;
  message->clear();
  return true;
}

void Trajectory::estimateVelocities() {
  // Zero at both ends; inside, the monotone piecewise-cubic (PCHIP, Fritsch-Carlson/Butland) slope: zero where the
  // waypoints turn, else a weighted harmonic mean of the neighbouring chords. Each piece then stays between its
  // two waypoints, so a path through waypoints inside the limits stays inside them (a plain chord slope overshoots
  // where a move ends on a plateau).
  const size_t n = times_.size();
  for (size_t i = 0; i < n; ++i) {
    velocities_[i].setZero();
    if (i == 0 || i + 1 == n) continue;
    const double h0 = times_[i] - times_[i - 1], h1 = times_[i + 1] - times_[i];
    for (int j = 0; j < kDof; ++j) {
      const double d0 = (positions_[i][j] - positions_[i - 1][j]) / h0;
      const double d1 = (positions_[i + 1][j] - positions_[i][j]) / h1;
      if (d0 * d1 <= 0.0) continue;
      const double w0 = 2.0 * h1 + h0, w1 = h1 + 2.0 * h0;
      velocities_[i][j] = (w0 + w1) / (w0 / d0 + w1 / d1);
    }
  }
}

std::string Trajectory::checkPathLimits(const DofVector& lower, const DofVector& upper,
                                        const std::vector<std::string>& names) const {
  // The driver runs the cubic Hermite pieces, not the waypoints: find each piece's extrema in closed form (its
  // derivative is a quadratic in the piece's normalised time s) and compare them with the limits.
  for (size_t k = 1; k < times_.size(); ++k) {
    const double h = times_[k] - times_[k - 1];
    for (int j = 0; j < kDof; ++j) {
      const double p0 = positions_[k - 1][j], p1 = positions_[k][j];
      const double m0 = velocities_[k - 1][j] * h, m1 = velocities_[k][j] * h;
      const double a = 6.0 * p0 + 3.0 * m0 - 6.0 * p1 + 3.0 * m1, b = -6.0 * p0 - 4.0 * m0 + 6.0 * p1 - 2.0 * m1,
                   c = m0;
      double roots[2];
      int count = 0;
      if (std::fabs(a) < 1e-15) {
        if (std::fabs(b) > 1e-15) roots[count++] = -c / b;
      } else {
        const double disc = b * b - 4.0 * a * c;
        if (disc >= 0.0) {
          const double r = std::sqrt(disc);
          roots[count++] = (-b - r) / (2.0 * a);
          roots[count++] = (-b + r) / (2.0 * a);
        }
      }
      for (int r = 0; r < count; ++r) {
        const double s = roots[r];
        if (!(s > 0.0 && s < 1.0)) continue;
        const double s2 = s * s, s3 = s2 * s;
        const double x = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1;
        if (x < lower[j] - 1e-9 || x > upper[j] + 1e-9) {
          std::ostringstream m;
          m << "the interpolated path leaves the limits: " << names[j] << " would reach " << x
            << " at t = " << times_[k - 1] + s * h << " s, between the points at " << times_[k - 1] << " s and "
            << times_[k] << " s (limits [" << lower[j] << ", " << upper[j]
            << "]); lower the velocities there or add points";
          return m.str();
        }
      }
    }
  }
  return "";
}

DofVector Trajectory::sample(double t, DofVector* velocity) const {
  if (times_.size() == 1 || t <= times_.front()) {
    if (velocity) velocity->setZero();
    return positions_.front();
  }
  if (t >= times_.back()) {
    if (velocity) velocity->setZero();
    return positions_.back();
  }
  size_t k = 1;
  while (times_[k] < t) ++k;
  const double t0 = times_[k - 1], h = times_[k] - t0, s = (t - t0) / h;
  const DofVector& p0 = positions_[k - 1];
  const DofVector& p1 = positions_[k];
  const DofVector m0 = velocities_[k - 1] * h, m1 = velocities_[k] * h;
  // Cubic Hermite basis.
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  if (velocity) {
    const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
    *velocity = (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / h;
  }
  return h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1;
}

}  // namespace snake_arm_driver
