/**
 * @file trajectory.cpp
 * @brief Time parameterisation under the cable-motor speed limit (see trajectory.h).
 */
#include "snake_motion_planning/trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace snake_motion_planning {

using snake_kinematics::ArmModel;
using snake_kinematics::CableDrive;
using snake_kinematics::DofVector;
using snake_kinematics::kNumCables;
using snake_kinematics::kNumDof;
using MotorVector = Eigen::Matrix<double, kNumCables + 1, 1>;

namespace {

void check(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("TimingOptions." + field + " " + what);
}

/// Hermite basis on [0, 1] and its derivative.
void hermite(const DofVector& p0, const DofVector& v0, const DofVector& p1, const DofVector& v1, double h, double s,
             DofVector* p, DofVector* v) {
  const double s2 = s * s, s3 = s2 * s;
  if (p != nullptr) {
    *p = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * v0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * v1;
  }
  if (v != nullptr) {
    *v = ((6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * h * v0 + (-6 * s2 + 6 * s) * p1 + (3 * s2 - 2 * s) * h * v1) /
         h;
  }
}

/// Monotone slopes: 0 at the ends and where a coordinate turns, the smaller neighbouring secant elsewhere.
void slopes(JointTrajectory* t) {
  const std::size_t n = t->positions.size();
  t->velocities.assign(n, DofVector::Zero());
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const DofVector a = (t->positions[i] - t->positions[i - 1]) / (t->times[i] - t->times[i - 1]);
    const DofVector b = (t->positions[i + 1] - t->positions[i]) / (t->times[i + 1] - t->times[i]);
    for (int k = 0; k < kNumDof; ++k) {
      if (a[k] * b[k] > 0.0)
        t->velocities[i][k] = (a[k] > 0.0 ? 1.0 : -1.0) * std::min(std::fabs(a[k]), std::fabs(b[k]));
    }
  }
}

struct Limits {
  double motor = 0.0;  // rad/s
  double joint = 0.0;  // rad/s (<= 0: no cap)
  double feed = 0.0;   // m/s
};

Limits limitsOf(const ArmModel& model, const TimingOptions& o) {
  Limits l;
  l.motor = o.speed_scale * o.motor_speed_fraction * model.cable_drive.max_motor_speed;
  l.joint = o.use_joint_velocity_cap ? o.speed_scale * model.max_joint_velocity : 0.0;
  l.feed = o.speed_scale * model.feed.max_velocity;
  return l;
}

/// Largest ratio of speed to its limit at (q, qdot); *motor gets the worst motor index.
double ratioAt(const CableDrive& drive, const Limits& l, const TimingOptions& o, const DofVector& q,
               const DofVector& qdot, double* motor_ratio, double* joint_ratio, int* worst) {
  const MotorVector m = motorSpeeds(drive, q, qdot, o.feed_metres_per_motor_rev);
  Eigen::Index idx = 0;
  const double mr = m.cwiseAbs().maxCoeff(&idx) / l.motor;
  double jr = std::fabs(qdot[0]) / l.feed;
  if (l.joint > 0.0) jr = std::max(jr, qdot.tail<snake_kinematics::kNumJoints>().cwiseAbs().maxCoeff() / l.joint);
  if (motor_ratio != nullptr) *motor_ratio = mr;
  if (joint_ratio != nullptr) *joint_ratio = jr;
  if (worst != nullptr) *worst = static_cast<int>(idx);
  return std::max(mr, jr);
}

}  // namespace

void TimingOptions::validate() const {
  check(std::isfinite(speed_scale) && speed_scale > 0.0 && speed_scale <= 1.0, "speed_scale", "must be in (0, 1]");
  check(std::isfinite(motor_speed_fraction) && motor_speed_fraction > 0.0 && motor_speed_fraction <= 1.0,
        "motor_speed_fraction", "must be in (0, 1]");
  check(std::isfinite(feed_metres_per_motor_rev) && feed_metres_per_motor_rev > 0.0, "feed_metres_per_motor_rev",
        "must be > 0");
  check(samples_per_piece >= 1 && samples_per_piece <= 1000, "samples_per_piece", "must be in [1, 1000]");
  check(max_iterations >= 1 && max_iterations <= 1000, "max_iterations", "must be in [1, 1000]");
  check(std::isfinite(min_piece_duration) && min_piece_duration > 0.0, "min_piece_duration", "must be > 0 s");
}

DofVector JointTrajectory::sample(double t, DofVector* velocity) const {
  if (times.empty()) throw std::invalid_argument("JointTrajectory::sample: empty trajectory");
  if (times.size() == 1 || t <= times.front()) {
    if (velocity != nullptr) *velocity = velocities.front();
    return positions.front();
  }
  if (t >= times.back()) {
    if (velocity != nullptr) *velocity = velocities.back();
    return positions.back();
  }
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  const double h = times[i + 1] - times[i];
  DofVector p;
  hermite(positions[i], velocities[i], positions[i + 1], velocities[i + 1], h, (t - times[i]) / h, &p, velocity);
  return p;
}

MotorVector motorSpeeds(const CableDrive& drive, const DofVector& q, const DofVector& qdot,
                        double feed_metres_per_motor_rev) {
  const snake_kinematics::JointVector joints = q.tail<snake_kinematics::kNumJoints>();
  const snake_kinematics::CableVector dl = drive.lengthJacobian(joints) * qdot.tail<snake_kinematics::kNumJoints>();
  MotorVector m;
  for (int i = 0; i < kNumCables; ++i) {
    m[i] = dl[i] * drive.motorAnglePerMetre(i / snake_kinematics::kCablesPerSegment);
  }
  m[kNumCables] = qdot[0] * 2.0 * M_PI / feed_metres_per_motor_rev;
  return m;
}

JointTrajectory parameterize(const ArmModel& model, const std::vector<DofVector>& path, const TimingOptions& options) {
  options.validate();
  if (path.empty()) throw std::invalid_argument("parameterize: empty path");
  JointTrajectory t;
  t.joint_names = model.jointNames();
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!path[i].allFinite())
      throw std::invalid_argument("parameterize: waypoint " + std::to_string(i) + " is not finite");
    if (!model.withinLimits(path[i])) {
      throw std::invalid_argument("parameterize: waypoint " + std::to_string(i) + " is outside the limits by " +
                                  std::to_string(model.limitViolation(path[i])));
    }
    if (!t.positions.empty() && (path[i] - t.positions.back()).cwiseAbs().maxCoeff() < 1e-12) continue;
    t.positions.push_back(path[i]);
  }
  const CableDrive drive(model);
  const Limits lim = limitsOf(model, options);
  const std::size_t n = t.positions.size();
  // Piece durations from the secant speeds.
  std::vector<double> h(n > 0 ? n - 1 : 0, options.min_piece_duration);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const DofVector dq = t.positions[i + 1] - t.positions[i];
    const DofVector mid = 0.5 * (t.positions[i] + t.positions[i + 1]);
    h[i] = std::max(h[i], ratioAt(drive, lim, options, mid, dq, nullptr, nullptr, nullptr));
  }
  auto rebuild = [&] {
    t.times.assign(n, 0.0);
    for (std::size_t i = 0; i + 1 < n; ++i) t.times[i + 1] = t.times[i] + h[i];
    slopes(&t);
  };
  rebuild();
  // Stretch the pieces whose Hermite velocity exceeds a limit inside.
  for (int pass = 0; pass < options.max_iterations; ++pass) {
    bool stretched = false;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      double worst = 0.0;
      for (int j = 0; j <= options.samples_per_piece + 1; ++j) {
        const double s = static_cast<double>(j) / (options.samples_per_piece + 1);
        DofVector p, v;
        hermite(t.positions[i], t.velocities[i], t.positions[i + 1], t.velocities[i + 1], h[i], s, &p, &v);
        worst = std::max(worst, ratioAt(drive, lim, options, p, v, nullptr, nullptr, nullptr));
      }
      // The speed between the samples can exceed the sampled peak by ~1.2 % (a parabola sampled 9 times), so the
      // pieces are stretched to a target below the limit.
      constexpr double kTarget = 0.985;
      if (worst > kTarget) {
        h[i] *= worst / kTarget * 1.0001;
        stretched = true;
      }
    }
    rebuild();
    if (!stretched) break;
  }
  return t;
}

TrajectoryLimits checkTrajectory(const ArmModel& model, const JointTrajectory& trajectory, const TimingOptions& options,
                                 int samples_per_piece) {
  TrajectoryLimits out;
  const CableDrive drive(model);
  const Limits lim = limitsOf(model, options);
  const std::size_t n = trajectory.positions.size();
  auto visit = [&](double time, const DofVector& p, const DofVector& v) {
    double mr = 0.0, jr = 0.0;
    int worst = -1;
    ratioAt(drive, lim, options, p, v, &mr, &jr, &worst);
    if (mr > out.motor_speed_ratio) {
      out.motor_speed_ratio = mr;
      out.worst_motor = worst;
      out.worst_time = time;
    }
    out.joint_speed_ratio = std::max(out.joint_speed_ratio, jr);
    out.position_violation = std::max(out.position_violation, model.limitViolation(p));
    ++out.samples;
  };
  for (std::size_t i = 0; i < n; ++i) {
    visit(trajectory.times[i], trajectory.positions[i], trajectory.velocities[i]);
    if (i + 1 == n) break;
    const double t0 = trajectory.times[i], t1 = trajectory.times[i + 1];
    for (int j = 1; j <= samples_per_piece; ++j) {
      const double time = t0 + (t1 - t0) * static_cast<double>(j) / (samples_per_piece + 1);
      DofVector v;
      const DofVector p = trajectory.sample(time, &v);
      visit(time, p, v);
    }
  }
  return out;
}

}  // namespace snake_motion_planning
