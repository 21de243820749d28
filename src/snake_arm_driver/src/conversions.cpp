#include "snake_arm_driver/conversions.h"

#include <snake_common/joint_state.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace snake_arm_driver {

sensor_msgs::JointState toJointState(const Snapshot& s, const std::vector<std::string>& names, const ros::Time& stamp) {
  sensor_msgs::JointState js =
      snake_common::makeJointState(names, std::vector<double>(s.joints.data(), s.joints.data() + kDof),
                                   std::vector<double>(s.joint_velocities.data(), s.joint_velocities.data() + kDof));
  js.header.stamp = stamp;
  return js;
}

snake_msgs::MotorStateArray toMotorStates(const Snapshot& s, const ros::Time& stamp) {
  snake_msgs::MotorStateArray a;
  a.header.stamp = stamp;
  for (const MotorStatus& m : s.motors) {
    snake_msgs::MotorState ms;
    ms.id = m.id;
    ms.name = m.name;
    ms.position = m.angle;
    ms.velocity = m.speed;
    ms.current = m.current;
    ms.temperature = m.temperature;
    ms.encoder = m.encoder;
    ms.voltage = m.voltage;
    ms.error_flags = m.error_flags;
    ms.brake_engaged = m.brake_holding;
    ms.responding = m.responding;
    ms.round_trip = m.round_trip;
    a.motors.push_back(ms);
  }
  return a;
}

std::vector<RawPoint> toRawPoints(const trajectory_msgs::JointTrajectory& t) {
  std::vector<RawPoint> points;
  for (const auto& p : t.points) {
    RawPoint r;
    r.time_from_start = p.time_from_start.toSec();
    r.positions = p.positions;
    r.velocities = p.velocities;
    points.push_back(r);
  }
  return points;
}

Tolerances toTolerances(const snake_msgs::FollowJointTrajectoryGoal& goal, const std::vector<std::string>& names) {
  Tolerances t;
  auto apply = [&](const std::vector<snake_msgs::JointTolerance>& list, const char* field, DofVector* out) {
    for (std::size_t k = 0; k < list.size(); ++k) {
      const auto& tol = list[k];
      const auto it = std::find(names.begin(), names.end(), tol.name);
      if (it == names.end())
        throw std::invalid_argument(std::string(field) + "[" + std::to_string(k) + "] names unknown joint '" +
                                    tol.name + "'");
      // Negative: no limit (the FollowJointTrajectory convention); NaN is passed on for the core to refuse.
      (*out)[it - names.begin()] = tol.position < 0.0 ? std::numeric_limits<double>::infinity() : tol.position;
    }
  };
  apply(goal.path_tolerance, "path_tolerance", &t.path);
  apply(goal.goal_tolerance, "goal_tolerance", &t.goal);
  t.goal_time = goal.goal_time_tolerance.isZero() ? -1.0 : goal.goal_time_tolerance.toSec();
  return t;
}

int32_t toErrorCode(TrajectoryOutcome o) {
  using R = snake_msgs::FollowJointTrajectoryResult;
  switch (o) {
    case TrajectoryOutcome::kSucceeded: return R::SUCCESSFUL;
    case TrajectoryOutcome::kInvalidJoints: return R::INVALID_JOINTS;
    case TrajectoryOutcome::kPathTolerance: return R::PATH_TOLERANCE_VIOLATED;
    case TrajectoryOutcome::kGoalTolerance: return R::GOAL_TOLERANCE_VIOLATED;
    default: return R::INVALID_GOAL;
  }
}

snake_msgs::FollowJointTrajectoryFeedback toFeedback(const TrajectoryStatus& s, const std::vector<std::string>& names,
                                                     const ros::Time& stamp) {
  snake_msgs::FollowJointTrajectoryFeedback f;
  f.header.stamp = stamp;
  f.joint_names = names;
  f.desired.positions.assign(s.desired.data(), s.desired.data() + kDof);
  f.desired.velocities.assign(s.desired_velocity.data(), s.desired_velocity.data() + kDof);
  f.desired.time_from_start = ros::Duration(s.time);
  f.actual.positions.assign(s.actual.data(), s.actual.data() + kDof);
  f.actual.time_from_start = ros::Duration(s.time);
  const DofVector e = s.desired - s.actual;
  f.error.positions.assign(e.data(), e.data() + kDof);
  f.error.time_from_start = ros::Duration(s.time);
  return f;
}

}  // namespace snake_arm_driver
