// BaseDriverCore against an in-process simulated bus and the two emulated wheel drives: start-up, odometry from
// the encoders (multi-turn, with frame loss), acceleration limits, the watchdog, and latched motor faults.
#include <gtest/gtest.h>
#include <snake_base_driver/driver_core.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "base_rig.h"

namespace {

using namespace snake_base_driver;
using snake_sim::can::MotorMode;
using Clock = std::chrono::steady_clock;

BaseDriverOptions shippedOptions(const std::string& uri) {
  BaseDriverOptions o = loadBaseDriverOptions(SNAKE_BASE_DRIVER_YAML, SNAKE_BASE_YAML);
  o.bus_uri = uri;
  return o;
}

bool waitFor(const std::function<bool()>& done, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return done();
}

// Repeats a velocity command every 50 ms for @p seconds (a cmd_vel publisher at 20 Hz).
void drive(BaseDriverCore& core, double v, double omega, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  std::string msg;
  while (Clock::now() < end) {
    core.setVelocity(v, omega, &msg);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

class BaseCore : public ::testing::Test {
 protected:
  explicit BaseCore(const std::string& name = "core")
      : rig_(name + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name()),
        options_(shippedOptions(rig_.uri())) {}
  void startCore() {
    core_ = std::make_unique<BaseDriverCore>(options_, snake_can::openCanBus(rig_.uri()));
    core_->start();
    ASSERT_TRUE(waitFor([&] { return core_->snapshot().state == BaseState::kRunning; }, 2.0))
        << core_->snapshot().fault;
    left0_ = rig_.emulator().motor(options_.left.id).true_angle;
    right0_ = rig_.emulator().motor(options_.right.id).true_angle;
  }
  // True wheel angles (rolling forwards positive) since startCore(), from the emulators' true shaft angles.
  double trueLeftWheel() {
    return -(rig_.emulator().motor(options_.left.id).true_angle - left0_) / options_.gear_ratio;
  }
  double trueRightWheel() {
    return (rig_.emulator().motor(options_.right.id).true_angle - right0_) / options_.gear_ratio;
  }
  bool atRest() {
    const Snapshot s = core_->snapshot();
    return std::fabs(s.measured.v) < 1e-3 && std::fabs(s.measured.omega) < 1e-3 &&
           std::fabs(rig_.emulator().motor(options_.left.id).speed) < 1e-6 &&
           std::fabs(rig_.emulator().motor(options_.right.id).speed) < 1e-6;
  }

  test::WheelRig rig_;
  BaseDriverOptions options_;
  std::unique_ptr<BaseDriverCore> core_;
  double left0_ = 0.0, right0_ = 0.0;
};

TEST_F(BaseCore, StartsRunningAt100Hz) {
  startCore();
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  const Snapshot s = core_->snapshot();
  EXPECT_EQ(s.state, BaseState::kRunning);
  EXPECT_GE(s.cycle_rate, 95.0);
  EXPECT_TRUE(s.odometry_valid);
  EXPECT_TRUE(s.watchdog_fired);  // no command yet: the target is zero
  EXPECT_EQ(s.replies_missed, 0u);
  std::printf("[ figures  ] cycle rate %.0f Hz, bus load %.2f %%, round trip p99 %.3f ms\n", s.cycle_rate,
              100.0 * s.bus_load, 1e3 * s.round_trip_p99);
}

TEST_F(BaseCore, OdometryFollowsTheEncodersOverManyTurns) {
  startCore();
  // An arc at 0.8 m/s and 0.3 rad/s for 3 s: the outer motor turns ~45 times, 0.16 turn per cycle.
  drive(*core_, 0.8, 0.3, 3.0);
  drive(*core_, 0.0, 0.0, 0.0);
  ASSERT_TRUE(waitFor([&] { return atRest(); }, 3.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const Snapshot s = core_->snapshot();
  // The wheel angles are the true rotation within the encoder resolution (2 pi / 16384 / gear).
  EXPECT_NEAR(s.wheel_angle[kLeft], trueLeftWheel(), 1e-3);
  EXPECT_NEAR(s.wheel_angle[kRight], trueRightWheel(), 1e-3);
  EXPECT_GT(s.wheel_angle[kRight] * options_.gear_ratio / (2 * M_PI), 30.0);
  // The pose: the arc the wheel rotation describes (no slip here), path length and heading.
  const double dl = options_.wheel_radius * trueLeftWheel(), dr = options_.wheel_radius * trueRightWheel();
  EXPECT_NEAR(s.distance, 0.5 * (dl + dr), 1e-3);
  EXPECT_NEAR(s.pose.yaw, wrapAngle((dr - dl) / options_.wheel_separation), 1e-3);
  EXPECT_GT(s.pose_covariance(0, 0), 0.0);
  std::printf("[ figures  ] %.3f m, yaw %.3f rad; wheel angle error %.2e / %.2e rad\n", s.distance, s.pose.yaw,
              s.wheel_angle[kLeft] - trueLeftWheel(), s.wheel_angle[kRight] - trueRightWheel());
}

TEST_F(BaseCore, FrameLossDoesNotLoseTurns) {
  startCore();
  rig_.emulator().setFrameLossRate(0.10);
  drive(*core_, 1.0, 0.0, 2.5);  // full speed: 0.2 turn per cycle, several cycles without a reply
  rig_.emulator().setFrameLossRate(0.0);
  drive(*core_, 0.0, 0.0, 0.0);
  ASSERT_TRUE(waitFor([&] { return atRest(); }, 3.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const Snapshot s = core_->snapshot();
  EXPECT_GT(s.replies_missed, 10u);
  EXPECT_NEAR(s.wheel_angle[kLeft], trueLeftWheel(), 1e-3);
  EXPECT_NEAR(s.wheel_angle[kRight], trueRightWheel(), 1e-3);
  std::printf("[ figures  ] 10 %% frame loss: %lu replies missed, wheel angle error %.2e rad after %.1f turns\n",
              static_cast<unsigned long>(s.replies_missed), s.wheel_angle[kRight] - trueRightWheel(),
              s.wheel_angle[kRight] * options_.gear_ratio / (2 * M_PI));
}

TEST_F(BaseCore, AccelerationIsLimited) {
  startCore();
  std::string msg;
  const auto t0 = Clock::now();
  double worst_excess = 0.0, reached = -1.0;
  while (Clock::now() - t0 < std::chrono::milliseconds(1600)) {
    core_->setVelocity(1.0, 0.0, &msg);
    const Snapshot s = core_->snapshot();
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    // The commanded speed never runs ahead of the ramp (one cycle of slack for the sampling).
    worst_excess = std::max(worst_excess, s.commanded.v - options_.max_linear_acceleration * (t + 0.01));
    if (reached < 0.0 && s.measured.v > 0.99) reached = t;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_LE(worst_excess, 1e-9);
  EXPECT_GT(reached, 0.9);  // 1 m/s at 1 m/s^2
  EXPECT_LT(reached, 1.3);
  std::printf("[ figures  ] 0 -> 1 m/s in %.3f s (ramp 1.0 s)\n", reached);
}

TEST_F(BaseCore, WatchdogRampsToZero) {
  startCore();
  drive(*core_, 0.5, 0.0, 1.0);
  const auto last = Clock::now();
  std::string msg;
  ASSERT_GT(core_->snapshot().measured.v, 0.45);
  ASSERT_TRUE(waitFor([&] { return core_->snapshot().watchdog_fired; }, 1.0));
  const double fired = std::chrono::duration<double>(Clock::now() - last).count();
  ASSERT_TRUE(waitFor([&] { return atRest(); }, 2.0));
  const double stopped = std::chrono::duration<double>(Clock::now() - last).count();
  EXPECT_GE(fired, options_.cmd_timeout - 0.06);  // a cmd_vel every 50 ms before
  EXPECT_LE(fired, options_.cmd_timeout + 0.03);
  EXPECT_LE(stopped, options_.cmd_timeout + 0.5 / options_.max_linear_acceleration + 0.1);
  std::printf("[ figures  ] watchdog after %.3f s, wheels at rest %.3f s after the last command\n", fired, stopped);
}

TEST_F(BaseCore, NonFiniteCommandsAreRejectedAndExcessClamped) {
  startCore();
  std::string msg;
  EXPECT_EQ(core_->setVelocity(NAN, 0.0, &msg), CommandResult::kRejected);
  EXPECT_NE(msg.find("linear velocity nan"), std::string::npos) << msg;
  EXPECT_EQ(core_->setVelocity(0.1, INFINITY, &msg), CommandResult::kRejected);
  EXPECT_NE(msg.find("angular velocity inf"), std::string::npos) << msg;
  EXPECT_EQ(core_->setVelocity(0.2, 0.1, &msg), CommandResult::kAccepted);
  EXPECT_EQ(core_->setVelocity(5.0, 0.0, &msg), CommandResult::kClamped);
  EXPECT_NE(msg.find("linear velocity 5 m/s exceeds the limit 1 m/s"), std::string::npos) << msg;
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  const Snapshot s = core_->snapshot();
  EXPECT_DOUBLE_EQ(s.target.v, 1.0);
  EXPECT_EQ(s.commands_rejected, 2u);
  EXPECT_EQ(s.commands_clamped, 1u);
  EXPECT_EQ(s.state, BaseState::kRunning);
}

TEST_F(BaseCore, DeadMotorStopsAndLatchesUntilRecover) {
  startCore();
  drive(*core_, 0.3, 0.0, 0.8);
  auto& emu = rig_.emulator();
  const auto t0 = Clock::now();
  emu.setSilent(options_.right.id, true);
  std::thread keep_driving([&] { drive(*core_, 0.3, 0.0, 1.0); });  // commands keep coming: ignored
  ASSERT_TRUE(waitFor([&] { return core_->snapshot().state == BaseState::kFault; }, 0.5));
  const double detected = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_TRUE(waitFor([&] { return emu.motor(options_.left.id).mode == MotorMode::kStopped; }, 0.1));
  const double stopped = std::chrono::duration<double>(Clock::now() - t0).count();
  keep_driving.join();
  Snapshot s = core_->snapshot();
  EXPECT_NE(s.fault.find("motor 2 (right) does not answer"), std::string::npos) << s.fault;
  EXPECT_LT(std::fabs(emu.motor(options_.left.id).speed), 1e-6);  // the healthy wheel stopped and holds
  EXPECT_EQ(s.state, BaseState::kFault);
  std::string msg;
  EXPECT_FALSE(core_->recover(&msg));
  EXPECT_NE(msg.find("motor 2 (right) does not answer"), std::string::npos) << msg;
  emu.setSilent(options_.right.id, false);
  ASSERT_TRUE(core_->recover(&msg)) << msg;
  drive(*core_, 0.3, 0.0, 0.8);
  EXPECT_GT(core_->snapshot().measured.v, 0.25);
  std::printf("[ figures  ] dead motor: fault %.1f ms, the other motor stopped (0x81) %.1f ms after it fell silent\n",
              1e3 * detected, 1e3 * stopped);
}

TEST_F(BaseCore, OverTemperatureStopsAndRecoverWaitsForTheMotor) {
  startCore();
  drive(*core_, 0.3, 0.2, 0.6);
  auto& emu = rig_.emulator();
  emu.setOverTemperature(options_.left.id, true);
  ASSERT_TRUE(waitFor([&] { return core_->snapshot().state == BaseState::kFault; }, 0.5));
  Snapshot s = core_->snapshot();
  EXPECT_NE(s.fault.find("motor 1 (left)"), std::string::npos) << s.fault;
  EXPECT_TRUE(s.fault.find("over-temperature") != std::string::npos || s.fault.find("too hot") != std::string::npos)
      << s.fault;
  ASSERT_TRUE(waitFor([&] { return atRest(); }, 2.0));
  std::string msg;
  EXPECT_FALSE(core_->recover(&msg));  // the firmware keeps the flag while it is hot
  EXPECT_NE(msg.find("motor 1 (left)"), std::string::npos) << msg;
  emu.setOverTemperature(options_.left.id, false);
  ASSERT_TRUE(core_->recover(&msg)) << msg;
  drive(*core_, 0.3, 0.0, 0.8);
  EXPECT_GT(core_->snapshot().measured.v, 0.25);
}

TEST_F(BaseCore, StopLatchesUntilRecover) {
  startCore();
  drive(*core_, 0.4, 0.0, 0.6);
  std::string msg;
  ASSERT_TRUE(core_->stopMotion(&msg)) << msg;
  drive(*core_, 0.4, 0.0, 0.6);  // ignored while stopped
  EXPECT_TRUE(atRest());
  EXPECT_EQ(core_->snapshot().state, BaseState::kStopped);
  ASSERT_TRUE(core_->recover(&msg)) << msg;
  drive(*core_, 0.4, 0.0, 0.8);
  EXPECT_GT(core_->snapshot().measured.v, 0.35);
}

TEST(BaseCoreStartup, WaitsForAMissingMotorAndNamesIt) {
  test::WheelRig rig("startup");
  rig.emulator().setSilent(2, true);
  BaseDriverCore core(shippedOptions(rig.uri()), snake_can::openCanBus(rig.uri()));
  core.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::string msg;
  EXPECT_EQ(core.setVelocity(0.5, 0.0, &msg), CommandResult::kAccepted);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  Snapshot s = core.snapshot();
  EXPECT_EQ(s.state, BaseState::kStarting);
  EXPECT_NE(s.fault.find("motor 2 (right) does not answer"), std::string::npos) << s.fault;
  EXPECT_LT(std::fabs(rig.emulator().motor(1).speed), 1e-9);  // nothing moves before both motors answer
  rig.emulator().setSilent(2, false);
  ASSERT_TRUE(waitFor([&] { return core.snapshot().state == BaseState::kRunning; }, 1.0)) << core.snapshot().fault;
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
