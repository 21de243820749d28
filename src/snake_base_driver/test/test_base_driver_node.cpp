// rostests of the base_driver node, one behaviour per .test file (selected by --gtest_filter):
//  base_driver_drive.test   1 m forward and a quarter turn against sim_base_plant: odom agrees with the true pose
//                           (sim/base_pose) within the covariance the driver publishes; tf and joint_states agree;
//  base_driver_timeout.test cmd_vel stops: the wheels stop within cmd_timeout plus the deceleration ramp;
//  base_driver_nan.test     NaN / inf / over-limit / non-planar cmd_vel: rejected or clamped, named on /rosout;
//  base_driver_fault.test   the test hosts the wheel drive emulators: a dead motor and an over-temperature stop
//                           both wheels, ERROR on /diagnostics, ~recover refuses until the fault is gone.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/JointState.h>
#include <snake_base_driver/options.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <functional>
#include <mutex>

#include "base_rig.h"

namespace {

using snake_base_driver::BaseDriverOptions;
using snake_sim::can::MotorMode;

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

class BaseDriverNode : public ::testing::Test {
 protected:
  BaseDriverNode()
      : options_(snake_base_driver::loadBaseDriverOptions(SNAKE_BASE_DRIVER_YAML, SNAKE_BASE_YAML)),
        listener_(buffer_) {
    cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
    odom_sub_ = nh_.subscribe("odom", 100, &BaseDriverNode::onOdom, this);
    truth_sub_ = nh_.subscribe("sim/base_pose", 100, &BaseDriverNode::onTruth, this);
    js_sub_ = nh_.subscribe("joint_states", 100, &BaseDriverNode::onJointState, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 100, &BaseDriverNode::onDiagnostics, this);
    log_sub_ = nh_.subscribe("/rosout", 1000, &BaseDriverNode::onLog, this);
  }
  void onOdom(const nav_msgs::Odometry::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    odom_ = *m;
    ++odom_count_;
  }
  void onTruth(const geometry_msgs::PoseStamped::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    truth_ = *m;
    ++truth_count_;
  }
  void onJointState(const sensor_msgs::JointState::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    js_ = *m;
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : m->status) diag_[s.name] = s;
  }
  void onLog(const rosgraph_msgs::Log::ConstPtr& m) {
    if (m->name != "/base_driver") return;
    std::lock_guard<std::mutex> lock(mutex_);
    logs_.push_back(*m);
  }
  nav_msgs::Odometry odom() {
    std::lock_guard<std::mutex> lock(mutex_);
    return odom_;
  }
  geometry_msgs::PoseStamped truth() {
    std::lock_guard<std::mutex> lock(mutex_);
    return truth_;
  }
  bool waitFor(const std::function<bool()>& done, double timeout) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && ros::WallTime::now() < end) {
      if (done()) return true;
      ros::WallDuration(0.005).sleep();
    }
    return done();
  }
  void waitForDriver() {
    ASSERT_TRUE(waitFor([&] { return odom_count_ > 10 && cmd_pub_.getNumSubscribers() > 0; }, 30.0))
        << "no odom from base_driver";
  }
  void publish(double v, double omega) {
    geometry_msgs::Twist t;
    t.linear.x = v;
    t.angular.z = omega;
    cmd_pub_.publish(t);
  }
  // cmd_vel at 20 Hz until done() or the timeout.
  bool driveUntil(double v, double omega, const std::function<bool()>& done, double timeout) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && ros::WallTime::now() < end && !done()) {
      publish(v, omega);
      ros::WallDuration(0.05).sleep();
    }
    return done();
  }
  bool atRest() {
    const auto o = odom();
    return std::fabs(o.twist.twist.linear.x) < 1e-3 && std::fabs(o.twist.twist.angular.z) < 1e-3;
  }
  bool stopAndSettle() {
    publish(0.0, 0.0);
    const bool ok = waitFor([&] { return atRest(); }, 3.0);
    ros::WallDuration(0.3).sleep();  // the plant and the odometry take their last samples at rest
    return ok;
  }
  bool call(const std::string& service, std::string* message) {
    ros::service::waitForService("base_driver/" + service, ros::Duration(20.0));
    std_srvs::Trigger t;
    if (!ros::service::call("base_driver/" + service, t)) {
      *message = "service call failed";
      return false;
    }
    *message = t.response.message;
    return t.response.success;
  }
  int diagLevel(const std::string& name, std::string* message = nullptr) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = diag_.find("base_driver: " + name);
    if (it == diag_.end()) return -1;
    if (message) *message = it->second.message;
    return it->second.level;
  }
  bool logged(uint8_t level, const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& l : logs_)
      if (l.level == level && l.msg.find(text) != std::string::npos) return true;
    return false;
  }
  // Odometry against the truth: the position and yaw errors must lie within 3 sigma of the published covariance
  // (plus the encoder/timing floor); the covariance itself must stay small enough that the check means something.
  void expectOdomMatchesTruth(const char* what, double max_sigma) {
    const auto o = odom();
    const auto t = truth();
    const double ex = o.pose.pose.position.x - t.pose.position.x;
    const double ey = o.pose.pose.position.y - t.pose.position.y;
    const double eyaw = std::remainder(yawOf(o.pose.pose.orientation) - yawOf(t.pose.orientation), 2 * M_PI);
    const double sigma_pos = std::sqrt(o.pose.covariance[0] + o.pose.covariance[7]);
    const double sigma_yaw = std::sqrt(o.pose.covariance[35]);
    std::printf("[ figures  ] %s: odom (%.4f, %.4f, %.4f) truth (%.4f, %.4f, %.4f): error %.2f mm (3 sigma %.2f mm), "
                "yaw %.3f deg (3 sigma %.3f deg)\n", what, o.pose.pose.position.x, o.pose.pose.position.y,
                yawOf(o.pose.pose.orientation), t.pose.position.x, t.pose.position.y, yawOf(t.pose.orientation),
                1e3 * std::hypot(ex, ey), 3e3 * sigma_pos, eyaw * 180 / M_PI, 3 * sigma_yaw * 180 / M_PI);
    EXPECT_LE(std::hypot(ex, ey), 3.0 * sigma_pos + 0.002) << what;
    EXPECT_LE(std::fabs(eyaw), 3.0 * sigma_yaw + 0.002) << what;
    EXPECT_GT(sigma_pos, 0.0) << what;
    EXPECT_LT(sigma_pos, max_sigma) << what;
  }

  ros::NodeHandle nh_;
  BaseDriverOptions options_;
  tf2_ros::Buffer buffer_;
  tf2_ros::TransformListener listener_;
  ros::Publisher cmd_pub_;
  ros::Subscriber odom_sub_, truth_sub_, js_sub_, diag_sub_, log_sub_;
  std::mutex mutex_;
  nav_msgs::Odometry odom_;
  geometry_msgs::PoseStamped truth_;
  sensor_msgs::JointState js_;
  std::map<std::string, diagnostic_msgs::DiagnosticStatus> diag_;
  std::vector<rosgraph_msgs::Log> logs_;
  std::atomic<int> odom_count_{0}, truth_count_{0};
};

TEST_F(BaseDriverNode, DriveForwardAndTurnOdometryAgreesWithTruth) {
  waitForDriver();
  ASSERT_TRUE(waitFor([&] { return truth_count_ > 10; }, 10.0)) << "no sim/base_pose";
  // 1 m forward at 0.5 m/s: stop commanding 0.125 m early (the ramp to rest at 1 m/s^2).
  ASSERT_TRUE(driveUntil(0.5, 0.0, [&] { return odom().pose.pose.position.x >= 0.875; }, 10.0));
  ASSERT_TRUE(stopAndSettle());
  EXPECT_NEAR(odom().pose.pose.position.x, 1.0, 0.03);
  expectOdomMatchesTruth("1 m forward", 0.01);
  // The wheel joints rolled the same distance.
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ASSERT_EQ(js_.name.size(), 2u);
    EXPECT_EQ(js_.name[0], "left_wheel_joint");
    EXPECT_EQ(js_.name[1], "right_wheel_joint");
    EXPECT_NEAR(0.5 * (js_.position[0] + js_.position[1]) * options_.wheel_radius, odom_.pose.pose.position.x, 2e-3);
  }
  // A quarter turn on the spot at 0.5 rad/s (0.083 rad of ramp to rest at 1.5 rad/s^2).
  const double yaw0 = yawOf(odom().pose.pose.orientation);
  auto turned = [&] { return yawOf(odom().pose.pose.orientation) - yaw0; };
  ASSERT_TRUE(driveUntil(0.0, 0.5, [&] { return turned() >= M_PI / 2 - 0.083; }, 10.0));
  ASSERT_TRUE(stopAndSettle());
  EXPECT_NEAR(yawOf(odom().pose.pose.orientation) - yaw0, M_PI / 2, 0.05);
  expectOdomMatchesTruth("then a quarter turn", 0.02);
  // tf odom -> base_link is the odometry.
  std::string err;
  ASSERT_TRUE(buffer_.canTransform("odom", "base_link", ros::Time(0), ros::Duration(2.0), &err)) << err;
  const auto tf = buffer_.lookupTransform("odom", "base_link", ros::Time(0));
  EXPECT_NEAR(tf.transform.translation.x, odom().pose.pose.position.x, 1e-4);
  EXPECT_NEAR(tf.transform.translation.y, odom().pose.pose.position.y, 1e-4);
  EXPECT_EQ(odom().child_frame_id, "base_link");
  EXPECT_EQ(diagLevel("driver"), diagnostic_msgs::DiagnosticStatus::OK);
  EXPECT_EQ(diagLevel("wheel motor 1"), diagnostic_msgs::DiagnosticStatus::OK);
  EXPECT_EQ(diagLevel("wheel motor 2"), diagnostic_msgs::DiagnosticStatus::OK);
  EXPECT_EQ(diagLevel("bus"), diagnostic_msgs::DiagnosticStatus::OK);
}

TEST_F(BaseDriverNode, TimeoutStopsTheWheels) {
  waitForDriver();
  ASSERT_TRUE(driveUntil(0.5, 0.0, [&] { return odom().twist.twist.linear.x > 0.49; }, 5.0));
  driveUntil(0.5, 0.0, [] { return false; }, 0.5);
  const ros::WallTime last = ros::WallTime::now();
  publish(0.5, 0.0);
  // Still driving shortly before the timeout: the watchdog waits for cmd_timeout.
  ros::WallDuration(options_.cmd_timeout - 0.1).sleep();
  EXPECT_GT(odom().twist.twist.linear.x, 0.45);
  ASSERT_TRUE(waitFor([&] { return atRest(); }, 3.0));
  const double stopped = (ros::WallTime::now() - last).toSec();
  const double allowed = options_.cmd_timeout + 0.5 / options_.max_linear_acceleration + 0.15;
  std::printf("[ figures  ] wheels at rest %.3f s after the last cmd_vel (cmd_timeout %.2f s + ramp %.2f s)\n",
              stopped, options_.cmd_timeout, 0.5 / options_.max_linear_acceleration);
  EXPECT_LE(stopped, allowed);
  EXPECT_GE(stopped, options_.cmd_timeout + 0.5 * 0.5 / options_.max_linear_acceleration);  // a ramp, not a jolt
  // And the true base stands still.
  const auto t0 = truth();
  ros::WallDuration(0.5).sleep();
  const auto t1 = truth();
  EXPECT_LT(std::hypot(t1.pose.position.x - t0.pose.position.x, t1.pose.position.y - t0.pose.position.y), 1e-4);
}

TEST_F(BaseDriverNode, NanAndOverLimitCommandsAreRejectedOrClamped) {
  waitForDriver();
  geometry_msgs::Twist bad;
  bad.linear.x = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 10; ++i, ros::WallDuration(0.05).sleep()) cmd_pub_.publish(bad);
  bad.linear.x = 0.2;
  bad.angular.z = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 10; ++i, ros::WallDuration(0.05).sleep()) cmd_pub_.publish(bad);
  ros::WallDuration(0.3).sleep();
  EXPECT_TRUE(atRest());
  EXPECT_TRUE(waitFor([&] { return logged(rosgraph_msgs::Log::ERROR, "linear.x = nan"); }, 2.0));
  EXPECT_TRUE(waitFor([&] { return logged(rosgraph_msgs::Log::ERROR, "angular.z = inf"); }, 2.0));
  // Over the limit: clamped to 1 m/s, with an error naming the limit.
  ASSERT_TRUE(driveUntil(5.0, 0.0, [&] { return odom().twist.twist.linear.x > 0.98; }, 5.0));
  driveUntil(5.0, 0.0, [] { return false; }, 0.5);
  EXPECT_LT(odom().twist.twist.linear.x, 1.0 + 0.02);
  EXPECT_TRUE(waitFor([&] { return logged(rosgraph_msgs::Log::ERROR, "exceeds the limit 1 m/s"); }, 2.0));
  ASSERT_TRUE(stopAndSettle());
  // Components a differential drive cannot follow: warned about, the rest is driven.
  geometry_msgs::Twist side;
  side.linear.x = 0.2;
  side.linear.y = 0.3;
  for (int i = 0; i < 20; ++i, ros::WallDuration(0.05).sleep()) cmd_pub_.publish(side);
  EXPECT_NEAR(odom().twist.twist.linear.x, 0.2, 0.02);
  EXPECT_TRUE(waitFor([&] { return logged(rosgraph_msgs::Log::WARN, "cannot follow linear.y = 0.3"); }, 2.0));
  ASSERT_TRUE(stopAndSettle());
  std::string m;
  diagLevel("driver", &m);
  EXPECT_EQ(diagLevel("driver"), diagnostic_msgs::DiagnosticStatus::OK) << m;
}

TEST_F(BaseDriverNode, FaultDeadMotorAndOverTemperatureStopAndRecover) {
  std::string socket;
  ASSERT_TRUE(ros::param::get("~socket", socket));
  snake_base_driver::test::WheelRig rig(socket);
  waitForDriver();
  auto& emu = rig.emulator();
  ASSERT_TRUE(driveUntil(0.3, 0.0, [&] { return odom().twist.twist.linear.x > 0.29; }, 5.0));
  const ros::WallTime t0 = ros::WallTime::now();
  emu.setSilent(2, true);
  publish(0.3, 0.0);
  ASSERT_TRUE(waitFor([&] { return diagLevel("driver") == diagnostic_msgs::DiagnosticStatus::ERROR; }, 1.0));
  const double detected = (ros::WallTime::now() - t0).toSec();
  std::string m;
  diagLevel("driver", &m);
  EXPECT_NE(m.find("motor 2 (right) does not answer"), std::string::npos) << m;
  EXPECT_TRUE(waitFor([&] { return diagLevel("wheel motor 2") == diagnostic_msgs::DiagnosticStatus::ERROR; }, 1.0));
  EXPECT_EQ(emu.motor(1).mode, MotorMode::kStopped);  // 0x81 to the healthy wheel
  driveUntil(0.3, 0.0, [] { return false; }, 0.5);    // ignored while latched
  EXPECT_LT(std::fabs(emu.motor(1).speed), 1e-6);
  EXPECT_FALSE(call("recover", &m));
  EXPECT_NE(m.find("motor 2 (right) does not answer"), std::string::npos) << m;
  emu.setSilent(2, false);
  EXPECT_TRUE(call("recover", &m)) << m;
  EXPECT_TRUE(waitFor([&] { return diagLevel("driver") == diagnostic_msgs::DiagnosticStatus::OK; }, 2.0));
  EXPECT_TRUE(driveUntil(0.3, 0.0, [&] { return odom().twist.twist.linear.x > 0.29; }, 3.0));
  std::printf("[ figures  ] dead wheel motor -> ERROR on /diagnostics after %.1f ms\n", 1e3 * detected);

  emu.setOverTemperature(1, true);
  ASSERT_TRUE(waitFor([&] { return diagLevel("driver") == diagnostic_msgs::DiagnosticStatus::ERROR; }, 1.0));
  diagLevel("driver", &m);
  EXPECT_NE(m.find("motor 1 (left)"), std::string::npos) << m;
  EXPECT_TRUE(waitFor([&] { return std::fabs(emu.motor(2).speed) < 1e-6; }, 1.0));
  EXPECT_FALSE(call("recover", &m));
  emu.setOverTemperature(1, false);
  EXPECT_TRUE(call("recover", &m)) << m;
  // ~stop latches too.
  EXPECT_TRUE(call("stop", &m)) << m;
  EXPECT_TRUE(waitFor([&] { return diagLevel("driver") == diagnostic_msgs::DiagnosticStatus::WARN; }, 1.0));
  EXPECT_TRUE(call("recover", &m)) << m;
  EXPECT_TRUE(driveUntil(0.3, 0.0, [&] { return odom().twist.twist.linear.x > 0.29; }, 3.0));
  publish(0.0, 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_base_driver_node");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
