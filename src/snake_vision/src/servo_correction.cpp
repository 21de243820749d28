#include "snake_vision/servo_correction.h"

#include <cmath>
#include <cstdio>

namespace snake_vision {

namespace {

using snake_common::require;
constexpr double kDeg = 180.0 / M_PI;

std::string key(const std::string& prefix, const std::string& k) { return prefix.empty() ? k : prefix + "." + k; }

}  // namespace

void ServoOptions::validate(const std::string& p) const {
  require(snake_common::finiteIn(standoff, 0.0, 1.0), key(p, "standoff"), "must be in [0, 1] m");
  require(snake_common::finiteIn(tolerance, 1e-5, 0.05), key(p, "tolerance"), "must be in [1e-5, 0.05] m");
  require(snake_common::finiteIn(angle_tolerance, 0.0, 10.0 / kDeg), key(p, "angle_tolerance_deg"),
          "must be in [0, 10] deg");
  require(max_iterations >= 1 && max_iterations <= 20, key(p, "max_iterations"), "must be in [1, 20]");
  require(std::isfinite(gain) && gain > 0.0 && gain <= 1.0, key(p, "gain"), "must be in (0, 1]");
  require(snake_common::finiteIn(max_translation, 0.0, 0.5), key(p, "max_translation"), "must be in [0, 0.5] m");
  require(snake_common::finiteIn(max_angle, 0.0, M_PI / 2), key(p, "max_angle_deg"), "must be in [0, 90] deg");
}

ServoOptions loadServoOptions(const snake_common::OptionsReader& r) {
  ServoOptions o;
  o.standoff = r.getInRange("standoff", 0.0, 1.0, o.standoff);
  o.tolerance = r.getInRange("tolerance", 1e-5, 0.05, o.tolerance);
  o.angle_tolerance = r.getInRange("angle_tolerance_deg", 0.0, 10.0, o.angle_tolerance * kDeg) / kDeg;
  o.max_iterations = r.getInt("max_iterations", 1, 20, o.max_iterations);
  o.gain = r.getInRange("gain", 1e-3, 1.0, o.gain);
  o.max_translation = r.getInRange("max_translation", 0.0, 0.5, o.max_translation);
  o.max_angle = r.getInRange("max_angle_deg", 0.0, 90.0, o.max_angle * kDeg) / kDeg;
  snake_common::validateIn(r, [&] { o.validate(r.path()); });
  return o;
}

Eigen::Isometry3d standoffPose(const Eigen::Isometry3d& target, double standoff) {
  return target * Eigen::Translation3d(0.0, 0.0, -standoff);
}

bool ArmCorrection::update(const Eigen::Isometry3d& fk, const Eigen::Isometry3d& measured, double gain,
                           double max_translation, double max_angle, std::string* why) {
  const Eigen::Isometry3d e = measured * fk.inverse();
  // The size of a correction is what it does to the tool, not to the world origin: displacement of the tool point.
  const double t = (measured.translation() - fk.translation()).norm();
  const double a = Eigen::AngleAxisd(e.rotation()).angle();
  if (!e.matrix().allFinite() || t > max_translation || a > max_angle) {
    if (why) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "measured arm error %.1f mm / %.2f deg exceeds the limit (%.0f mm / %.1f deg)",
                    t * 1e3, a * kDeg, max_translation * 1e3, max_angle * kDeg);
      *why = buf;
    }
    return false;
  }
  if (!valid_ || gain >= 1.0) {
    error_ = e;
  } else {
    // Blend about the tool point: rotation by slerp, the tool point's displacement linearly.
    const Eigen::Quaterniond q0(error_.rotation()), q1(e.rotation());
    const Eigen::Matrix3d rot = q0.slerp(gain, q1).toRotationMatrix();
    const Eigen::Vector3d p = fk.translation();
    const Eigen::Vector3d moved = (1.0 - gain) * (error_ * p) + gain * (e * p);
    error_.linear() = rot;
    error_.translation() = moved - rot * p;
  }
  valid_ = true;
  ++measurements_;
  return true;
}

Eigen::Isometry3d ArmCorrection::command(const Eigen::Isometry3d& target) const {
  return valid_ ? Eigen::Isometry3d(error_.inverse() * target) : target;
}

std::vector<Eigen::Isometry3d> ArmCorrection::command(const std::vector<Eigen::Isometry3d>& path) const {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(path.size());
  for (const auto& p : path) out.push_back(command(p));
  return out;
}

Eigen::Isometry3d ArmCorrection::predict(const Eigen::Isometry3d& fk) const {
  return valid_ ? Eigen::Isometry3d(error_ * fk) : fk;
}

double ArmCorrection::translationAt(const Eigen::Vector3d& at) const { return (error_ * at - at).norm(); }

double ArmCorrection::angle() const { return Eigen::AngleAxisd(error_.rotation()).angle(); }

}  // namespace snake_vision
