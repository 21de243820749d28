/**
 * @file test_trajectory.cpp
 * @brief Time parameterisation: the joint position limits, the joint speed cap and the 50 deg/s motor limit through
 *        the cable map hold on every sample (waypoints and 20 samples inside every piece), with a speed scale.
 */
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

#include "snake_kinematics/cable_drive.h"
#include "snake_motion_planning/options.h"
#include "snake_motion_planning/trajectory.h"

namespace smp = snake_motion_planning;
namespace sk = snake_kinematics;

namespace {

constexpr double kDeg = M_PI / 180.0;

/// A path through poses up to the joint limits and the feed range (60 waypoints).
std::vector<sk::DofVector> testPath(const sk::ArmModel& model) {
  std::vector<sk::DofVector> path;
  sk::DofVector a = sk::DofVector::Zero(), b = sk::DofVector::Zero(), c = sk::DofVector::Zero();
  for (int j = 1; j <= sk::kNumJoints; ++j) {
    b[j] = (j % 2 == 0 ? 1.0 : -1.0) * 25.0 * kDeg;
    c[j] = model.dh[static_cast<std::size_t>(j - 1)].upper;  // exactly at the limit
  }
  b[0] = 0.2;
  c[0] = model.feed.upper;
  for (const auto& [from, to] : {std::make_pair(a, b), std::make_pair(b, c), std::make_pair(c, a)}) {
    for (int k = 0; k < 20; ++k) path.push_back(from + (to - from) * (0.5 - 0.5 * std::cos(M_PI * k / 20.0)));
  }
  path.push_back(a);
  return path;
}

}  // namespace

TEST(Trajectory, LimitsHoldOnEverySample) {
  const sk::ArmModel model = sk::loadArmModel(SNAKE_ARM_YAML);
  const smp::MotionPlanningOptions options = smp::loadMotionPlanningOptions(SNAKE_MOTION_PLANNING_YAML);
  const std::vector<sk::DofVector> path = testPath(model);
  for (const double scale : {1.0, 0.5, 0.1}) {
    smp::TimingOptions timing = options.timing;
    timing.speed_scale = scale;
    const smp::JointTrajectory t = smp::parameterize(model, path, timing);
    ASSERT_EQ(t.times.size(), t.positions.size());
    ASSERT_EQ(t.velocities.size(), t.positions.size());
    EXPECT_EQ(t.joint_names.size(), static_cast<std::size_t>(sk::kNumDof));
    EXPECT_EQ(t.times.front(), 0.0);
    for (std::size_t i = 1; i < t.times.size(); ++i) EXPECT_GT(t.times[i], t.times[i - 1]);
    EXPECT_EQ(t.velocities.front().cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(t.velocities.back().cwiseAbs().maxCoeff(), 0.0);
    const smp::TrajectoryLimits lim = smp::checkTrajectory(model, t, timing, 20);
    std::printf(
        "scale %.1f: %.1f s, %d samples, motor speed %.4f of its limit (motor %d at %.1f s), joint/feed speed "
        "%.4f of its cap, position violation %.2e\n",
        scale, t.duration(), lim.samples, lim.motor_speed_ratio, lim.worst_motor, lim.worst_time, lim.joint_speed_ratio,
        lim.position_violation);
    EXPECT_GT(lim.samples, 1000);
    EXPECT_LE(lim.motor_speed_ratio, 1.0 + 1e-9);
    EXPECT_LE(lim.joint_speed_ratio, 1.0 + 1e-9);
    EXPECT_EQ(lim.position_violation, 0.0);
    EXPECT_GT(std::max(lim.motor_speed_ratio, lim.joint_speed_ratio), 0.9) << "the limits are used, not wasted";
  }
  // Absolute check of the motor limit (rad/s) at full speed, independent of checkTrajectory's ratio.
  const smp::JointTrajectory t = smp::parameterize(model, path, options.timing);
  const sk::CableDrive drive(model);
  double fastest = 0.0;
  for (double time = 0.0; time <= t.duration(); time += t.duration() / 5000.0) {
    sk::DofVector v;
    const sk::DofVector q = t.sample(time, &v);
    fastest = std::max(fastest,
                       smp::motorSpeeds(drive, q, v, options.timing.feed_metres_per_motor_rev).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(fastest, options.timing.motor_speed_fraction * model.cable_drive.max_motor_speed * (1.0 + 1e-6));
  EXPECT_LE(model.cable_drive.max_motor_speed, 50.0 * kDeg + 1e-12);
}

TEST(Trajectory, CoupledCablesSetTheJointSpeedLimit) {
  const sk::ArmModel model = sk::loadArmModel(SNAKE_ARM_YAML);
  const sk::CableDrive drive(model);
  // Joint 1 moves every cable downstream of it: all 24 motors turn.
  sk::DofVector v = sk::DofVector::Zero();
  v[1] = 1.0;
  const auto m = smp::motorSpeeds(drive, sk::DofVector::Zero(), v, 0.02);
  std::array<int, sk::kNumSegments> moving{};
  for (int i = 0; i < sk::kNumCables; ++i) moving[i / 3] += std::fabs(m[i]) > 1e-6 ? 1 : 0;
  for (int s = 0; s < sk::kNumSegments; ++s) EXPECT_GE(moving[s], 2) << "segment " << s;
  // A move of joint 1 alone, with the joint cap off, is limited by the motors through the cable map.
  smp::TimingOptions timing;
  timing.use_joint_velocity_cap = false;
  sk::DofVector to = sk::DofVector::Zero();
  to[1] = 20.0 * kDeg;
  const smp::JointTrajectory t = smp::parameterize(model, {sk::DofVector::Zero(), to}, timing);
  const smp::TrajectoryLimits lim = smp::checkTrajectory(model, t, timing, 50);
  EXPECT_NEAR(lim.motor_speed_ratio, 1.0, 0.02);
  EXPECT_LE(lim.motor_speed_ratio, 1.0 + 1e-9);
  std::printf("joint 1 alone: 20 deg in %.2f s (%.2f deg/s peak joint speed allowed by the cable motors)\n",
              t.duration(), 1.5 * 20.0 / t.duration());
}

TEST(Trajectory, RefusesBadInput) {
  const sk::ArmModel model = sk::loadArmModel(SNAKE_ARM_YAML);
  sk::DofVector bad = sk::DofVector::Zero();
  bad[5] = 1.0;  // beyond 30 deg
  EXPECT_THROW(smp::parameterize(model, {sk::DofVector::Zero(), bad}), std::invalid_argument);
  bad[5] = std::nan("");
  EXPECT_THROW(smp::parameterize(model, {bad}), std::invalid_argument);
  EXPECT_THROW(smp::parameterize(model, {}), std::invalid_argument);
  smp::TimingOptions o;
  o.speed_scale = 0.0;
  EXPECT_THROW(smp::parameterize(model, {sk::DofVector::Zero()}, o), std::invalid_argument);
  // One waypoint: a trajectory of one point at t = 0.
  const smp::JointTrajectory one = smp::parameterize(model, {sk::DofVector::Zero()});
  EXPECT_EQ(one.times.size(), 1u);
  EXPECT_EQ(one.duration(), 0.0);
}
