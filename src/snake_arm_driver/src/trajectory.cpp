#include "snake_arm_driver/trajectory.h"

#include <cmath>
#include <map>
#include <sstream>

namespace snake_arm_driver {

namespace {
constexpr double kStartTolerance = 1e-3;  ///< rad (m for the feed): a t = 0 point this close is the start
}  // namespace

const std::vector<std::string>& dofNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n{"feed_joint"};
    for (int i = 1; i <= snake_kinematics::kNumJoints; ++i) n.push_back("snake_joint_" + std::to_string(i));
    return n;
  }();
  return names;
}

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

  std::map<std::string, int> index;
  for (int i = 0; i < kDof; ++i) index[dofNames()[i]] = i;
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
      if (!std::isfinite(x)) return refuse(TrajectoryError::kInvalidGoal, where.str() + ": " + names[k] + " is not finite");
      if (x < lower[c] - 1e-9 || x > upper[c] + 1e-9) {
        std::ostringstream m;
        m << where.str() << ": " << names[k] << " = " << x << " is outside its limits [" << lower[c] << ", "
          << upper[c] << "]";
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
  if (!have_velocities) {
    // Zero at both ends; inside, the slope of the chord through the neighbours (a C1 Catmull-Rom-like spline).
    const size_t n = times_.size();
    for (size_t i = 0; i < n; ++i) {
      if (i == 0 || i + 1 == n) {
        velocities_[i].setZero();
      } else {
        velocities_[i] = (positions_[i + 1] - positions_[i - 1]) / (times_[i + 1] - times_[i - 1]);
      }
    }
  }
  *error = TrajectoryError::kNone;
  message->clear();
  return true;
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
