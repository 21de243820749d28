// TrueLimitMonitor: the true arm of the shipped plant (every error source on) commanded to each limit stays within
// the shipped allowance; a true joint past it (issue 12's 48 deg snake_joint_16) is a violation named in degrees.
#include <snake_sim/plant/arm_plant.h>
#include <snake_sim/plant/limit_monitor.h>
#include <snake_sim/plant/plant_options.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace {

namespace sk = snake_kinematics;
using snake_sim::plant::ArmPlant;
using snake_sim::plant::PlantOptions;
using snake_sim::plant::PlantState;
using snake_sim::plant::TrueLimitMonitor;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

sk::ArmModel model() { return sk::loadArmModel(SNAKE_ARM_YAML); }
PlantOptions defaults() { return snake_sim::plant::loadPlantOptions(SNAKE_SIM_ARM_PLANT_YAML); }

TrueLimitMonitor monitorFor(const sk::ArmModel& m, const PlantOptions& o) {
  return TrueLimitMonitor(m, o.limit_monitor.joint_tolerance, o.limit_monitor.feed_tolerance);
}

/// Drives the plant from @p from to @p to in steps of at most 0.5 deg (1 mm of feed), watching every state.
void move(ArmPlant* plant, TrueLimitMonitor* monitor, const sk::DofVector& from, const sk::DofVector& to) {
  const sk::DofVector d = to - from;
  const double span = std::max(sk::jointsOf(d).cwiseAbs().maxCoeff() / (0.5 * kDeg), std::abs(d[0]) / 0.001);
  const int steps = std::max(1, static_cast<int>(std::ceil(span)));
  for (int s = 1; s <= steps; ++s) monitor->observe(plant->update(plant->motorAnglesFor(from + d * s / steps), 0.01));
}

TEST(TrueLimitMonitor, TheShippedPlantAtEveryLimitStaysWithinTheAllowance) {
  const sk::ArmModel m = model();
  const PlantOptions o = defaults();
  ArmPlant plant(m, o);
  TrueLimitMonitor monitor = monitorFor(m, o);
  const sk::DofVector lower = m.lowerLimits(), upper = m.upperLimits();
  sk::DofVector rest = sk::DofVector::Zero();
  rest[0] = 0.5 * (lower[0] + upper[0]);
  double worst_excess = 0.0;  // rad past a joint limit, the closest call
  auto watch = [&](const sk::DofVector& target) {
    move(&plant, &monitor, rest, target);
    for (int j = 1; j < sk::kNumDof; ++j)
      worst_excess = std::max(worst_excess, std::abs(plant.state().dof[j]) - upper[j]);
    move(&plant, &monitor, target, rest);
  };
  for (int i = 0; i < sk::kNumDof; ++i) {
    for (const double limit : {lower[i], upper[i]}) {
      sk::DofVector target = rest;
      target[i] = limit;
      watch(target);
    }
  }
  // Every joint at the same limit together: the longest lever for the sag.
  for (const double side : {-1.0, 1.0}) {
    sk::DofVector target = rest;
    for (int j = 1; j < sk::kNumDof; ++j) target[j] = side > 0 ? upper[j] : lower[j];
    watch(target);
  }
  std::printf("closest call: %.3f deg past a joint limit (allowance %.2f deg); extremes(16) %.3f deg\n",
              worst_excess / kDeg, o.limit_monitor.joint_tolerance / kDeg, monitor.extremes()[16] / kDeg);
  EXPECT_EQ(monitor.violations(), 0u) << monitor.describe(monitor.first());
  EXPECT_GT(monitor.observed(), 100u);
  // The allowance is not so wide that it hides nothing: the true arm does pass the nominal limit somewhere.
  EXPECT_GT(worst_excess, 0.0);
  EXPECT_LT(worst_excess, o.limit_monitor.joint_tolerance);
}

TEST(TrueLimitMonitor, AJointPastItsLimitIsAViolationNamedInDegrees) {
  const sk::ArmModel m = model();
  const PlantOptions o = defaults().withoutErrors();
  ArmPlant plant(m, o);
  TrueLimitMonitor monitor = monitorFor(m, defaults());
  sk::DofVector x = sk::DofVector::Zero();
  move(&plant, &monitor, x, x);
  EXPECT_EQ(monitor.violations(), 0u);
  sk::DofVector bent = x;
  bent[16] = 0.844;  // the true snake_joint_16 of issue 12, defect 2
  move(&plant, &monitor, x, bent);
  ASSERT_GT(monitor.violations(), 0u);
  EXPECT_EQ(monitor.first().dof, 16);
  EXPECT_EQ(monitor.worst().dof, 16);
  EXPECT_NEAR(monitor.worst().value, 0.844, 1e-6);
  EXPECT_NEAR(monitor.worst().excess, 0.844 - 30.0 * kDeg, 1e-6);
  // The first violation is the first step past limit + allowance, not the worst.
  EXPECT_GT(monitor.first().value, 30.0 * kDeg + defaults().limit_monitor.joint_tolerance);
  EXPECT_LT(monitor.first().value, monitor.worst().value);
  const std::string text = monitor.describe(monitor.worst());
  EXPECT_NE(text.find("snake_joint_16 at 0.8440 rad (48.36 deg)"), std::string::npos) << text;
  EXPECT_NE(text.find("past its limit 0.5236"), std::string::npos) << text;
  EXPECT_NEAR(monitor.extremes()[16], 0.844, 1e-6);
  monitor.reset();
  EXPECT_EQ(monitor.violations(), 0u);
  EXPECT_EQ(monitor.first().dof, -1);
  EXPECT_EQ(monitor.describe(monitor.first()), "none");
}

TEST(TrueLimitMonitor, TheFeedAndTheNegativeSideAndNonFiniteStates) {
  const sk::ArmModel m = model();
  TrueLimitMonitor monitor(m, 1.0 * kDeg, 0.002);
  PlantState s;
  s.dof.setZero();
  s.dof[0] = m.feed.upper + 0.001;  // inside the feed allowance
  EXPECT_FALSE(monitor.observe(s));
  s.dof[0] = m.feed.lower - 0.003;
  s.time = 2.5;
  EXPECT_TRUE(monitor.observe(s));
  EXPECT_EQ(monitor.first().dof, 0);
  EXPECT_NEAR(monitor.first().limit, m.feed.lower, 1e-12);
  EXPECT_NE(monitor.describe(monitor.first()).find("feed_joint at"), std::string::npos);
  EXPECT_NE(monitor.describe(monitor.first()).find("t = 2.50 s"), std::string::npos);
  s.dof[0] = 0.5 * (m.feed.lower + m.feed.upper);
  s.dof[3] = -31.5 * kDeg;
  EXPECT_TRUE(monitor.observe(s));
  EXPECT_EQ(monitor.worst().dof, 3);
  EXPECT_NEAR(monitor.worst().excess, 1.5 * kDeg, 1e-12);
  EXPECT_NEAR(monitor.worst().limit, -30.0 * kDeg, 1e-12);
  s.dof[3] = std::nan("");
  EXPECT_TRUE(monitor.observe(s));
  EXPECT_EQ(monitor.worst().dof, 3);
  EXPECT_EQ(monitor.violations(), 3u);
  EXPECT_THROW(TrueLimitMonitor(m, -0.1, 0.0), std::invalid_argument);
  EXPECT_THROW(TrueLimitMonitor(m, 0.0, std::nan("")), std::invalid_argument);
}

}  // namespace
