// BaseDriverCore against an in-process simulated bus and the two emulated wheel drives: start-up, odometry from
// the encoders (multi-turn, with frame loss), acceleration limits, the watchdog, and latched motor faults.
//
// Every outcome is decided by state: the emulators' true shaft angles and speeds, and the driver's own snapshots of
// every cycle (recorded by the cycle callback), counted in cycles. Waits wait for a state (with a generous
// timeout that only bounds a hang); no sleep decides a result.
#include <gtest/gtest.h>
#include <snake_base_driver/driver_core.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

#include "base_rig.h"

namespace {

using namespace snake_base_driver;
using snake_common::FaultCode;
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

// Every snapshot the core produces, from its cycle callback. Declare it before the core it records (the core, and
// its control thread, must stop first).
class Recorder {
 public:
  Recorder() { history_.reserve(20000); }
  void attach(BaseDriverCore& core) {
    core.setCycleCallback([this](const Snapshot& s) {
      std::lock_guard<snake_common::PriorityInheritanceMutex> l(mutex_);
      if (history_.size() < history_.capacity()) history_.push_back(s);
    });
  }
  /** Snapshots of cycles after @p cycle. */
  std::vector<Snapshot> after(uint64_t cycle) const {
    std::lock_guard<snake_common::PriorityInheritanceMutex> l(mutex_);
    std::vector<Snapshot> out;
    for (const auto& s : history_)
      if (s.cycle > cycle) out.push_back(s);
    return out;
  }
  uint64_t lastCycle() const {
    std::lock_guard<snake_common::PriorityInheritanceMutex> l(mutex_);
    return history_.empty() ? 0 : history_.back().cycle;
  }
  /** Waits until @p n more cycles have run. */
  bool waitCycles(uint64_t n, double timeout_s = 5.0) const {
    const uint64_t until = lastCycle() + n;
    return waitFor([&] { return lastCycle() >= until; }, timeout_s);
  }

 private:
  mutable snake_common::PriorityInheritanceMutex mutex_;
  std::vector<Snapshot> history_;
};

class BaseCore : public ::testing::Test {
 protected:
  explicit BaseCore(const std::string& name = "core")
      : rig_(name + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name()),
        options_(shippedOptions(rig_.uri())) {}
  void startCore() {
    core_ = std::make_unique<BaseDriverCore>(options_, snake_can::openCanBus(rig_.uri()));
    recorder_.attach(*core_);
    core_->start();
    ASSERT_TRUE(waitFor([&] { return core_->snapshot().state == BaseState::kRunning; }, 5.0))
        << core_->snapshot().fault.describe();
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
  double motorTurns(int id) { return std::fabs(rig_.emulator().motor(id).true_angle) / (2 * M_PI); }
  // The true motors stand still and the driver has read them standing.
  bool atRest() {
    const Snapshot s = core_->snapshot();
    return std::fabs(s.measured.v) < 1e-3 && std::fabs(s.measured.omega) < 1e-3 &&
           std::fabs(rig_.emulator().motor(options_.left.id).speed) < 1e-6 &&
           std::fabs(rig_.emulator().motor(options_.right.id).speed) < 1e-6;
  }
  // Commands (v, omega) every 20 ms (a cmd_vel stream) until done() or the timeout.
  bool driveUntil(double v, double omega, const std::function<bool()>& done, double timeout_s = 10.0) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end && !done()) {
      core_->setVelocity(v, omega);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return done();
  }
  // Stops commanding, waits until the true motors stand and the driver has read them standing for two cycles.
  void settle() {
    core_->setVelocity(0.0, 0.0);
    ASSERT_TRUE(waitFor([&] { return atRest(); }, 5.0));
    ASSERT_TRUE(recorder_.waitCycles(2));
  }

  test::WheelRig rig_;
  BaseDriverOptions options_;
  Recorder recorder_;
  std::unique_ptr<BaseDriverCore> core_;
  double left0_ = 0.0, right0_ = 0.0;
};

TEST_F(BaseCore, StartsRunningAtTheCycleRate) {
  startCore();
  const uint64_t c0 = recorder_.lastCycle();
  ASSERT_TRUE(recorder_.waitCycles(200));
  const auto h = recorder_.after(c0);
  ASSERT_GE(h.size(), 200u);
  // Absolute deadlines: the mean period over 200 cycles is the configured one unless the loop overran.
  const double mean_period = std::chrono::duration<double>(h.back().time - h.front().time).count() / (h.size() - 1);
  const auto loop = core_->loopStatistics();
  const Snapshot s = h.back();
  EXPECT_EQ(s.state, BaseState::kRunning);
  EXPECT_TRUE(s.odometry_valid);
  EXPECT_TRUE(s.watchdog_fired);  // no command yet: the target is zero
  EXPECT_EQ(s.fault.code, FaultCode::kNone);
  EXPECT_NEAR(mean_period, 1.0 / options_.cycle_rate, 0.02 / options_.cycle_rate) << loop.period.toString();
  EXPECT_EQ(loop.overruns, 0u) << loop.busy.toString();
  std::printf(
      "[ figures  ] mean period %.3f ms over %zu cycles (real-time %d), bus load %.2f %%, round trip p99 "
      "%.3f ms; period %s; busy %s; round trip %s; replies missed %lu\n",
      1e3 * mean_period, h.size(), loop.realtime, 100.0 * s.bus_load, 1e3 * s.round_trip_p99,
      loop.period.toString().c_str(), loop.busy.toString().c_str(), s.round_trip.toString().c_str(),
      static_cast<unsigned long>(s.replies_missed));
}

TEST_F(BaseCore, OdometryFollowsTheEncodersOverManyTurns) {
  startCore();
  // An arc at 0.8 m/s and 0.3 rad/s until the outer (right) motor has turned 40 times: 0.16 turn per cycle.
  ASSERT_TRUE(driveUntil(0.8, 0.3, [&] { return motorTurns(options_.right.id) > 40.0; }));
  settle();
  const Snapshot s = core_->snapshot();
  // The wheel angles are the true rotation within the encoder resolution (2 pi / 16384 / gear).
  EXPECT_NEAR(s.wheel_angle[kLeft], trueLeftWheel(), 1e-3);
  EXPECT_NEAR(s.wheel_angle[kRight], trueRightWheel(), 1e-3);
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
  // Full speed: 0.2 turn per cycle, several cycles without a reply.
  ASSERT_TRUE(driveUntil(1.0, 0.0, [&] { return motorTurns(options_.right.id) > 45.0; }));
  rig_.emulator().setFrameLossRate(0.0);
  settle();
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
  const uint64_t c0 = recorder_.lastCycle();
  ASSERT_TRUE(driveUntil(
      1.0, 0.0, [&] { return core_->snapshot().measured.v > 0.99; }, 5.0));
  const auto h = recorder_.after(c0);
  const double step = options_.max_linear_acceleration / options_.cycle_rate;
  // Cycle by cycle, the command never rises by more than one step of the acceleration limit.
  double worst = 0.0;
  for (size_t k = 1; k < h.size(); ++k) worst = std::max(worst, h[k].commanded.v - h[k - 1].commanded.v);
  EXPECT_LE(worst, step + 1e-12);
  // 0 -> 1 m/s takes 1 / step cycles (one more where rounding leaves a sliver).
  size_t first = h.size(), full = h.size();
  for (size_t k = 0; k < h.size(); ++k) {
    if (first == h.size() && h[k].commanded.v > 0.0) first = k;
    if (full == h.size() && h[k].commanded.v >= 1.0 - 1e-12) full = k;
  }
  ASSERT_LT(full, h.size());
  const double cycles = static_cast<double>(full - first + 1);
  EXPECT_GE(cycles, std::round(1.0 / step));
  EXPECT_LE(cycles, std::round(1.0 / step) + 1);
  // The motors follow the ramp (their own limit, 1.48 m/s^2 at the rim, is higher): the measured speed reaches
  // 0.99 m/s within a few cycles of the command reaching 1 m/s.
  size_t reached = h.size();
  for (size_t k = 0; k < h.size(); ++k)
    if (h[k].measured.v > 0.99) {
      reached = k;
      break;
    }
  ASSERT_LT(reached, h.size());
  EXPECT_LE(static_cast<double>(reached) - static_cast<double>(full), 5.0);
  std::printf(
      "[ figures  ] 0 -> 1 m/s commanded in %.0f cycles (%.3f s), measured 0.99 m/s %.3f s after the first "
      "step\n",
      cycles, std::chrono::duration<double>(h[full].time - h[first].time).count(),
      std::chrono::duration<double>(h[reached].time - h[first].time).count());
}

TEST_F(BaseCore, WatchdogRampsToZero) {
  startCore();
  ASSERT_TRUE(driveUntil(0.5, 0.0, [&] { return core_->snapshot().measured.v > 0.49; }));
  const uint64_t c0 = recorder_.lastCycle();
  const auto last = Clock::now();
  core_->setVelocity(0.5, 0.0);  // the last command
  ASSERT_TRUE(waitFor([&] { return atRest(); }, 5.0));
  const double rest = std::chrono::duration<double>(Clock::now() - last).count();
  const auto h = recorder_.after(c0);
  // The watchdog fires in the first cycle whose command age exceeds cmd_timeout, not before, not later.
  size_t fired = h.size();
  for (size_t k = 0; k < h.size(); ++k) {
    EXPECT_EQ(h[k].watchdog_fired, h[k].command_age > options_.cmd_timeout) << "cycle " << h[k].cycle;
    if (fired == h.size() && h[k].watchdog_fired) fired = k;
  }
  ASSERT_LT(fired, h.size());
  for (size_t k = 0; k < fired; ++k) EXPECT_DOUBLE_EQ(h[k].commanded.v, 0.5);  // no early stop
  // Then a ramp, one step per cycle, not a jolt: 0.5 m/s / (a / rate) cycles to zero.
  const double step = options_.max_linear_acceleration / options_.cycle_rate;
  size_t zero = h.size();
  for (size_t k = fired; k < h.size(); ++k) {
    EXPECT_EQ(h[k].target.v, 0.0);
    const double before = k == 0 ? 0.5 : h[k - 1].commanded.v;
    EXPECT_NEAR(before - h[k].commanded.v, std::min(step, before), 1e-9) << "cycle " << h[k].cycle;
    if (h[k].commanded.v == 0.0) {
      zero = k;
      break;
    }
  }
  ASSERT_LT(zero, h.size());
  EXPECT_NEAR(static_cast<double>(zero - fired + 1), std::ceil(0.5 / step - 1e-9), 1.0);
  std::printf(
      "[ figures  ] watchdog at command age %.3f s (cmd_timeout %.2f s), ramp %zu cycles, true wheels at "
      "rest %.3f s after the last command\n",
      h[fired].command_age, options_.cmd_timeout, zero - fired + 1, rest);
}

TEST_F(BaseCore, NonFiniteCommandsAreRejectedAndExcessClamped) {
  startCore();
  CommandOutcome r = core_->setVelocity(NAN, 0.0);
  EXPECT_EQ(r.result, CommandResult::kRejected);
  EXPECT_EQ(r.status.code(), FaultCode::kInvalidArgument);
  EXPECT_EQ(r.status.fault().subject, "linear velocity");
  EXPECT_NE(r.status.message().find("nan"), std::string::npos) << r.status.message();
  r = core_->setVelocity(0.1, INFINITY);
  EXPECT_EQ(r.result, CommandResult::kRejected);
  EXPECT_EQ(r.status.fault().subject, "angular velocity");
  EXPECT_NE(r.status.message().find("inf"), std::string::npos) << r.status.message();
  r = core_->setVelocity(0.2, 0.1);
  EXPECT_EQ(r.result, CommandResult::kAccepted);
  EXPECT_TRUE(r.status.isOk());
  r = core_->setVelocity(5.0, 0.0);
  EXPECT_EQ(r.result, CommandResult::kClamped);
  EXPECT_EQ(r.status.code(), FaultCode::kOutOfRange);
  EXPECT_NE(r.status.message().find("linear velocity: 5 m/s exceeds the limit 1 m/s"), std::string::npos)
      << r.status.message();
  ASSERT_TRUE(recorder_.waitCycles(2));  // a cycle that started after the commands
  const Snapshot s = core_->snapshot();
  EXPECT_DOUBLE_EQ(s.target.v, 1.0);
  EXPECT_EQ(s.commands_rejected, 2u);
  EXPECT_EQ(s.commands_clamped, 1u);
  EXPECT_EQ(s.state, BaseState::kRunning);
}

TEST_F(BaseCore, DeadMotorStopsAndLatchesUntilRecover) {
  startCore();
  ASSERT_TRUE(driveUntil(0.3, 0.0, [&] { return core_->snapshot().measured.v > 0.29; }));
  auto& emu = rig_.emulator();
  const uint64_t c0 = recorder_.lastCycle();
  const auto t0 = Clock::now();
  emu.setSilent(options_.right.id, true);
  std::atomic<bool> keep{true};
  std::thread keep_driving([&] { driveUntil(0.3, 0.0, [&] { return !keep; }); });  // commands keep coming: ignored
  ASSERT_TRUE(waitFor([&] { return core_->snapshot().state == BaseState::kFault; }, 2.0));
  ASSERT_TRUE(waitFor([&] { return emu.motor(options_.left.id).mode == MotorMode::kStopped; }, 2.0));
  const auto stopped_at = Clock::now();
  ASSERT_TRUE(waitFor([&] { return std::fabs(emu.motor(options_.left.id).speed) < 1e-6; }, 2.0));
  ASSERT_TRUE(recorder_.waitCycles(20));  // the commands keep coming for 20 cycles: the wheels stay stopped
  EXPECT_LT(std::fabs(emu.motor(options_.left.id).speed), 1e-6);
  keep = false;
  keep_driving.join();
  // Counted in cycles: the fault comes with the max_missed_cycles-th cycle without a reply (the cycle under way
  // when the motor fell silent may still have had its reply).
  const auto h = recorder_.after(c0);
  size_t fault = h.size();
  for (size_t k = 0; k < h.size(); ++k)
    if (h[k].state == BaseState::kFault) {
      fault = k;
      break;
    }
  ASSERT_LT(fault, h.size());
  EXPECT_LE(fault + 1, static_cast<size_t>(options_.max_missed_cycles) + 1);
  EXPECT_EQ(h[fault].motors[kRight].missed_cycles, options_.max_missed_cycles);
  Snapshot s = core_->snapshot();
  EXPECT_EQ(s.fault.code, FaultCode::kNoReply);
  EXPECT_EQ(s.fault.motor_id, options_.right.id);
  EXPECT_EQ(s.fault.subject, "motor 2 (right)");
  EXPECT_NE(s.fault.message.find("does not answer"), std::string::npos) << s.fault.message;
  EXPECT_EQ(s.motors[kRight].fault.code, FaultCode::kNoReply);
  EXPECT_EQ(s.motors[kLeft].fault.code, FaultCode::kNone);
  EXPECT_EQ(s.state, BaseState::kFault);
  snake_common::Status st = core_->recover();
  EXPECT_EQ(st.code(), FaultCode::kNoReply);
  EXPECT_EQ(st.fault().motor_id, options_.right.id);
  emu.setSilent(options_.right.id, false);
  st = core_->recover();
  ASSERT_TRUE(st.isOk()) << st.message();
  EXPECT_TRUE(driveUntil(
      0.3, 0.0, [&] { return core_->snapshot().measured.v > 0.25; }, 5.0));
  std::printf(
      "[ figures  ] dead motor: fault after %zu cycles (%.1f ms), the other motor stopped (0x81) %.1f ms "
      "after it fell silent\n",
      fault + 1, 1e3 * std::chrono::duration<double>(h[fault].time - t0).count(),
      1e3 * std::chrono::duration<double>(stopped_at - t0).count());
}

TEST_F(BaseCore, OverTemperatureStopsAndRecoverWaitsForTheMotor) {
  startCore();
  ASSERT_TRUE(driveUntil(0.3, 0.2, [&] { return core_->snapshot().measured.v > 0.29; }));
  auto& emu = rig_.emulator();
  emu.setOverTemperature(options_.left.id, true);
  ASSERT_TRUE(waitFor([&] { return core_->snapshot().state == BaseState::kFault; }, 2.0));
  Snapshot s = core_->snapshot();
  EXPECT_EQ(s.fault.code, FaultCode::kDevice);
  EXPECT_EQ(s.fault.motor_id, options_.left.id);
  EXPECT_EQ(s.fault.subject, "motor 1 (left)");
  EXPECT_TRUE(s.fault.message.find("over-temperature") != std::string::npos ||
              s.fault.message.find("too hot") != std::string::npos)
      << s.fault.message;
  ASSERT_TRUE(waitFor([&] { return atRest(); }, 5.0));
  snake_common::Status st = core_->recover();  // the firmware keeps the flag while it is hot
  EXPECT_EQ(st.code(), FaultCode::kDevice) << st.message();
  EXPECT_EQ(st.fault().motor_id, options_.left.id);
  emu.setOverTemperature(options_.left.id, false);
  st = core_->recover();
  ASSERT_TRUE(st.isOk()) << st.message();
  EXPECT_TRUE(driveUntil(
      0.3, 0.0, [&] { return core_->snapshot().measured.v > 0.25; }, 5.0));
}

TEST_F(BaseCore, StopLatchesUntilRecover) {
  startCore();
  ASSERT_TRUE(driveUntil(0.4, 0.0, [&] { return core_->snapshot().measured.v > 0.39; }));
  const snake_common::Status st = core_->stopMotion();
  ASSERT_TRUE(st.isOk()) << st.message();
  EXPECT_EQ(core_->snapshot().state, BaseState::kStopped);
  EXPECT_EQ(core_->snapshot().fault.code, FaultCode::kNotReady);
  ASSERT_TRUE(waitFor([&] { return atRest(); }, 5.0));
  // Commands for 30 cycles are ignored while stopped.
  const uint64_t c0 = recorder_.lastCycle();
  ASSERT_TRUE(driveUntil(0.4, 0.0, [&] { return recorder_.lastCycle() >= c0 + 30; }));
  EXPECT_TRUE(atRest());
  EXPECT_EQ(core_->snapshot().state, BaseState::kStopped);
  for (const auto& s : recorder_.after(c0)) EXPECT_EQ(s.commanded.v, 0.0);
  const snake_common::Status rec = core_->recover();
  ASSERT_TRUE(rec.isOk()) << rec.message();
  EXPECT_TRUE(driveUntil(
      0.4, 0.0, [&] { return core_->snapshot().measured.v > 0.35; }, 5.0));
}

TEST(BaseCoreStartup, WaitsForAMissingMotorAndNamesIt) {
  test::WheelRig rig("startup");
  rig.emulator().setSilent(2, true);
  Recorder recorder;
  BaseDriverCore core(shippedOptions(rig.uri()), snake_can::openCanBus(rig.uri()));
  recorder.attach(core);
  core.start();
  ASSERT_TRUE(recorder.waitCycles(30));
  EXPECT_EQ(core.setVelocity(0.5, 0.0).result, CommandResult::kAccepted);
  ASSERT_TRUE(recorder.waitCycles(20));
  Snapshot s = core.snapshot();
  EXPECT_EQ(s.state, BaseState::kStarting);
  EXPECT_EQ(s.fault.code, FaultCode::kNoReply);
  EXPECT_EQ(s.fault.motor_id, 2);
  EXPECT_NE(s.fault.describe().find("motor 2 (right): does not answer"), std::string::npos) << s.fault.describe();
  EXPECT_LT(std::fabs(rig.emulator().motor(1).speed), 1e-9);  // nothing moves before both motors answer
  rig.emulator().setSilent(2, false);
  ASSERT_TRUE(waitFor([&] { return core.snapshot().state == BaseState::kRunning; }, 2.0))
      << core.snapshot().fault.describe();
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
