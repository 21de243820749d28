#include "snake_sim/plant/limit_monitor.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace snake_sim {
namespace plant {

namespace sk = snake_kinematics;

TrueLimitMonitor::TrueLimitMonitor(const sk::ArmModel& model, double joint_tolerance, double feed_tolerance)
    : lower_(model.lowerLimits()),
      upper_(model.upperLimits()),
      names_(model.jointNames()),
      joint_tolerance_(joint_tolerance),
      feed_tolerance_(feed_tolerance) {
  if (!std::isfinite(joint_tolerance) || joint_tolerance < 0.0)
    throw std::invalid_argument("TrueLimitMonitor: joint tolerance must be finite and >= 0");
  if (!std::isfinite(feed_tolerance) || feed_tolerance < 0.0)
    throw std::invalid_argument("TrueLimitMonitor: feed tolerance must be finite and >= 0");
}

bool TrueLimitMonitor::observe(const PlantState& state) {
  ++observed_;
  LimitExcursion here;
  for (int i = 0; i < sk::kNumDof; ++i) {
    const double x = state.dof[i];
    if (std::abs(x) > std::abs(extremes_[i])) extremes_[i] = x;
    const double tolerance = i == sk::kFeedIndex ? feed_tolerance_ : joint_tolerance_;
    double excess = 0.0;
    double limit = 0.0;
    if (x > upper_[i] + tolerance) {
      excess = x - upper_[i];
      limit = upper_[i];
    } else if (x < lower_[i] - tolerance) {
      excess = lower_[i] - x;
      limit = lower_[i];
    } else if (!std::isfinite(x)) {
      excess = INFINITY;
      limit = upper_[i];
    }
    if (excess > here.excess) here = LimitExcursion{i, x, limit, excess, state.time};
  }
  if (here.dof < 0) return false;
  ++violations_;
  if (first_.dof < 0) first_ = here;
  if (here.excess > worst_.excess) worst_ = here;
  return true;
}

std::string TrueLimitMonitor::describe(const LimitExcursion& e) const {
  if (e.dof < 0) return "none";
  char buf[256];
  if (e.dof == sk::kFeedIndex) {
    std::snprintf(buf, sizeof buf, "%s at %.4f m, %.4f m past its limit %.4f at t = %.2f s", names_[e.dof].c_str(),
                  e.value, e.excess, e.limit, e.time);
  } else {
    std::snprintf(buf, sizeof buf, "%s at %.4f rad (%.2f deg), %.4f rad past its limit %.4f at t = %.2f s",
                  names_[e.dof].c_str(), e.value, e.value * 180.0 / M_PI, e.excess, e.limit, e.time);
  }
  return buf;
}

void TrueLimitMonitor::reset() {
  violations_ = 0;
  observed_ = 0;
  first_ = LimitExcursion();
  worst_ = LimitExcursion();
  extremes_.setZero();
}

}  // namespace plant
}  // namespace snake_sim
