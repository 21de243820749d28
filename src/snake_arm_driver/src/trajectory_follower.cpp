#include "snake_arm_driver/trajectory_follower.h"

#include <cmath>
#include <sstream>

namespace snake_arm_driver {

TrajectoryFollower::Step TrajectoryFollower::step(double t, const DofVector& actual) const {
  Step s;
  s.desired = trajectory_.sample(t, &s.velocity);
  const auto& named = trajectory_.named();
  const double end = trajectory_.duration();
  if (t < end) {
    for (int j = 0; j < kDof; ++j) {
      if (!named[j]) continue;
      const double err = std::fabs(actual[j] - s.desired[j]);
      if (err > tolerances_.path[j]) {
        std::ostringstream m;
        m << names_[j] << " is " << err << " from the path at t = " << t << " s (tolerance " << tolerances_.path[j]
          << ")";
        s.outcome = TrajectoryOutcome::kPathTolerance;
        s.message = m.str();
        return s;
      }
    }
    return s;
  }
  std::ostringstream first_outside;
  bool inside = true;
  for (int j = 0; j < kDof; ++j) {
    if (!named[j]) continue;
    const double err = std::fabs(actual[j] - trajectory_.goal()[j]);
    if (err > tolerances_.goal[j]) {
      if (inside)
        first_outside << names_[j] << " is " << err << " from the goal (tolerance " << tolerances_.goal[j] << ")";
      inside = false;
    }
  }
  if (inside) {
    s.outcome = TrajectoryOutcome::kSucceeded;
    s.message = "goal reached";
  } else if (t > end + tolerances_.goal_time) {
    s.outcome = TrajectoryOutcome::kGoalTolerance;
    s.message = first_outside.str() + " after the goal time tolerance";
  }
  return s;
}

}  // namespace snake_arm_driver
