// rostest of the snake_arm_driver node: joint_states rate, the trajectory action (clean and with 5 % frame loss),
// a dead motor and a silenced command stream each halting with the brakes within 50 ms, ERROR on /diagnostics,
// and motion again after ~recover.
#include <actionlib/client/simple_action_client.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <snake_arm_driver/options.h>
#include <snake_msgs/FollowJointTrajectoryAction.h>
#include <std_srvs/Trigger.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include "driver_rig.h"

namespace {

using snake_arm_driver::test::Clock;
using snake_arm_driver::test::SimRig;
constexpr double kDeg = M_PI / 180.0;
std::unique_ptr<SimRig> g_rig;

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

class DriverNode : public ::testing::Test {
 protected:
  DriverNode() : client_("snake_arm_driver/follow_joint_trajectory", true) {
    js_sub_ = nh_.subscribe("joint_states", 100, &DriverNode::onJointState, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 100, &DriverNode::onDiagnostics, this);
    command_pub_ = nh_.advertise<sensor_msgs::JointState>("snake_arm_driver/command", 10);
  }
  // The subscriptions go first: their callbacks run on the spinner's threads and write into the members below, which
  // the implicit destruction would free while a callback still runs (ros::Subscriber::shutdown() waits for it).
  ~DriverNode() override {
    js_sub_.shutdown();
    diag_sub_.shutdown();
  }
  void onJointState(const sensor_msgs::JointState::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++joint_states_;
    last_js_ = *m;
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    for (const auto& s : m->status)
      if (s.name.find("snake_arm_driver: driver") != std::string::npos) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (s.level == diagnostic_msgs::DiagnosticStatus::ERROR && driver_level_ != s.level) error_at_ = Clock::now();
        driver_level_ = s.level;
        driver_message_ = s.message;
      }
  }
  bool call(const std::string& service, std::string* message) {
    ros::service::waitForService("snake_arm_driver/" + service, ros::Duration(20.0));
    std_srvs::Trigger t;
    if (!ros::service::call("snake_arm_driver/" + service, t)) {
      *message = "service call failed";
      return false;
    }
    *message = t.response.message;
    return t.response.success;
  }
  Clock::time_point errorAt() {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_at_;
  }
  bool waitDiagnostic(int level, double timeout) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::WallTime::now() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (driver_level_ == level) return true;
      }
      ros::WallDuration(0.01).sleep();
    }
    return false;
  }
  snake_msgs::FollowJointTrajectoryGoal tenSecondGoal(double scale) {
    snake_msgs::FollowJointTrajectoryGoal g;
    g.trajectory.joint_names = {"snake_joint_1", "snake_joint_4", "snake_joint_7", "snake_joint_10", "snake_joint_16"};
    const double a[3][5] = {{1.0, -1.5, 2.0, -2.0, 3.0}, {2.0, -2.5, 3.0, -1.0, 4.0}, {2.5, -3.0, 3.5, 0.5, 5.0}};
    for (int p = 0; p < 3; ++p) {
      trajectory_msgs::JointTrajectoryPoint pt;
      pt.time_from_start = ros::Duration(p == 0 ? 4.0 : p == 1 ? 7.0 : 10.0);
      for (int j = 0; j < 5; ++j) pt.positions.push_back(scale * a[p][j] * kDeg);
      g.trajectory.points.push_back(pt);
    }
    return g;
  }
  // From the end of tenSecondGoal(1.0) back to the straight arm in 10 s.
  snake_msgs::FollowJointTrajectoryGoal returnGoal() {
    snake_msgs::FollowJointTrajectoryGoal g = tenSecondGoal(1.0);
    const auto last = g.trajectory.points.back().positions;
    for (int p = 0; p < 3; ++p)
      for (size_t j = 0; j < last.size(); ++j) g.trajectory.points[p].positions[j] = last[j] * (2 - p) / 3.0;
    g.trajectory.points[0].time_from_start = ros::Duration(3.5);
    g.trajectory.points[1].time_from_start = ros::Duration(6.5);
    return g;
  }
  // Sends the goal; returns the largest feedback error (rad) and the result code.
  double execute(const snake_msgs::FollowJointTrajectoryGoal& goal, int* code) {
    EXPECT_TRUE(client_.waitForServer(ros::Duration(20.0)));
    // Feedback comes on the client's spin thread, on another topic than the result, so it may still arrive after
    // waitForResult(): the callback owns what it writes, never a reference into this frame.
    auto worst = std::make_shared<std::atomic<double>>(0.0);
    client_.sendGoal(goal, {}, {}, [worst](const snake_msgs::FollowJointTrajectoryFeedbackConstPtr& f) {
      for (double e : f->error.positions) *worst = std::max(worst->load(), std::fabs(e));
    });
    const bool done = client_.waitForResult(ros::Duration(40.0));
    EXPECT_TRUE(done);
    if (!done) client_.cancelGoal();
    *code = client_.getResult() ? client_.getResult()->error_code : -99;
    if (*code != 0 && client_.getResult()) ADD_FAILURE() << client_.getResult()->error_string;
    client_.stopTrackingGoal();
    return *worst;
  }

  ros::NodeHandle nh_;
  actionlib::SimpleActionClient<snake_msgs::FollowJointTrajectoryAction> client_;
  ros::Publisher command_pub_;
  std::mutex mutex_;
  int joint_states_ = 0;
  sensor_msgs::JointState last_js_;
  int driver_level_ = -1;
  Clock::time_point error_at_{};
  std::string driver_message_;
  ros::Subscriber js_sub_, diag_sub_;  // last: destroyed (and shut down, see the destructor) before what they write
};

TEST_F(DriverNode, InitPublishesJointStatesAt100Hz) {
  std::string msg;
  ASSERT_TRUE(call("init", &msg)) << msg;
  ros::WallDuration(1.0).sleep();
  int before;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    before = joint_states_;
  }
  ros::WallDuration(2.0).sleep();
  std::lock_guard<std::mutex> lock(mutex_);
  const double rate = (joint_states_ - before) / 2.0;
  std::printf("[ figures  ] joint_states %.1f Hz\n", rate);
  EXPECT_GE(rate, 95.0);
  ASSERT_EQ(last_js_.name.size(), 17u);
  EXPECT_EQ(last_js_.name[0], "feed_joint");
  EXPECT_EQ(last_js_.name[16], "snake_joint_16");
}

TEST_F(DriverNode, FollowsATenSecondTrajectory) {
  int code;
  const double worst = execute(tenSecondGoal(1.0), &code);
  EXPECT_EQ(code, snake_msgs::FollowJointTrajectoryResult::SUCCESSFUL);
  std::printf("[ figures  ] action: largest feedback error %.4f deg\n", worst / kDeg);
  EXPECT_LT(worst, 0.5 * kDeg);
}

TEST_F(DriverNode, CompletesWithFivePercentFrameLoss) {
  g_rig->emulator().setFrameLossRate(0.05);
  int code;
  const double worst = execute(returnGoal(), &code);  // back to straight, under loss
  g_rig->emulator().setFrameLossRate(0.0);
  EXPECT_EQ(code, snake_msgs::FollowJointTrajectoryResult::SUCCESSFUL);
  EXPECT_LT(worst, 0.5 * kDeg);
}

TEST_F(DriverNode, DeadMotorHaltsBrakesReportsAndRecovers) {
  ASSERT_TRUE(waitDiagnostic(diagnostic_msgs::DiagnosticStatus::OK, 5.0) ||
              waitDiagnostic(diagnostic_msgs::DiagnosticStatus::WARN, 1.0));
  g_rig->armBrakeWatch();
  const auto fault = Clock::now();
  g_rig->emulator().setSilent(5, true);
  ASSERT_TRUE(waitDiagnostic(diagnostic_msgs::DiagnosticStatus::ERROR, 2.0));
  const auto braked = g_rig->brakeEngagedAt();
  ASSERT_NE(braked, Clock::time_point{});
  std::printf("[ figures  ] node: dead motor -> brakes after %.1f ms, ERROR on /diagnostics after %.1f ms; %s\n",
              ms(braked - fault), ms(errorAt() - fault), driver_message_.c_str());
  EXPECT_LE(ms(braked - fault), 50.0);
  EXPECT_LE(ms(errorAt() - fault), 50.0) << "the fault must be on /diagnostics at once, not at the next period";
  EXPECT_NE(driver_message_.find("motor 5"), std::string::npos) << driver_message_;
  int code;
  client_.sendGoal(tenSecondGoal(0.5));
  ASSERT_TRUE(client_.waitForResult(ros::Duration(5.0)));
  EXPECT_NE(client_.getResult()->error_code, 0) << "motion accepted in fault";
  g_rig->emulator().setSilent(5, false);
  std::string msg;
  ASSERT_TRUE(call("recover", &msg)) << msg;
  const double worst = execute(tenSecondGoal(0.5), &code);
  EXPECT_EQ(code, 0);
  EXPECT_LT(worst, 0.5 * kDeg);
}

TEST_F(DriverNode, OverTemperatureHaltsBrakesReportsAndRecovers) {
  ros::WallDuration(0.5).sleep();
  g_rig->armBrakeWatch();
  const auto fault = Clock::now();
  g_rig->emulator().setOverTemperature(17, true);
  ASSERT_TRUE(waitDiagnostic(diagnostic_msgs::DiagnosticStatus::ERROR, 2.0));
  const auto braked = g_rig->brakeEngagedAt();
  ASSERT_NE(braked, Clock::time_point{});
  std::printf("[ figures  ] node: over-temperature -> brakes after %.1f ms, ERROR on /diagnostics after %.1f ms; %s\n",
              ms(braked - fault), ms(errorAt() - fault), driver_message_.c_str());
  EXPECT_LE(ms(braked - fault), 50.0);
  EXPECT_LE(ms(errorAt() - fault), 50.0);
  EXPECT_NE(driver_message_.find("motor 17"), std::string::npos) << driver_message_;
  std::string msg;
  EXPECT_FALSE(call("recover", &msg)) << "recovered while the motor is still too hot";
  g_rig->emulator().setOverTemperature(17, false);
  ASSERT_TRUE(call("recover", &msg)) << msg;
}

TEST_F(DriverNode, SilencedCommandStreamHaltsWithin30msOfTheWatchdog) {
  ros::WallDuration(0.5).sleep();
  // The stream starts where the arm is (recover keeps the joints' reference: snake_joint_16 is where the earlier
  // tests left it, not 0).
  double from = 0.0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = std::find(last_js_.name.begin(), last_js_.name.end(), "snake_joint_16");
    ASSERT_NE(it, last_js_.name.end());
    from = last_js_.position.at(static_cast<std::size_t>(it - last_js_.name.begin()));
  }
  sensor_msgs::JointState cmd;
  cmd.name = {"snake_joint_16"};
  Clock::time_point last;
  for (int k = 0; k < 50; ++k) {
    cmd.position = {from + 0.01 * k * kDeg};
    cmd.header.stamp = ros::Time::now();
    command_pub_.publish(cmd);
    last = Clock::now();
    if (k == 49) g_rig->armBrakeWatch();
    ros::WallDuration(0.01).sleep();
  }
  ASSERT_TRUE(waitDiagnostic(diagnostic_msgs::DiagnosticStatus::ERROR, 2.0));
  const auto braked = g_rig->brakeEngagedAt();
  ASSERT_NE(braked, Clock::time_point{});
  std::printf("[ figures  ] node: stream stopped -> brakes %.1f ms after the last command\n", ms(braked - last));
  // The watchdog fires command_timeout after the last command (rospy-friendly for a >= 50 Hz stream), the
  // brakes follow within 30 ms.
  const double timeout_ms = 1e3 * snake_arm_driver::loadDriverOptions(SNAKE_DRIVER_YAML).command_timeout;
  EXPECT_GE(ms(braked - last), timeout_ms - 5.0);
  EXPECT_LE(ms(braked - last), timeout_ms + 30.0);
  EXPECT_NE(driver_message_.find("command stream"), std::string::npos) << driver_message_;
  std::string msg;
  EXPECT_TRUE(call("recover", &msg)) << msg;
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_driver_node");
  ros::NodeHandle pnh("~");
  std::string socket;
  pnh.param<std::string>("socket", socket, "/tmp/snake_arm_driver_rostest.sock");
  g_rig = std::make_unique<SimRig>(socket);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  ros::shutdown();
  g_rig.reset();
  return rc;
}
