// DriverCore against the simulated bus and the RMD-L emulators: start-up check, trajectory following, frame loss,
// and the safety reactions (dead motor, over-temperature, silenced command stream, bus-off) timed from the fault.
#include <gtest/gtest.h>
#include <snake_arm_driver/driver_core.h>
#include <snake_kinematics/arm_model.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <thread>

#include "driver_rig.h"

namespace snake_arm_driver {
namespace {

using test::Clock;
using test::SimRig;
constexpr double kDeg = M_PI / 180.0;

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

class DriverCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig_ = std::make_unique<SimRig>(::testing::UnitTest::GetInstance()->current_test_info()->name());
    model_ = snake_kinematics::loadArmModel(SNAKE_ARM_YAML);
    options_ = loadDriverOptions(SNAKE_DRIVER_YAML);
    options_.bus_uri = rig_->uri();
    options_.home_file.clear();
  }
  void TearDown() override {
    if (core_) core_->stop();
    core_.reset();
    rig_.reset();
  }
  void startCore() {
    core_ = std::make_unique<DriverCore>(options_, model_,
                                         std::make_unique<CableTransmission>(model_, options_.feed_metres_per_rad),
                                         snake_can::openCanBus(options_.bus_uri));
    core_->setHomeAtFirstInit(home_at_init_);  // as sim.launch: the emulated arm starts at its true zero
    core_->start();
  }
  bool waitFor(DriverState s, double timeout) {
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
    while (Clock::now() < end) {
      if (core_->snapshot().state == s) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }
  void enable() {
    startCore();
    std::string msg;
    ASSERT_TRUE(core_->init(&msg)) << msg;
    ASSERT_TRUE(waitFor(DriverState::kEnabled, 2.0))
        << toString(core_->snapshot().state) << ": " << core_->snapshot().fault;
    EXPECT_EQ(core_->snapshot().brake_holding_mask, 0u);
  }
  // A 10 s trajectory on five joints and the feed, within the motors' 50 deg/s.
  std::vector<RawPoint> tenSecondMove(std::vector<std::string>* names) {
    *names = {"feed_joint", "snake_joint_2", "snake_joint_5", "snake_joint_9", "snake_joint_12", "snake_joint_15"};
    std::vector<RawPoint> pts(3);
    pts[0].time_from_start = 4.0;
    pts[0].positions = {0.004, 1.5 * kDeg, -2.0 * kDeg, 2.0 * kDeg, -2.5 * kDeg, 3.0 * kDeg};
    pts[1].time_from_start = 7.0;
    pts[1].positions = {0.006, 2.5 * kDeg, -1.0 * kDeg, 3.0 * kDeg, -1.0 * kDeg, 4.0 * kDeg};
    pts[2].time_from_start = 10.0;
    pts[2].positions = {0.008, 3.0 * kDeg, 0.5 * kDeg, 3.5 * kDeg, 1.0 * kDeg, 5.0 * kDeg};
    return pts;
  }
  // Runs the move; returns the largest joint error from the path (rad) seen while it ran.
  double runMove(TrajectoryStatus* final_status) {
    std::vector<std::string> names;
    const auto pts = tenSecondMove(&names);
    TrajectoryStatus st;
    const uint64_t id = core_->startTrajectory(names, pts, Tolerances(), &st);
    EXPECT_NE(id, 0u) << st.message;
    double worst = 0.0;
    while (true) {
      st = core_->trajectoryStatus(id);
      if (st.outcome != TrajectoryOutcome::kRunning) break;
      for (int j = 1; j < kDof; ++j) worst = std::max(worst, std::fabs(st.desired[j] - st.actual[j]));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    *final_status = st;
    return worst;
  }

  // The true joint angles from the emulated shafts (ground truth) relative to @p start, their angles at power-up.
  DofVector trueJoints(const MotorVector& start) {
    MotorVector m;
    for (int i = 0; i < kMotors; ++i) m[i] = rig_->emulator().motor(options_.motorId(i)).true_angle - start[i];
    true_seed_ = CableTransmission(model_, options_.feed_metres_per_rad).toJoints(m, true_seed_);
    return true_seed_;
  }
  MotorVector trueMotorAngles() {
    MotorVector m;
    for (int i = 0; i < kMotors; ++i) m[i] = rig_->emulator().motor(options_.motorId(i)).true_angle;
    return m;
  }
  // Moves one joint to @p q in @p duration s; returns the trajectory id (0 = refused, with *why).
  uint64_t moveJoint(const std::string& joint, double q, double duration, std::string* why) {
    std::vector<RawPoint> pts(1);
    pts[0].time_from_start = duration;
    pts[0].positions = {q};
    TrajectoryStatus st;
    const uint64_t id = core_->startTrajectory({joint}, pts, Tolerances(), &st);
    *why = st.message;
    if (id == 0) return 0;
    while (core_->trajectoryStatus(id).outcome == TrajectoryOutcome::kRunning)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_EQ(core_->trajectoryStatus(id).outcome, TrajectoryOutcome::kSucceeded)
        << core_->trajectoryStatus(id).message;
    return id;
  }
  // A dead motor (fault), the motor back, recover.
  void faultAndRecover() {
    rig_->emulator().setSilent(5, true);
    ASSERT_TRUE(waitFor(DriverState::kFault, 2.0));
    rig_->emulator().setSilent(5, false);
    std::string msg;
    ASSERT_TRUE(core_->recover(&msg)) << msg;
    ASSERT_TRUE(waitFor(DriverState::kEnabled, 2.0));
  }

  std::unique_ptr<SimRig> rig_;
  bool home_at_init_ = true;
  DofVector true_seed_ = DofVector::Zero();
  snake_kinematics::ArmModel model_;
  DriverOptions options_;
  std::unique_ptr<DriverCore> core_;
};

TEST_F(DriverCoreTest, StartupCheckNamesTheMotorThatDoesNotAnswer) {
  rig_->emulator().setSilent(7, true);
  startCore();
  std::string msg;
  EXPECT_FALSE(core_->init(&msg));
  EXPECT_NE(msg.find("motor 7 (cable_3_1) does not answer"), std::string::npos) << msg;
  EXPECT_NE(core_->snapshot().state, DriverState::kEnabled);
  rig_->emulator().setSilent(7, false);
  EXPECT_TRUE(core_->init(&msg)) << msg;
}

TEST_F(DriverCoreTest, StartupCheckRefusesAMotorInError) {
  rig_->emulator().setEncoderError(19, true);
  startCore();
  std::string msg;
  EXPECT_FALSE(core_->init(&msg));
  EXPECT_NE(msg.find("motor 19"), std::string::npos) << msg;
}

TEST_F(DriverCoreTest, BrakesReleaseOnlyAfterTheMotorsHold) {
  startCore();
  std::string msg;
  bool ok = false;
  std::thread enabling([&] { ok = core_->init(&msg); });
  // Watch the emulated hardware: when every motor is holding position, and when the brakes have all released.
  Clock::time_point holding{}, released{};
  const auto end = Clock::now() + std::chrono::seconds(3);
  while (Clock::now() < end && released == Clock::time_point{}) {
    bool all_hold = true;
    for (int id = 1; id <= 25; ++id)
      all_hold = all_hold && rig_->emulator().motor(id).mode == snake_sim::can::MotorMode::kPosition;
    const uint32_t brakes = rig_->emulator().brakesHolding();
    if (all_hold && holding == Clock::time_point{}) holding = Clock::now();
    if (brakes != snake_can::brake::kAllBrakes) {
      EXPECT_NE(holding, Clock::time_point{}) << "a brake released before every motor held";
    }
    if (brakes == 0) released = Clock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  enabling.join();
  ASSERT_TRUE(ok) << msg;
  ASSERT_NE(released, Clock::time_point{});
  std::printf("[ figures  ] motors holding -> brakes released after %.1f ms\n", ms(released - holding));
  EXPECT_GE(ms(released - holding), 1e3 * options_.brake_release_delay - 10.0);
  EXPECT_EQ(core_->snapshot().state, DriverState::kEnabled);
  // Halting: the brakes engage before the motors are switched off.
  ASSERT_TRUE(core_->halt(&msg)) << msg;
  Clock::time_point engaged{}, off{};
  const auto end2 = Clock::now() + std::chrono::seconds(2);
  while (Clock::now() < end2 && off == Clock::time_point{}) {
    if (engaged == Clock::time_point{} && rig_->emulator().brakesHolding() == snake_can::brake::kAllBrakes)
      engaged = Clock::now();
    if (rig_->emulator().motor(13).mode == snake_sim::can::MotorMode::kOff) off = Clock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_NE(engaged, Clock::time_point{});
  ASSERT_NE(off, Clock::time_point{});
  std::printf("[ figures  ] brakes engaged -> motors off after %.1f ms\n", ms(off - engaged));
  EXPECT_GE(ms(off - engaged), 1e3 * options_.brake_engage_lead - 30.0);
}

TEST_F(DriverCoreTest, FollowsATenSecondTrajectoryWithinHalfADegree) {
  enable();
  TrajectoryStatus st;
  const double worst = runMove(&st);
  EXPECT_EQ(st.outcome, TrajectoryOutcome::kSucceeded) << st.message;
  std::printf("[ figures  ] largest joint error on the path: %.4f deg\n", worst / kDeg);
  EXPECT_LT(worst, 0.5 * kDeg);
  const Snapshot s = core_->snapshot();
  EXPECT_NEAR(s.joints[2], 3.0 * kDeg, 0.5 * kDeg);
  EXPECT_NEAR(s.joints[15], 5.0 * kDeg, 0.5 * kDeg);
  EXPECT_NEAR(s.joints[0], 0.008, 0.0005);
  EXPECT_GE(s.cycle_rate, 95.0);
  std::printf("[ figures  ] cycle %.1f Hz, bus load %.1f %%, round trip p99 %.3f ms\n", s.cycle_rate, 100 * s.bus_load,
              1e3 * s.round_trip_p99);
}

TEST_F(DriverCoreTest, CompletesWithFivePercentFrameLoss) {
  enable();
  rig_->emulator().setFrameLossRate(0.05);
  TrajectoryStatus st;
  const double worst = runMove(&st);
  EXPECT_EQ(st.outcome, TrajectoryOutcome::kSucceeded) << st.message;
  EXPECT_EQ(core_->snapshot().state, DriverState::kEnabled) << core_->snapshot().fault;
  EXPECT_LT(worst, 0.5 * kDeg);
  std::printf("[ figures  ] 5 %% loss: largest path error %.4f deg, replies missed %llu\n", worst / kDeg,
              static_cast<unsigned long long>(core_->snapshot().replies_missed));
}

TEST_F(DriverCoreTest, RefusesMotionWithBrakesEngagedAndLargeStreamSteps) {
  enable();
  std::string msg;
  EXPECT_FALSE(core_->streamCommand({"snake_joint_1"}, {10.0 * kDeg}, &msg));
  EXPECT_NE(msg.find("step too large"), std::string::npos) << msg;
  ASSERT_TRUE(core_->setBrakes(true, {}, &msg)) << msg;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::vector<RawPoint> pts(1);
  pts[0].time_from_start = 3.0;
  pts[0].positions = {0.5 * kDeg};
  TrajectoryStatus st;
  EXPECT_EQ(core_->startTrajectory({"snake_joint_1"}, pts, Tolerances(), &st), 0u);
  EXPECT_NE(st.message.find("brakes engaged"), std::string::npos) << st.message;
  ASSERT_TRUE(core_->setBrakes(false, {}, &msg)) << msg;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_NE(core_->startTrajectory({"snake_joint_1"}, pts, Tolerances(), &st), 0u) << st.message;
}

TEST_F(DriverCoreTest, BrakeSupplyFaultIsAFault) {
  enable();
  rig_->emulator().setBrakeSupplyFault(true);
  ASSERT_TRUE(waitFor(DriverState::kFault, 1.0));
  EXPECT_NE(core_->snapshot().fault.find("brake"), std::string::npos) << core_->snapshot().fault;
}

TEST_F(DriverCoreTest, RefusesATrajectoryTooFastForTheMotors) {
  enable();
  std::vector<RawPoint> pts(1);
  pts[0].time_from_start = 1.0;
  pts[0].positions = {20.0 * kDeg};
  TrajectoryStatus st;
  EXPECT_EQ(core_->startTrajectory({"snake_joint_1"}, pts, Tolerances(), &st), 0u);
  EXPECT_EQ(st.outcome, TrajectoryOutcome::kInvalidGoal);
  EXPECT_NE(st.message.find("too fast"), std::string::npos) << st.message;
}

// A trajectory shorter than one control cycle is checked too (it used to skip the speed check below 5 ms).
TEST_F(DriverCoreTest, RefusesAMoveShorterThanACycleThatIsTooFast) {
  enable();
  std::vector<RawPoint> pts(1);
  pts[0].time_from_start = 0.001;
  pts[0].positions = {0.3};
  TrajectoryStatus st;
  EXPECT_EQ(core_->startTrajectory({"snake_joint_16"}, pts, Tolerances(), &st), 0u);
  EXPECT_EQ(st.outcome, TrajectoryOutcome::kInvalidGoal);
  EXPECT_NE(st.message.find("too fast"), std::string::npos) << st.message;
  pts[0].positions = {0.2};
  EXPECT_EQ(core_->startTrajectory({"feed_joint"}, pts, Tolerances(), &st), 0u);
  EXPECT_NE(st.message.find("too fast"), std::string::npos) << st.message;
  EXPECT_NE(st.message.find("feed"), std::string::npos) << st.message;
}

// The three safety reactions of the issue, each timed from the moment the fault is injected.
TEST_F(DriverCoreTest, DeadMotorHaltsAndBrakesWithin50ms) {
  enable();
  std::vector<std::string> names;
  TrajectoryStatus st;
  const uint64_t id = core_->startTrajectory(names, tenSecondMove(&names), Tolerances(), &st);
  ASSERT_NE(id, 0u) << st.message;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  rig_->armBrakeWatch();
  const auto fault = Clock::now();
  rig_->emulator().setSilent(12, true);
  ASSERT_TRUE(waitFor(DriverState::kFault, 1.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto braked = rig_->brakeEngagedAt();
  ASSERT_NE(braked, Clock::time_point{}) << "no engage-all brake command seen on the bus";
  std::printf("[ figures  ] dead motor -> brakes engaged command on the bus after %.1f ms\n", ms(braked - fault));
  EXPECT_LE(ms(braked - fault), 50.0);
  EXPECT_EQ(rig_->emulator().brakesHolding(), snake_can::brake::kAllBrakes);
  EXPECT_NE(core_->snapshot().fault.find("motor 12"), std::string::npos) << core_->snapshot().fault;
  EXPECT_EQ(core_->trajectoryStatus(id).outcome, TrajectoryOutcome::kAborted);
  // Motion is refused until recover ...
  EXPECT_EQ(core_->startTrajectory(names, tenSecondMove(&names), Tolerances(), &st), 0u);
  std::string msg;
  EXPECT_FALSE(core_->recover(&msg)) << "recovered with a dead motor";
  rig_->emulator().setSilent(12, false);
  ASSERT_TRUE(core_->recover(&msg)) << msg;
  ASSERT_TRUE(waitFor(DriverState::kEnabled, 2.0));
  // ... and works again after it.
  std::vector<RawPoint> back(1);
  back[0].time_from_start = 3.0;
  back[0].positions = {0.0};
  EXPECT_NE(core_->startTrajectory({"snake_joint_2"}, back, Tolerances(), &st), 0u) << st.message;
}

TEST_F(DriverCoreTest, OverTemperatureHaltsAndBrakesWithin50ms) {
  enable();
  rig_->armBrakeWatch();
  const auto fault = Clock::now();
  rig_->emulator().setOverTemperature(3, true);
  ASSERT_TRUE(waitFor(DriverState::kFault, 1.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto braked = rig_->brakeEngagedAt();
  ASSERT_NE(braked, Clock::time_point{});
  std::printf("[ figures  ] over-temperature -> brakes engaged command after %.1f ms\n", ms(braked - fault));
  EXPECT_LE(ms(braked - fault), 50.0);
  EXPECT_NE(core_->snapshot().fault.find("motor 3"), std::string::npos) << core_->snapshot().fault;
  rig_->emulator().setOverTemperature(3, false);
  std::string msg;
  EXPECT_TRUE(core_->recover(&msg)) << msg;
  EXPECT_TRUE(waitFor(DriverState::kEnabled, 2.0));
}

// The documented stream rate (>= 50 Hz) with the jitter of a rospy publisher on a loaded PC (periods of 20 ms
// +- 15 ms) must not trip the watchdog (it did at 30 ms).
TEST_F(DriverCoreTest, AJitteryFiftyHertzStreamDoesNotTripTheWatchdog) {
  enable();
  std::string msg;
  std::srand(11);
  for (int k = 0; k < 100; ++k) {  // 2 s
    ASSERT_TRUE(core_->streamCommand({"snake_joint_16"}, {0.005 * k * kDeg}, &msg)) << msg;
    std::this_thread::sleep_for(std::chrono::milliseconds(5 + std::rand() % 31));
    ASSERT_EQ(core_->snapshot().state, DriverState::kEnabled)
        << "after " << k << " commands: " << core_->snapshot().fault;
  }
}

TEST_F(DriverCoreTest, SilencedCommandStreamHaltsAndBrakesWithin50ms) {
  enable();
  std::string msg;
  Clock::time_point last;
  for (int k = 0; k < 50; ++k) {  // 0.5 s of streaming at 100 Hz
    ASSERT_TRUE(core_->streamCommand({"snake_joint_16"}, {0.01 * k * kDeg}, &msg)) << msg;
    last = Clock::now();
    if (k == 49) rig_->armBrakeWatch();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(waitFor(DriverState::kFault, 1.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto braked = rig_->brakeEngagedAt();
  ASSERT_NE(braked, Clock::time_point{});
  std::printf("[ figures  ] command stream stopped -> brakes engaged command %.1f ms after the last command\n",
              ms(braked - last));
  // The watchdog fires command_timeout after the last command; the brakes follow within 30 ms of that.
  EXPECT_LE(ms(braked - last), 1e3 * options_.command_timeout + 30.0);
  EXPECT_NE(core_->snapshot().fault.find("command stream stopped"), std::string::npos);
  EXPECT_TRUE(core_->recover(&msg)) << msg;
}

TEST_F(DriverCoreTest, BusOffIsAFault) {
  enable();
  rig_->emulator().injectBusOff(0.05);
  ASSERT_TRUE(waitFor(DriverState::kFault, 1.0));
  EXPECT_NE(core_->snapshot().fault.find("bus"), std::string::npos) << core_->snapshot().fault;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::string msg;
  EXPECT_TRUE(core_->recover(&msg)) << msg;
}

TEST_F(DriverCoreTest, HomeStoresTheZeroPose) {
  char path[] = "/tmp/snake_home_XXXXXX";
  ::close(mkstemp(path));
  std::remove(path);
  options_.home_file = path;
  home_at_init_ = false;
  enable();
  EXPECT_FALSE(core_->snapshot().homed);
  std::vector<RawPoint> pts(1);
  pts[0].time_from_start = 2.0;
  pts[0].positions = {1.0 * kDeg};
  TrajectoryStatus st;
  const uint64_t id = core_->startTrajectory({"snake_joint_14"}, pts, Tolerances(), &st);
  ASSERT_NE(id, 0u) << st.message;
  while (core_->trajectoryStatus(id).outcome == TrajectoryOutcome::kRunning)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::string msg;
  ASSERT_TRUE(core_->home(&msg)) << msg;
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(core_->snapshot().homed);
  EXPECT_NEAR(core_->snapshot().joints[14], 0.0, 0.01 * kDeg);
  core_->stop();
  core_.reset();
  startCore();  // a new driver reads the stored zero: the bent arm is at 0 in its joint space
  // Wait until every motor's multi-turn angle has been read (one motor every 5th cycle).
  const auto end = Clock::now() + std::chrono::seconds(5);
  bool known = false;
  while (!known && Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    known = true;
    for (const auto& m : core_->snapshot().motors) known = known && m.angle_known;
  }
  ASSERT_TRUE(known);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const Snapshot s = core_->snapshot();
  EXPECT_TRUE(s.homed);
  EXPECT_NEAR(s.joints[14], 0.0, 0.02 * kDeg);
  // ... while the motors are really away from their power-up angles (the bend of snake_joint_14 winds cables).
  double moved = 0.0;
  for (const auto& m : s.motors) moved = std::max(moved, std::fabs(m.angle));
  EXPECT_GT(moved, 0.05);  // rad of motor shaft; the zero tolerance above is 0.02 deg of joint
  std::remove(path);
}

// Issue 12 defect 2: recover on an un-homed driver took "zero = now", so each fault + recover shifted the joints'
// reference (and their limits) by wherever the arm stopped. Judged on the emulated shafts' true angles.
TEST_F(DriverCoreTest, UnhomedFaultRecoverAndMoveNeverTakeTheTrueJointPastItsLimit) {
  home_at_init_ = false;
  const MotorVector start = trueMotorAngles();
  enable();
  EXPECT_FALSE(core_->snapshot().homed);
  const double limit = 30.0 * kDeg, jog = 4.0 * kDeg;
  double worst = 0.0;
  for (int round = 0; round < 3; ++round) {
    std::string why;
    // Far beyond a jog: refused, saying why (before, it ran, from a reference shifted by every recover).
    const uint64_t far = moveJoint("snake_joint_16", 0.2, 3.0, &why);
    EXPECT_EQ(far, 0u) << "round " << round << ": an un-homed driver moved snake_joint_16 to 0.2 rad";
    if (far == 0) {
      EXPECT_NE(why.find("not homed"), std::string::npos) << why;
    }
    worst = std::max(worst, std::fabs(trueJoints(start)[16]));
    // A jog is allowed; it lands where asked on the true joint, round after round.
    ASSERT_NE(moveJoint("snake_joint_16", jog, 2.0, &why), 0u) << why;
    const double truth = trueJoints(start)[16];
    worst = std::max(worst, std::fabs(truth));
    EXPECT_NEAR(truth, jog, 0.2 * kDeg) << "round " << round;
    faultAndRecover();
    // The reference survived the recover: what the driver reports is the true joint.
    EXPECT_NEAR(core_->snapshot().joints[16], trueJoints(start)[16], 0.1 * kDeg) << "round " << round;
  }
  std::printf("[ figures  ] un-homed, 3 x (fault + recover + move): largest true |snake_joint_16| %.2f deg\n",
              worst / kDeg);
  EXPECT_LE(worst, limit);
  // A stream is held to the jog as well.
  std::string msg;
  EXPECT_FALSE(core_->streamCommand({"snake_joint_16"}, {0.2}, &msg));
  EXPECT_NE(msg.find("not homed"), std::string::npos) << msg;
}

TEST_F(DriverCoreTest, HomedAtInitFaultRecoverAndMoveFollowTheTrueJoint) {
  const MotorVector start = trueMotorAngles();
  enable();
  EXPECT_TRUE(core_->snapshot().homed);
  double worst = 0.0;
  for (int round = 0; round < 3; ++round) {
    const double q = (round % 2 ? -0.3 : 0.3);
    std::string why;
    ASSERT_NE(moveJoint("snake_joint_16", q, 6.0, &why), 0u) << why;
    const double truth = trueJoints(start)[16];
    worst = std::max(worst, std::fabs(truth));
    EXPECT_NEAR(truth, q, 0.3 * kDeg) << "round " << round;
    faultAndRecover();
    EXPECT_NEAR(core_->snapshot().joints[16], trueJoints(start)[16], 0.1 * kDeg) << "round " << round;
  }
  EXPECT_LE(worst, 30.0 * kDeg);
}

TEST_F(DriverCoreTest, CycleStatisticsOfTheControlLoopAreInTheSnapshot) {
  enable();
  const uint64_t before = core_->snapshot().loop.cycles;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const Snapshot s = core_->snapshot();
  const double period = 1.0 / options_.cycle_rate;
  EXPECT_GE(s.loop.cycles - before, 40u);  // 50 at 100 Hz; the loop's own count
  EXPECT_GT(s.loop.busy.count(), 0u);
  EXPECT_LT(s.loop.busy.mean(), period) << "a cycle must fit its period";
  EXPECT_NEAR(s.loop.period.mean(), period, 0.2 * period);
  EXPECT_EQ(s.realtime, s.loop.realtime);
  std::printf(
      "[ figures  ] control loop: %llu cycles, %llu overruns, period p99 %.2f ms, busy p99 %.2f ms max %.2f ms\n",
      static_cast<unsigned long long>(s.loop.cycles), static_cast<unsigned long long>(s.loop.overruns),
      1e3 * s.loop.period.quantile(0.99), 1e3 * s.loop.busy.quantile(0.99), 1e3 * s.loop.busy.max());
}

// Issue 12 defect 7: a flood of id 0x000 frames (they win every arbitration) silences every device on the bus. That
// is a bus fault, not "motor 25 (feed) stopped answering"; and once the flood has left the bus, recover works at once
// rather than after the driver's own queued requests have drained. "Left the bus" is the bus's own account: the last
// flood frame delivered to a watching endpoint (on a loaded host the simulated bus may still be transmitting the
// flooder's backlog after the flooder's last write; that backlog is the bus's time, not the driver's).
TEST_F(DriverCoreTest, ACanFloodIsABusFaultAndRecoverWorksOnceItEnds) {
  enable();
  auto flooder = snake_can::openCanBus(rig_->uri());
  auto watcher = snake_can::openCanBus(rig_->uri());
  watcher->setFilters({{0x000, CAN_SFF_MASK}});
  std::atomic<uint64_t> seen{0};
  std::atomic<int64_t> last_seen_ns{0};
  std::atomic<bool> watching{true};
  std::thread watch([&] {
    snake_can::Frame g;
    while (watching) {
      if (watcher->read(g, std::chrono::milliseconds(20)) != snake_can::CanStatus::kOk || g.can_id != 0x000) continue;
      ++seen;
      last_seen_ns = Clock::now().time_since_epoch().count();
    }
  });
  snake_can::Frame f{};
  f.can_id = 0x000;
  f.can_dlc = 8;
  // ~100 % of the 1 Mbit/s bus: eight 8-byte frames (about 130 bits each) every millisecond, for 1.5 s.
  uint64_t written = 0;
  const auto flood_start = Clock::now();
  auto next = flood_start;
  while (Clock::now() - flood_start < std::chrono::milliseconds(1500)) {
    for (int k = 0; k < 8; ++k, ++written) flooder->write(f);
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  const auto written_end = Clock::now();
  // The flood has left the bus when the watcher has every flood frame, or (frames lost to a full buffer) when none
  // has come for 200 ms.
  while (seen < written) {
    const Clock::time_point last{Clock::duration(last_seen_ns.load())};
    if (Clock::now() - std::max(last, written_end) > std::chrono::milliseconds(200)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const Clock::time_point flood_end = std::max(Clock::time_point{Clock::duration(last_seen_ns.load())}, written_end);
  const Snapshot s = core_->snapshot();
  ASSERT_EQ(s.state, DriverState::kFault);
  EXPECT_NE(s.fault.find("CAN bus"), std::string::npos) << s.fault;
  EXPECT_EQ(s.fault.find("motor 25 (feed) stopped answering"), std::string::npos) << s.fault;
  EXPECT_FALSE(s.bus_fault.empty()) << "the bus itself must report the fault";
  std::string msg, first_refusal;
  bool recovered = false;
  int attempts = 0;
  Clock::time_point at{};
  while (!recovered && Clock::now() - flood_end < std::chrono::seconds(5)) {
    recovered = core_->recover(&msg);
    ++attempts;
    at = Clock::now();
    if (!recovered && first_refusal.empty()) first_refusal = msg;
    if (!recovered) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::printf("[ figures  ] CAN flood: recover succeeded at attempt %d; the first refusal: '%s'\n", attempts,
              first_refusal.c_str());
  watching = false;
  watch.join();
  ASSERT_TRUE(recovered) << msg;
  std::printf(
      "[ figures  ] CAN flood: fault '%s'; %llu of %llu flood frames seen on the bus, the last %.0f ms after the "
      "flooder's last write; recovered %.0f ms after it\n",
      s.fault.c_str(), static_cast<unsigned long long>(seen.load()), static_cast<unsigned long long>(written),
      ms(flood_end - written_end), ms(at - flood_end));
  EXPECT_LT(ms(at - flood_end), 1500.0);
  EXPECT_TRUE(core_->snapshot().bus_fault.empty());
}

TEST_F(DriverCoreTest, AHomeFileWithAnUnknownKeyIsRefusedNamingIt) {
  char path[] = "/tmp/snake_home_XXXXXX";
  ::close(mkstemp(path));
  {
    std::ofstream out(path);
    out << "motor_zero_angles: [";
    for (int i = 0; i < kMotors; ++i) out << (i ? ", " : "") << 0.5;
    out << "]\nmotor_zero_angels: [1]\n";  // a misspelt second key: the file is not what ~home wrote
  }
  options_.home_file = path;
  startCore();
  const Snapshot s = core_->snapshot();
  EXPECT_FALSE(s.homed);
  EXPECT_NE(s.home_error.find("motor_zero_angels"), std::string::npos) << s.home_error;
  EXPECT_NE(s.home_error.find(path), std::string::npos) << s.home_error;
  std::remove(path);
}

}  // namespace
}  // namespace snake_arm_driver

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
