// BasePlant: exact differential-drive kinematics with the slip off (straight line, turn in place, closed circle,
// the mirrored left motor), a plausible odometry drift with the slip on, the shipped YAML agreeing with
// config/base.yaml, and bad YAML refused by key.
#include <snake_common/options.h>
#include <snake_sim/plant/base_plant.h>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace {

using snake_common::OptionsError;
using snake_common::OptionsErrorKind;
using snake_sim::plant::BasePlant;
using snake_sim::plant::BasePlantOptions;
using snake_sim::plant::BaseState;
using snake_sim::plant::Pose2D;

std::string shipped() {
  std::ifstream in(SNAKE_SIM_BASE_PLANT_YAML);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

BasePlantOptions ideal() { return snake_sim::plant::loadBasePlantOptions(SNAKE_SIM_BASE_PLANT_YAML).withoutErrors(); }

// Replaces the first occurrence of @p from in the shipped YAML (which must contain it).
std::string edited(const std::string& from, const std::string& to) {
  std::string s = shipped();
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

/// The key path of the one error parsing @p yaml raises (which must be of @p kind), "<accepted>" if none.
std::string refusedKey(const std::string& yaml, OptionsErrorKind kind = OptionsErrorKind::kOutOfRange) {
  try {
    snake_sim::plant::parseBasePlantOptions(yaml, "edited.yaml");
  } catch (const OptionsError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("edited.yaml: " + e.keyPath(), 0), 0u) << e.what();
    EXPECT_EQ(e.kind(), kind) << e.what();
    return e.keyPath();
  }
  return "<accepted>";
}

TEST(BasePlantOptions, WheelDrivesTakeTheArmMotorModelWithTheBaseIdsAndLimits) {
  const BasePlantOptions o = snake_sim::plant::loadBasePlantOptions(SNAKE_SIM_BASE_PLANT_YAML);
  snake_sim::can::EmulatorOptions arm = snake_sim::can::loadEmulatorOptions(SNAKE_SIM_MOTORS_YAML);
  arm.bus_uri = "sim:///tmp/wheels.sock";
  arm.faults.frame_loss_rate = 0.2;
  const snake_sim::can::EmulatorOptions w = snake_sim::plant::wheelDriveEmulatorOptions(o, arm);
  EXPECT_EQ(w.motor_ids, (std::vector<int>{o.left_motor_id, o.right_motor_id}));
  EXPECT_FALSE(w.brake_controller);
  EXPECT_TRUE(w.overrides.empty());
  EXPECT_DOUBLE_EQ(w.motor.max_speed, o.motor_max_speed);
  EXPECT_DOUBLE_EQ(w.motor.acceleration, o.motor_acceleration);
  EXPECT_DOUBLE_EQ(w.faults.frame_loss_rate, snake_sim::can::FaultOptions().frame_loss_rate);
  EXPECT_EQ(w.bus_uri, arm.bus_uri);
  EXPECT_DOUBLE_EQ(w.motor.max_current, arm.motor.max_current);  // the rest of the motor model is the arm's
  EXPECT_NO_THROW(w.validate());
}

TEST(BasePlantOptions, ShippedYamlLoadsAndAgreesWithBaseYaml) {
  const BasePlantOptions o = snake_sim::plant::loadBasePlantOptions(SNAKE_SIM_BASE_PLANT_YAML);
  const YAML::Node wheels = YAML::LoadFile(SNAKE_BASE_YAML)["base"]["wheels"];
  EXPECT_DOUBLE_EQ(o.wheel_radius, wheels["radius"].as<double>());
  EXPECT_DOUBLE_EQ(o.wheel_separation, wheels["separation"].as<double>());
  EXPECT_EQ(o.left_motor_id, 1);
  EXPECT_EQ(o.right_motor_id, 2);
  EXPECT_DOUBLE_EQ(o.gear_ratio, 10.0);
  EXPECT_TRUE(o.slip.enabled);
  EXPECT_DOUBLE_EQ(o.slip.speed_std, 0.02);
  // The emulated motors reach SPEC section 2's v = 1.0 m/s at the wheel.
  const YAML::Node limits = YAML::LoadFile(SNAKE_BASE_YAML)["base"]["limits"];
  EXPECT_GE(o.motor_max_speed / o.gear_ratio * o.wheel_radius, limits["max_linear_velocity"].as<double>());
}

TEST(BasePlantOptions, BadYamlIsRefusedByKey) {
  constexpr OptionsErrorKind kMissing = OptionsErrorKind::kMissing;
  constexpr OptionsErrorKind kType = OptionsErrorKind::kWrongType;
  constexpr OptionsErrorKind kUnknown = OptionsErrorKind::kUnknownKey;
  EXPECT_EQ(refusedKey("other: {}", kMissing), "sim_base_plant");
  EXPECT_EQ(refusedKey(edited("    radius_m: 0.085", "    radius_m: -0.085")), "sim_base_plant.wheels.radius_m");
  EXPECT_EQ(refusedKey(edited("    radius_m: 0.085", "    radius_mm: 85"), kMissing), "sim_base_plant.wheels.radius_m");
  EXPECT_EQ(refusedKey(edited("    radius_m: 0.085", "    radius_m: 0.085\n    radius_mm: 85"), kUnknown),
            "sim_base_plant.wheels.radius_mm");
  EXPECT_EQ(refusedKey(edited("    separation_m: 0.420\n", ""), kMissing), "sim_base_plant.wheels.separation_m");
  EXPECT_EQ(refusedKey(edited("gear_ratio: 10.0", "gear_ratio: ten"), kType), "sim_base_plant.motors.gear_ratio");
  EXPECT_EQ(refusedKey(edited("gear_ratio: 10.0", "gear_ratio: .nan")), "sim_base_plant.motors.gear_ratio");
  EXPECT_EQ(refusedKey(edited("right_id: 2", "right_id: 1")), "sim_base_plant.motors.right_id");
  EXPECT_EQ(refusedKey(edited("left_id: 1", "left_id: 0")), "sim_base_plant.motors.left_id");
  EXPECT_EQ(refusedKey(edited("max_speed_deg_s: 7200.0", "max_speed_deg_s: 40000.0")),
            "sim_base_plant.motors.max_speed_deg_s");
  EXPECT_EQ(refusedKey(edited("speed_std: 0.02", "speed_std: 0.5")), "sim_base_plant.slip.speed_std");
  EXPECT_EQ(refusedKey(edited("correlation_time_s: 0.01", "correlation_time_s: 0")),
            "sim_base_plant.slip.correlation_time_s");
  EXPECT_EQ(refusedKey(edited("  seed: 1", "  seed: -1")), "sim_base_plant.seed");
  EXPECT_EQ(refusedKey(edited("rate_hz: 100.0", "rate_hz: 0.0")), "sim_base_plant.rate_hz");
  EXPECT_EQ(refusedKey(edited("  slip:", "  skid: {}\n  slip:"), kUnknown), "sim_base_plant.skid");
  EXPECT_EQ(refusedKey(shipped()), "<accepted>");
  EXPECT_EQ(refusedKey("sim_base_plant: [unclosed", OptionsErrorKind::kFile), "");
  EXPECT_THROW(snake_sim::plant::loadBasePlantOptions("/nonexistent/sim_base_plant.yaml"), OptionsError);
  BasePlantOptions bad = ideal();
  bad.wheel_separation = 0.0;
  EXPECT_THROW(BasePlant{bad}, OptionsError);
}

TEST(BasePlant, EqualWheelSpeedsDriveStraightAtRTimesOmega) {
  const BasePlantOptions o = ideal();
  BasePlant plant(o);
  const double motor = 100.0;  // rad/s; the left motor is mirrored, so equal wheel speeds are (-motor, +motor)
  const double wheel = motor / o.gear_ratio;
  for (int i = 0; i < 1000; ++i) plant.update(-motor, motor, 0.01);
  const BaseState& s = plant.state();
  EXPECT_NEAR(s.time, 10.0, 1e-9);
  EXPECT_NEAR(s.linear_velocity, o.wheel_radius * wheel, 1e-12);
  EXPECT_NEAR(s.pose.x, o.wheel_radius * wheel * 10.0, 1e-9);
  EXPECT_NEAR(s.pose.y, 0.0, 1e-9);
  EXPECT_NEAR(s.pose.yaw, 0.0, 1e-12);
  EXPECT_NEAR(s.left_wheel_angle, wheel * 10.0, 1e-9);
  EXPECT_NEAR(s.right_wheel_angle, wheel * 10.0, 1e-9);
  EXPECT_NEAR(s.distance, o.wheel_radius * wheel * 10.0, 1e-9);
}

TEST(BasePlant, MirroredLeftMotorDrivesTheLeftWheelBackwards) {
  const BasePlantOptions o = ideal();
  BasePlant plant(o);
  plant.update(10.0, 0.0, 0.1);  // left motor alone, positive
  EXPECT_LT(plant.state().left_wheel_speed, 0.0);
  EXPECT_LT(plant.state().linear_velocity, 0.0);   // the base backs ...
  EXPECT_GT(plant.state().angular_velocity, 0.0);  // ... turning counter-clockwise (right wheel at rest)
  EXPECT_LT(plant.state().pose.x, 0.0);
  double l = 0.0, r = 0.0;
  plant.motorSpeedsFor(1.0, 0.0, &l, &r);
  EXPECT_NEAR(l, -1.0 / o.wheel_radius * o.gear_ratio, 1e-12);
  EXPECT_NEAR(r, 1.0 / o.wheel_radius * o.gear_ratio, 1e-12);
}

TEST(BasePlant, OppositeWheelSpeedsTurnInPlace) {
  const BasePlantOptions o = ideal();
  BasePlant plant(o);
  const double wheel = 2.0;  // rad/s: right forwards, left backwards (both motors +wheel * gear)
  const double motor = wheel * o.gear_ratio;
  const double omega = o.wheel_radius * (wheel - (-wheel)) / o.wheel_separation;
  double yaw = 0.0;
  for (int i = 0; i < 300; ++i) {
    plant.update(motor, motor, 0.01);
    yaw += omega * 0.01;
  }
  const BaseState& s = plant.state();
  EXPECT_NEAR(s.angular_velocity, omega, 1e-12);
  EXPECT_NEAR(s.linear_velocity, 0.0, 1e-12);
  EXPECT_NEAR(s.pose.x, 0.0, 1e-12);
  EXPECT_NEAR(s.pose.y, 0.0, 1e-12);
  EXPECT_NEAR(s.pose.yaw, std::remainder(yaw, 2.0 * M_PI), 1e-9);
  EXPECT_NEAR(s.left_wheel_angle, -wheel * 3.0, 1e-9);
}

TEST(BasePlant, CircleClosesAndArcIntegrationIsExact) {
  const BasePlantOptions o = ideal();
  const double v = 0.5, omega = 0.5;  // radius 1 m, period 4 pi s
  double l = 0.0, r = 0.0;
  BasePlant plant(o);
  plant.motorSpeedsFor(v, omega, &l, &r);
  const int steps = 1000;
  const double dt = 4.0 * M_PI / steps;
  for (int i = 0; i < steps; ++i) {
    plant.update(l, r, dt);
    if (i == steps / 2 - 1) {  // half way round: (0, 2 R), heading back
      EXPECT_NEAR(plant.state().pose.x, 0.0, 1e-9);
      EXPECT_NEAR(plant.state().pose.y, 2.0 * v / omega, 1e-9);
      EXPECT_NEAR(std::fabs(plant.state().pose.yaw), M_PI, 1e-9);
    }
  }
  EXPECT_NEAR(plant.state().pose.x, 0.0, 1e-9);
  EXPECT_NEAR(plant.state().pose.y, 0.0, 1e-9);
  EXPECT_NEAR(plant.state().pose.yaw, 0.0, 1e-9);
  EXPECT_NEAR(plant.state().distance, 2.0 * M_PI * v / omega, 1e-9);

  // Exact: one step of a quarter period lands where 1000 small ones do (Euler would be off by ~0.2 m).
  BasePlant one(o), many(o);
  one.update(l, r, M_PI);
  for (int i = 0; i < 1000; ++i) many.update(l, r, M_PI / 1000);
  EXPECT_NEAR(one.state().pose.x, 1.0, 1e-9);
  EXPECT_NEAR(one.state().pose.y, 1.0, 1e-9);
  EXPECT_NEAR(one.state().pose.x, many.state().pose.x, 1e-9);
  EXPECT_NEAR(one.state().pose.y, many.state().pose.y, 1e-9);
  EXPECT_NEAR(one.state().pose.yaw, M_PI / 2, 1e-12);
}

TEST(BasePlant, RejectsBadInput) {
  BasePlant plant(ideal());
  EXPECT_THROW(plant.update(NAN, 0.0, 0.01), std::invalid_argument);
  EXPECT_THROW(plant.update(0.0, INFINITY, 0.01), std::invalid_argument);
  EXPECT_THROW(plant.update(0.0, 0.0, -0.01), std::invalid_argument);
  EXPECT_EQ(plant.state().time, 0.0);
}

// Drift of wheel odometry (the ideal plant fed the same motor speeds integrates exactly what odometry from the
// wheel angles gives) from the truth over a 10 m straight run at 1 m/s, in % of the distance.
double driftPercent(const BasePlantOptions& o) {
  BasePlant truth(o), odometry(o.withoutErrors());
  double l = 0.0, r = 0.0;
  truth.motorSpeedsFor(1.0, 0.0, &l, &r);
  for (int i = 0; i < 1000; ++i) {
    truth.update(l, r, 0.01);
    odometry.update(l, r, 0.01);
  }
  EXPECT_NEAR(odometry.state().pose.x, 10.0, 1e-9);
  const double dx = truth.state().pose.x - odometry.state().pose.x;
  const double dy = truth.state().pose.y - odometry.state().pose.y;
  return 100.0 * std::hypot(dx, dy) / odometry.state().distance;
}

TEST(BasePlant, SlipGivesAPlausibleOdometryDrift) {
  const BasePlantOptions o = snake_sim::plant::loadBasePlantOptions(SNAKE_SIM_BASE_PLANT_YAML);
  const double drift = driftPercent(o);
  std::printf("[ figures  ] odometry drift over a 10 m run, seed %llu: %.3f %% of the distance\n",
              static_cast<unsigned long long>(o.seed), drift);
  EXPECT_GT(drift, 0.1);
  EXPECT_LT(drift, 5.0);
  // Over seeds: of the same order every time, and the noise really depends on the seed.
  double sum = 0.0, lo = 1e9, hi = 0.0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    BasePlantOptions s = o;
    s.seed = seed;
    const double d = driftPercent(s);
    sum += d;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  std::printf("[ figures  ] seeds 1..20: mean %.3f %%, min %.3f %%, max %.3f %%\n", sum / 20, lo, hi);
  EXPECT_GT(sum / 20, 0.1);
  EXPECT_LT(sum / 20, 5.0);
  EXPECT_LT(lo, hi);
  // The same seed gives the same run.
  EXPECT_DOUBLE_EQ(driftPercent(o), drift);
}

}  // namespace
