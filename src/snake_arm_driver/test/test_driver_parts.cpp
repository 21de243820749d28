// The parts of the driver's cycle on their own: brake sequencing, multi-turn encoder tracking, bus statistics, the
// home file, trajectory following against its tolerances, and what counts as a motor fault.
#include <gtest/gtest.h>
#include <snake_arm_driver/brake_sequencer.h>
#include <snake_arm_driver/bus_statistics.h>
#include <snake_arm_driver/encoder_tracker.h>
#include <snake_arm_driver/home_store.h>
#include <snake_arm_driver/motor_status.h>
#include <snake_arm_driver/trajectory_follower.h>
#include <snake_can/rmd.h>
#include <snake_kinematics/arm_model.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace snake_arm_driver {
namespace {

namespace brake = snake_can::brake;
using snake_common::FaultCode;
using Clock = BrakeSequencer::Clock;

Clock::time_point at(double s) {
  return Clock::time_point{} + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

brake::Status holding(uint32_t mask, uint8_t flags = 0) {
  brake::Status s;
  s.holding_mask = mask;
  s.flags = flags;
  return s;
}

// ---- brakes ----

TEST(BrakeSequencer, RepeatsASetUntilTheControllerReportsItThenOnlyReads) {
  BrakeSequencer b(0.1, 0.15, 3);
  EXPECT_EQ(b.cycleRequest().command, brake::Command::kRead);  // all engaged, as commanded
  const brake::Request r = b.command(0, at(1.0));
  EXPECT_EQ(r.command, brake::Command::kSet);
  EXPECT_EQ(r.engage_mask, 0u);
  const brake::Request again = b.cycleRequest();
  EXPECT_EQ(again.command, brake::Command::kSet);
  EXPECT_EQ(again.engage_mask, 0u);
  EXPECT_NE(again.sequence, r.sequence);
  b.onStatus(holding(0));
  EXPECT_EQ(b.cycleRequest().command, brake::Command::kRead);
  EXPECT_TRUE(b.released());
}

TEST(BrakeSequencer, ReleasesOnlyAfterTheMotorsHeldForTheDelay) {
  BrakeSequencer b(0.1, 0.15, 3);
  b.beginEnabling(at(10.0));
  EXPECT_EQ(b.enablingStep(at(10.05)), BrakeSequencer::Enabling::kHolding);
  EXPECT_EQ(b.enablingStep(at(10.1)), BrakeSequencer::Enabling::kRelease);
  b.command(0, at(10.1));
  EXPECT_EQ(b.enablingStep(at(10.11)), BrakeSequencer::Enabling::kHolding);  // the controller has not reported yet
  b.onStatus(holding(0));
  EXPECT_EQ(b.enablingStep(at(10.12)), BrakeSequencer::Enabling::kReleased);
}

TEST(BrakeSequencer, EnablingFailsWhenTheBrakesDoNotRelease) {
  BrakeSequencer b(0.1, 0.15, 3);
  b.beginEnabling(at(0.0));
  b.command(0, at(0.1));
  b.onStatus(holding(0x5));
  EXPECT_EQ(b.enablingStep(at(1.0)), BrakeSequencer::Enabling::kHolding);
  EXPECT_EQ(b.enablingStep(at(1.2)), BrakeSequencer::Enabling::kFailed);
  EXPECT_NE(b.enablingFault().describe().find("0x5"), std::string::npos) << b.enablingFault().describe();
}

TEST(BrakeSequencer, MotorsGoOffOnlyAfterTheLeadWithEveryBrakeHolding) {
  BrakeSequencer b(0.1, 0.15, 3);
  b.command(0, at(0.0));
  b.onStatus(holding(0));
  b.command(brake::kAllBrakes, at(5.0));
  b.scheduleMotorsOff(at(5.0));
  EXPECT_FALSE(b.motorsOffDue(at(5.1)));  // before the lead
  EXPECT_FALSE(b.motorsOffDue(at(5.2)));  // the brakes do not hold yet
  b.onStatus(holding(brake::kAllBrakes));
  EXPECT_TRUE(b.motorsOffDue(at(5.2)));
  EXPECT_FALSE(b.motorsOffDue(at(5.3)));  // once
  b.scheduleMotorsOff(at(6.0));
  b.beginEnabling(at(6.01));  // enabling again cancels it
  EXPECT_FALSE(b.motorsOffDue(at(7.0)));
}

TEST(BrakeSequencer, FaultsInOrder) {
  BrakeSequencer b(0.1, 0.15, 3);
  EXPECT_EQ(b.check(at(100.0)).code, FaultCode::kNone);
  b.command(0, at(100.0));
  b.onStatus(holding(0x2));                              // brake 2 still holds against a release
  EXPECT_EQ(b.check(at(100.4)).code, FaultCode::kNone);  // within the settle time
  const auto stray = b.check(at(100.6));
  EXPECT_EQ(stray.code, FaultCode::kDevice);
  EXPECT_NE(stray.describe().find("0x2"), std::string::npos) << stray.describe();
  b.onStatus(holding(0, brake::kFlagSupplyFault));
  EXPECT_NE(b.check(at(100.6)).describe().find("supply fault"), std::string::npos);
  for (int k = 0; k < 3; ++k) b.endCycle(false);
  const auto silent = b.check(at(100.6));
  EXPECT_EQ(silent.code, FaultCode::kNoReply);
  EXPECT_NE(silent.describe().find("3 cycles"), std::string::npos) << silent.describe();
  b.endCycle(true);
  EXPECT_NE(b.check(at(100.6)).code, FaultCode::kNoReply);
}

// ---- encoders ----

TEST(MultiTurnTracker, FollowsTheEncoderAcrossItsWrapAndReAnchors) {
  constexpr double kCount = 2.0 * M_PI / (snake_can::rmd::kEncoderMax + 1);
  MultiTurnTracker t;
  snake_can::rmd::MotorReadings m;
  t.onEncoder(16000, m);
  EXPECT_FALSE(m.angle_known);
  EXPECT_EQ(m.angle, 0.0);  // no anchor yet: the encoder alone says nothing of the turns
  t.onMultiTurnAngle(10.0, m);
  EXPECT_TRUE(m.angle_known);
  t.onEncoder(16300, m);  // re-baselines against the anchor
  EXPECT_DOUBLE_EQ(m.angle, 10.0);
  t.onEncoder(100, m);  // +184 counts through the wrap
  EXPECT_NEAR(m.angle, 10.0 + 184 * kCount, 1e-12);
  t.onEncoder(16200, m);  // -284 counts back through the wrap
  EXPECT_NEAR(m.angle, 10.0 - 100 * kCount, 1e-12);
  EXPECT_EQ(m.encoder, 16200);
}

// ---- bus statistics ----

TEST(BusStatistics, RateLoadAndRoundTripsOverTheWindow) {
  BusStatistics s(1.0);
  EXPECT_EQ(s.cycleRate(), 0.0);
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.01 * k;
    for (int r = 0; r < 10; ++r) s.addRoundTrip(t, k < 100 ? 0.050 : 0.001 * (r + 1));
    s.endCycle(t, 1000);
  }
  EXPECT_NEAR(s.cycleRate(), 100.0, 1e-6);
  EXPECT_NEAR(s.busLoad(1e6), 101 * 1000 / (1e6 * 1.0), 1e-9);
  EXPECT_NEAR(s.roundTripP99(), 0.010, 1e-12);  // the 50 ms replies left the window
  EXPECT_EQ(s.roundTrips().count(), 2010u);     // the histogram keeps them all
  EXPECT_NEAR(s.roundTrips().max(), 0.050, 1e-12);
}

// ---- home file ----

class HomeFile : public ::testing::Test {
 protected:
  void SetUp() override {
    char p[] = "/tmp/snake_home_test_XXXXXX";
    ::close(mkstemp(p));
    path_ = p;
  }
  void TearDown() override { std::remove(path_.c_str()); }
  void write(const std::string& text) { std::ofstream(path_) << text; }
  std::string path_;
};

TEST_F(HomeFile, RoundTrip) {
  MotorVector z;
  for (int i = 0; i < kMotors; ++i) z[i] = 0.1 * i - 1.0 / 3.0;
  const HomeStore store(path_);
  ASSERT_TRUE(store.save(z)) << store.save(z).message();
  MotorVector back = MotorVector::Zero();
  ASSERT_TRUE(store.load(&back)) << store.load(&back).message();
  EXPECT_LT((back - z).cwiseAbs().maxCoeff(), 1e-11);
}

TEST_F(HomeFile, NoFileIsNotHomedAndNoError) {
  std::remove(path_.c_str());
  MotorVector z = MotorVector::Constant(7.0);
  EXPECT_EQ(HomeStore(path_).load(&z).code(), FaultCode::kNotReady);
  EXPECT_EQ(HomeStore("").load(&z).code(), FaultCode::kNotReady);
  EXPECT_EQ(z[0], 7.0);
  EXPECT_TRUE(HomeStore("").save(z));  // nothing to write
}

TEST_F(HomeFile, BadContentIsRefusedNamingFileAndKey) {
  std::string list = "[";
  for (int i = 0; i < kMotors; ++i) list += (i ? ", " : "") + std::to_string(i);
  list += "]";
  std::string wrong_length = "motor_zero_angles: [1, 2, 3]\n";
  std::string nan = "motor_zero_angles: " + list + "\n";
  nan.replace(nan.find(" 7,"), 3, " .nan,");
  const std::pair<std::string, std::string> cases[] = {
      {wrong_length, "motor_zero_angles"},
      {nan, "motor_zero_angles[7]"},
      {"motor_zero_angles: " + list + "\nmotor_zero_angels: []\n", "motor_zero_angels"},
      {"motor_zero_angles: [a" + list.substr(2) + "\n", "motor_zero_angles[0]"},
      {"motor_zero_angles: [1, 2\n", ""},
  };
  for (const auto& c : cases) {
    write(c.first);
    MotorVector z = MotorVector::Constant(7.0);
    const snake_common::Status s = HomeStore(path_).load(&z);
    EXPECT_FALSE(s) << c.first;
    EXPECT_NE(s.message().find(path_), std::string::npos) << s.message();
    EXPECT_NE(s.message().find(c.second), std::string::npos) << s.message();
    EXPECT_EQ(z[0], 7.0) << "a refused file must not change the zero";
  }
}

TEST_F(HomeFile, UnwritableFileIsAnIoFault) {
  const snake_common::Status s = HomeStore("/nonexistent_dir/home.yaml").save(MotorVector::Zero());
  EXPECT_EQ(s.code(), FaultCode::kIo);
  EXPECT_NE(s.message().find("/nonexistent_dir/home.yaml"), std::string::npos) << s.message();
}

// ---- trajectory following ----

class Follower : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = snake_kinematics::loadArmModel(SNAKE_ARM_YAML);
    names_ = {model_.feed.joint};
    for (const auto& row : model_.dh) names_.push_back(row.joint);
    RawPoint p;
    p.time_from_start = 2.0;
    p.positions = {0.1};
    TrajectoryError err;
    std::string msg;
    ASSERT_TRUE(trajectory_.build(model_, {"snake_joint_3"}, {p}, DofVector::Zero(), &err, &msg)) << msg;
    tolerances_.path.setConstant(0.01);
    tolerances_.goal.setConstant(0.001);
    tolerances_.goal_time = 0.5;
  }
  snake_kinematics::ArmModel model_;
  std::vector<std::string> names_;
  Trajectory trajectory_;
  Tolerances tolerances_;
};

TEST_F(Follower, OnThePathThenAtTheGoal) {
  const TrajectoryFollower f(trajectory_, tolerances_, names_);
  DofVector actual = trajectory_.sample(1.0);
  const auto mid = f.step(1.0, actual);
  EXPECT_EQ(mid.outcome, TrajectoryOutcome::kRunning);
  EXPECT_LT((mid.desired - actual).norm(), 1e-12);
  EXPECT_GT(mid.velocity[3], 0.0);
  actual[5] = 0.5;  // a joint the goal does not name is not checked
  EXPECT_EQ(f.step(1.0, actual).outcome, TrajectoryOutcome::kRunning);
  const auto end = f.step(2.0, trajectory_.goal());
  EXPECT_EQ(end.outcome, TrajectoryOutcome::kSucceeded);
}

TEST_F(Follower, OffThePathNamesTheJoint) {
  const TrajectoryFollower f(trajectory_, tolerances_, names_);
  DofVector actual = trajectory_.sample(1.0);
  actual[3] += 0.02;
  const auto s = f.step(1.0, actual);
  EXPECT_EQ(s.outcome, TrajectoryOutcome::kPathTolerance);
  EXPECT_NE(s.message.find("snake_joint_3"), std::string::npos) << s.message;
}

TEST_F(Follower, GoalMissedAfterTheGoalTime) {
  const TrajectoryFollower f(trajectory_, tolerances_, names_);
  DofVector short_of = trajectory_.goal();
  short_of[3] -= 0.005;
  EXPECT_EQ(f.step(2.4, short_of).outcome, TrajectoryOutcome::kRunning);  // still within goal_time
  const auto s = f.step(2.6, short_of);
  EXPECT_EQ(s.outcome, TrajectoryOutcome::kGoalTolerance);
  EXPECT_NE(s.message.find("snake_joint_3"), std::string::npos) << s.message;
}

// ---- motor faults ----

TEST(MotorFault, SilenceErrorFlagsAndTemperature) {
  DriverOptions o;
  MotorStatus m;
  m.id = 12;
  m.name = motorName(11);
  m.temperature = 40.0;
  EXPECT_EQ(motorFault(m, o).code, FaultCode::kNone);
  m.temperature = o.max_temperature;
  auto f = motorFault(m, o);
  EXPECT_EQ(f.code, FaultCode::kDevice);
  EXPECT_EQ(f.motor_id, 12);
  EXPECT_NE(f.describe().find("motor 12 (cable_4_3)"), std::string::npos) << f.describe();
  EXPECT_NE(f.describe().find("over-temperature"), std::string::npos) << f.describe();
  m.error_flags = snake_can::rmd::kErrorLowVoltage;
  EXPECT_NE(motorFault(m, o).describe().find("low voltage"), std::string::npos) << motorFault(m, o).describe();
  m.missed_cycles = o.max_missed_cycles;
  EXPECT_EQ(motorFault(m, o).code, FaultCode::kNoReply);  // silence first
  EXPECT_EQ(deviceFault(m, o).code, FaultCode::kDevice);  // unless the caller counts answers itself
  EXPECT_EQ(motorName(kCableMotors), "feed");
}

}  // namespace
}  // namespace snake_arm_driver

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
