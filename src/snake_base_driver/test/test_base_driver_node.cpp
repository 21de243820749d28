// rostests of the base_driver node, one behaviour per .test file (selected by --gtest_filter):
//  base_driver_drive.test   1 m forward and a quarter turn against sim_base_plant: odom agrees with the true pose
//                           (sim/base_pose) at the same instant within the covariance the driver publishes, and the
//                           true base stops within the distance the acceleration limit allows; tf and joint_states
//                           agree;
//  base_driver_timeout.test cmd_vel stops: the watchdog starts the ramp cmd_timeout after the last command, not
//                           before, and the true base ramps to rest;
//  base_driver_nan.test     NaN / inf / over-limit / non-planar cmd_vel: rejected or clamped, named on /rosout; the
//                           true base does not move on a rejected command nor exceed the limit;
//  base_driver_bad_config.test  the node as a process with an unknown key, a mistyped or out-of-range value, a
//                           missing, mistyped or unknown parameter: exit status 1 and a line naming file and key;
//  base_driver_fault.test   the test hosts the wheel drive emulators: a dead motor and an over-temperature stop
//                           both wheels, ERROR on /diagnostics, ~recover refuses until the fault is gone.
//
// Outcomes are decided by state: the simulator's truth (sim/base_pose, the emulators' motors) against the driver's
// stamped odometry, paired by their stamps; waits wait for a state, with timeouts that only bound a hang.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/JointState.h>
#include <snake_base_driver/options.h>
#include <snake_common/joint_state.h>
#include <std_srvs/Trigger.h>
#include <sys/wait.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <thread>
#include <tuple>
#include <vector>

#include "base_rig.h"

namespace {

using snake_base_driver::BaseDriverOptions;
using snake_sim::can::MotorMode;

double yawOf(const geometry_msgs::Pose& p) {
  Eigen::Isometry3d t;
  tf2::fromMsg(p, t);
  return std::atan2(t.linear()(1, 0), t.linear()(0, 0));
}

// One stamped planar pose.
struct Stamped2D {
  double t = 0.0;  ///< s, ROS time
  double x = 0.0, y = 0.0, yaw = 0.0;
};

// One odom message, reduced.
struct OdomSample {
  Stamped2D pose;
  double v = 0.0, omega = 0.0;
  double var_pos = 0.0, var_yaw = 0.0;  ///< x + y variance, yaw variance
};

class BaseDriverNode : public ::testing::Test {
 protected:
  BaseDriverNode()
      : options_(snake_base_driver::loadBaseDriverOptions(SNAKE_BASE_DRIVER_YAML, SNAKE_BASE_YAML)),
        listener_(buffer_) {
    cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
    odom_sub_ = nh_.subscribe("odom", 1000, &BaseDriverNode::onOdom, this);
    truth_sub_ = nh_.subscribe("sim/base_pose", 1000, &BaseDriverNode::onTruth, this);
    js_sub_ = nh_.subscribe("joint_states", 100, &BaseDriverNode::onJointState, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 100, &BaseDriverNode::onDiagnostics, this);
    log_sub_ = nh_.subscribe("/rosout", 1000, &BaseDriverNode::onLog, this);
  }
  ~BaseDriverNode() override {
    // Callbacks run on the spinner's threads: end the subscriptions (waiting for a callback under way) before the
    // members they write go.
    for (ros::Subscriber* s : {&odom_sub_, &truth_sub_, &js_sub_, &diag_sub_, &log_sub_}) s->shutdown();
  }

  void onOdom(const nav_msgs::Odometry::ConstPtr& m) {
    OdomSample o;
    o.pose = {m->header.stamp.toSec(), m->pose.pose.position.x, m->pose.pose.position.y, yawOf(m->pose.pose)};
    o.v = m->twist.twist.linear.x;
    o.omega = m->twist.twist.angular.z;
    o.var_pos = m->pose.covariance[0] + m->pose.covariance[7];
    o.var_yaw = m->pose.covariance[35];
    std::lock_guard<std::mutex> lock(mutex_);
    odom_msg_ = *m;
    odom_.push_back(o);
  }
  void onTruth(const geometry_msgs::PoseStamped::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    Stamped2D p{m->header.stamp.toSec(), m->pose.position.x, m->pose.position.y, yawOf(m->pose)};
    if (!truth_.empty()) p.yaw = truth_.back().yaw + std::remainder(p.yaw - truth_.back().yaw, 2 * M_PI);  // unwrap
    truth_.push_back(p);
  }
  void onJointState(const sensor_msgs::JointState::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    js_ = *m;
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    const ros::WallTime now = ros::WallTime::now();
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : m->status) {
      const auto it = diag_.find(s.name);
      if (it == diag_.end() || it->second.level != s.level) diag_changed_[s.name] = now;
      diag_[s.name] = s;
    }
  }
  void onLog(const rosgraph_msgs::Log::ConstPtr& m) {
    if (m->name != "/base_driver") return;
    std::lock_guard<std::mutex> lock(mutex_);
    logs_.push_back(*m);
  }

  size_t odomCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return odom_.size();
  }
  size_t truthCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return truth_.size();
  }
  OdomSample lastOdom() {
    std::lock_guard<std::mutex> lock(mutex_);
    return odom_.empty() ? OdomSample() : odom_.back();
  }
  std::vector<OdomSample> odomSince(double t) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<OdomSample> out;
    for (const auto& o : odom_)
      if (o.pose.t >= t) out.push_back(o);
    return out;
  }
  std::vector<Stamped2D> truthHistory() {
    std::lock_guard<std::mutex> lock(mutex_);
    return truth_;
  }
  // The true pose at @p t, interpolated between the samples around it; false outside the history.
  static bool truthAt(const std::vector<Stamped2D>& h, double t, Stamped2D* out) {
    const auto it = std::lower_bound(h.begin(), h.end(), t, [](const Stamped2D& p, double v) { return p.t < v; });
    if (it == h.begin() || it == h.end()) return false;
    const Stamped2D& a = *(it - 1);
    const Stamped2D& b = *it;
    const double f = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
    *out = {t, a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), a.yaw + f * (b.yaw - a.yaw)};
    return true;
  }
  // True path length (m) or turned angle (rad, unwrapped) from @p t0 to @p t1.
  static double truthTravel(const std::vector<Stamped2D>& h, double t0, double t1, bool angular) {
    Stamped2D a, b;
    if (!truthAt(h, t0, &a) || !truthAt(h, t1, &b)) return NAN;
    if (angular) return b.yaw - a.yaw;
    double s = 0.0;
    Stamped2D prev = a;
    for (const auto& p : h) {
      if (p.t <= t0 || p.t >= t1) continue;
      s += std::hypot(p.x - prev.x, p.y - prev.y);
      prev = p;
    }
    return s + std::hypot(b.x - prev.x, b.y - prev.y);
  }

  bool waitFor(const std::function<bool()>& done, double timeout) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && ros::WallTime::now() < end) {
      if (done()) return true;
      ros::WallDuration(0.005).sleep();
    }
    return done();
  }
  void waitForDriver(bool with_truth = true) {
    ASSERT_TRUE(waitFor([&] { return odomCount() > 10 && cmd_pub_.getNumSubscribers() > 0; }, 30.0))
        << "no odom from base_driver";
    if (with_truth) {
      ASSERT_TRUE(waitFor([&] { return truthCount() > 10; }, 10.0)) << "no sim/base_pose";
    }
  }
  void publish(double v, double omega) {
    geometry_msgs::Twist t;
    t.linear.x = v;
    t.angular.z = omega;
    cmd_pub_.publish(t);
  }
  // @p t as cmd_vel at 20 Hz until done() or the timeout.
  bool publishUntil(const geometry_msgs::Twist& t, const std::function<bool()>& done, double timeout) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && ros::WallTime::now() < end && !done()) {
      cmd_pub_.publish(t);
      ros::WallDuration(0.05).sleep();
    }
    return done();
  }
  bool driveUntil(double v, double omega, const std::function<bool()>& done, double timeout) {
    geometry_msgs::Twist t;
    t.linear.x = v;
    t.angular.z = omega;
    return publishUntil(t, done, timeout);
  }
  // The last @p n odom messages all satisfy @p pred.
  bool lastOdomAll(size_t n, const std::function<bool(const OdomSample&)>& pred) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (odom_.size() < n) return false;
    return std::all_of(odom_.end() - n, odom_.end(), pred);
  }
  // At rest, by state: the true pose has not changed over its last 20 samples (0.2 s at 100 Hz), the driver's last
  // 5 odom messages report standing wheels, the newest of them was taken inside that still window, and a truth
  // sample follows it (so the truth at its stamp is known).
  bool atRest() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (truth_.size() < 20 || odom_.size() < 5) return false;
    const Stamped2D& last = truth_.back();
    for (auto it = truth_.end() - 20; it != truth_.end(); ++it)
      if (std::hypot(it->x - last.x, it->y - last.y) > 1e-5 || std::fabs(it->yaw - last.yaw) > 1e-5) return false;
    for (auto it = odom_.end() - 5; it != odom_.end(); ++it)
      if (std::fabs(it->v) > 1e-3 || std::fabs(it->omega) > 1e-3) return false;
    return odom_.back().pose.t > (truth_.end() - 20)->t && last.t > odom_.back().pose.t;
  }
  // Commands zero at 20 Hz until the base is at rest (a lost message cannot leave it to the watchdog).
  bool stopAndSettle() {
    return driveUntil(
        0.0, 0.0, [&] { return atRest(); }, 10.0);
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
  int diagLevel(const std::string& name, std::string* message = nullptr, const std::string& key = "",
                std::string* value = nullptr) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = diag_.find("base_driver: " + name);
    if (it == diag_.end()) return -1;
    if (message) *message = it->second.message;
    for (const auto& kv : it->second.values)
      if (value && kv.key == key) *value = kv.value;
    return it->second.level;
  }
  // The value of @p key in the status @p name; "" if absent.
  std::string diagValue(const std::string& name, const std::string& key) {
    std::string v;
    diagLevel(name, nullptr, key, &v);
    return v;
  }
  // When the status @p name last changed its level, as received here (wall clock); zero if never seen.
  ros::WallTime diagChangedAt(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = diag_changed_.find("base_driver: " + name);
    return it == diag_changed_.end() ? ros::WallTime() : it->second;
  }
  bool logged(uint8_t level, const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& l : logs_)
      if (l.level == level && l.msg.find(text) != std::string::npos) return true;
    return false;
  }

  // At rest: the latest odometry against the truth at its stamp. The position and yaw errors must lie within 3
  // sigma of the published covariance (plus the encoder floor); the covariance itself must stay small enough that
  // the check means something.
  void expectOdomMatchesTruth(const char* what, double max_sigma) {
    const OdomSample o = lastOdom();
    Stamped2D t;
    ASSERT_TRUE(truthAt(truthHistory(), o.pose.t, &t)) << what << ": no truth around the odom stamp";
    const double e = std::hypot(o.pose.x - t.x, o.pose.y - t.y);
    const double eyaw = std::remainder(o.pose.yaw - t.yaw, 2 * M_PI);
    const double sigma_pos = std::sqrt(o.var_pos);
    const double sigma_yaw = std::sqrt(o.var_yaw);
    std::printf(
        "[ figures  ] %s: odom (%.4f, %.4f, %.4f) truth (%.4f, %.4f, %.4f) at the same stamp: error %.2f mm "
        "(3 sigma %.2f mm), yaw %.3f deg (3 sigma %.3f deg)\n",
        what, o.pose.x, o.pose.y, o.pose.yaw, t.x, t.y, t.yaw, 1e3 * e, 3e3 * sigma_pos, eyaw * 180 / M_PI,
        3 * sigma_yaw * 180 / M_PI);
    EXPECT_LE(e, 3.0 * sigma_pos + 0.002) << what;
    EXPECT_LE(std::fabs(eyaw), 3.0 * sigma_yaw + 0.002) << what;
    EXPECT_GT(sigma_pos, 0.0) << what;
    EXPECT_LT(sigma_pos, max_sigma) << what;
  }

  // In motion: every odom message since @p t0 against the truth at its stamp. The odometry is stamped with the
  // instant of its encoder readings, the truth with that of the true angles: what separates them is the slip the
  // covariance models and a stamp skew of a few milliseconds (replies arrive within the exchange, <= 1 ms at the
  // round trips measured). 95 % of the pairs must lie within 3 sigma + 2 mm + |v| * 5 ms; the worst is reported.
  void expectOdomTracksTruth(const char* what, double t0) {
    const auto truth = truthHistory();
    size_t n = 0, within = 0;
    double worst = 0.0;
    for (const auto& o : odomSince(t0)) {
      Stamped2D t;
      if (!truthAt(truth, o.pose.t, &t)) continue;
      const double e = std::hypot(o.pose.x - t.x, o.pose.y - t.y);
      const double allowed = 3.0 * std::sqrt(o.var_pos) + 0.002 + std::fabs(o.v) * 0.005;
      ++n;
      within += e <= allowed ? 1 : 0;
      worst = std::max(worst, e);
    }
    std::printf(
        "[ figures  ] %s: %zu odom messages against the truth at their stamps: %.1f %% within the allowance, "
        "worst %.2f mm\n",
        what, n, n ? 100.0 * within / n : 0.0, 1e3 * worst);
    ASSERT_GT(n, 20u) << what;
    EXPECT_GE(static_cast<double>(within), 0.95 * n) << what;
  }

  // The stop after (v0 or omega0 at t_cmd): where the driver's measured twist (the motors' reported speed, no slip
  // noise) first falls clearly below the cruise, the ramp began (v0 - v) / a earlier. From there the TRUE base
  // travels v0^2 / (2 a) to rest when it decelerates at the limit a: more would be a weaker ramp, less a harder
  // one (or a jolt). Allowance: 10 % (slip, the motors' lag behind the ramp) plus 3 mm or 0.005 rad.
  // @return the time from t_cmd to the start of the ramp, s
  double expectStopWithinTheAccelerationLimit(const char* what, double t_cmd, bool angular) {
    const double a = angular ? options_.max_angular_acceleration : options_.max_linear_acceleration;
    const auto odom = odomSince(t_cmd - 0.2);
    double cruise = 0.0;
    int cruise_n = 0;
    for (const auto& o : odom)
      if (o.pose.t < t_cmd) {
        cruise += angular ? o.omega : o.v;
        ++cruise_n;
      }
    EXPECT_GT(cruise_n, 0) << what;
    cruise /= std::max(1, cruise_n);
    double t_ramp = NAN;
    for (const auto& o : odom) {
      const double s = angular ? o.omega : o.v;
      if (o.pose.t >= t_cmd && s < cruise - 0.05) {
        t_ramp = o.pose.t - (cruise - s) / a;
        break;
      }
    }
    EXPECT_TRUE(std::isfinite(t_ramp)) << what << ": no deceleration in the odometry";
    const auto truth = truthHistory();
    const double travel = truthTravel(truth, t_ramp, truth.back().t, angular);
    const double ideal = cruise * cruise / (2.0 * a);
    const double tolerance = 0.1 * ideal + (angular ? 0.005 : 0.003);
    std::printf(
        "[ figures  ] %s: cruise %.3f, ramp started %.1f ms after the command, true stop %.4f from the ramp's "
        "start (at the limit %.4f +- %.4f)\n",
        what, cruise, 1e3 * (t_ramp - t_cmd), travel, ideal, tolerance);
    EXPECT_NEAR(travel, ideal, tolerance) << what;
    return t_ramp - t_cmd;
  }

  // Seconds from a fault's injection to the healthy wheel's stop (its emulator in kStopped: the driver's 0x81) and
  // to the driver's ERROR on /diagnostics (its receipt here).
  struct FaultTimings {
    double stop_s = NAN, error_s = NAN;
  };
  // Injects a fault while commands keep coming at 20 Hz from another thread; waits, polling every 1 ms, for the
  // healthy wheel (motor @p healthy_id) to be stopped and for ERROR on /diagnostics.
  FaultTimings injectFault(const std::function<void()>& inject, snake_sim::can::MotorEmulator& emu, int healthy_id) {
    FaultTimings f;
    EXPECT_NE(emu.motor(healthy_id).mode, MotorMode::kStopped);
    std::atomic<bool> streaming{true};
    std::thread stream([&] {
      while (streaming && ros::ok()) {
        publish(0.3, 0.0);
        ros::WallDuration(0.05).sleep();
      }
    });
    const ros::WallTime t0 = ros::WallTime::now();
    inject();
    const ros::WallTime end = t0 + ros::WallDuration(5.0);
    bool error = false;
    while (ros::WallTime::now() < end && (!std::isfinite(f.stop_s) || !error)) {
      if (!std::isfinite(f.stop_s) && emu.motor(healthy_id).mode == MotorMode::kStopped)
        f.stop_s = (ros::WallTime::now() - t0).toSec();
      if (!error && diagLevel("driver") == diagnostic_msgs::DiagnosticStatus::ERROR) {
        error = true;
        f.error_s = (diagChangedAt("driver") - t0).toSec();
      }
      ros::WallDuration(0.001).sleep();
    }
    streaming = false;
    stream.join();
    EXPECT_TRUE(std::isfinite(f.stop_s)) << "the healthy wheel (motor " << healthy_id << ") was not stopped";
    EXPECT_TRUE(error) << "no ERROR on /diagnostics";
    return f;
  }

  ros::NodeHandle nh_;
  BaseDriverOptions options_;
  tf2_ros::Buffer buffer_;
  tf2_ros::TransformListener listener_;
  ros::Publisher cmd_pub_;
  std::mutex mutex_;
  nav_msgs::Odometry odom_msg_;
  std::vector<OdomSample> odom_;
  std::vector<Stamped2D> truth_;
  sensor_msgs::JointState js_;
  std::map<std::string, diagnostic_msgs::DiagnosticStatus> diag_;
  std::map<std::string, ros::WallTime> diag_changed_;  ///< when each status last changed its level (receipt)
  std::vector<rosgraph_msgs::Log> logs_;
  // Last: destroyed (unsubscribed) first.
  ros::Subscriber odom_sub_, truth_sub_, js_sub_, diag_sub_, log_sub_;
};

TEST_F(BaseDriverNode, DriveForwardAndTurnOdometryAgreesWithTruth) {
  waitForDriver();
  // About 1 m forward at 0.5 m/s: the command stops 0.125 m early (the ramp to rest at 1 m/s^2); where exactly the
  // base ends is the test loop's timing and not checked; how it stops is.
  const double t_start = ros::Time::now().toSec();
  ASSERT_TRUE(driveUntil(
      0.5, 0.0, [&] { return lastOdom().pose.x >= 0.875; }, 10.0));
  const double t_stop = ros::Time::now().toSec();
  ASSERT_TRUE(stopAndSettle());
  expectOdomTracksTruth("1 m forward, in motion", t_start);
  const double latency = expectStopWithinTheAccelerationLimit("1 m forward", t_stop, false);
  EXPECT_GE(latency, -0.01);                 // not before the command was sent
  EXPECT_LE(latency, options_.cmd_timeout);  // at the latest the watchdog's
  expectOdomMatchesTruth("1 m forward", 0.01);
  // The wheel joints, named by base.yaml, rolled the distance the odometry went.
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto wheels = snake_common::positionsByName(js_, {options_.left_joint, options_.right_joint});
    EXPECT_NEAR(0.5 * (wheels[0] + wheels[1]) * options_.wheel_radius, odom_.back().pose.x, 2e-3);
  }
  // A quarter turn on the spot at 0.5 rad/s (0.083 rad of ramp to rest at 1.5 rad/s^2).
  const double yaw0 = lastOdom().pose.yaw;
  auto turned = [&] { return std::remainder(lastOdom().pose.yaw - yaw0, 2 * M_PI); };
  const double t_turn = ros::Time::now().toSec();
  ASSERT_TRUE(driveUntil(
      0.0, 0.5, [&] { return turned() >= M_PI / 2 - 0.083; }, 10.0));
  const double t_turn_stop = ros::Time::now().toSec();
  ASSERT_TRUE(stopAndSettle());
  expectOdomTracksTruth("quarter turn, in motion", t_turn);
  expectStopWithinTheAccelerationLimit("quarter turn", t_turn_stop, true);
  // Where the turn ends is the test loop's timing, as the forward stop's: the odometry held the command to the
  // threshold, and agrees with the true yaw (below).
  EXPECT_GE(turned(), M_PI / 2 - 0.083);
  expectOdomMatchesTruth("then a quarter turn", 0.02);
  // tf odom -> base_link is the odometry.
  std::string err;
  ASSERT_TRUE(buffer_.canTransform("odom", "base_link", ros::Time(0), ros::Duration(2.0), &err)) << err;
  const auto tf = buffer_.lookupTransform("odom", "base_link", ros::Time(0));
  EXPECT_NEAR(tf.transform.translation.x, lastOdom().pose.x, 1e-4);
  EXPECT_NEAR(tf.transform.translation.y, lastOdom().pose.y, 1e-4);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_EQ(odom_msg_.child_frame_id, options_.base_frame);
    EXPECT_EQ(odom_msg_.header.frame_id, options_.odom_frame);
  }
  EXPECT_EQ(diagLevel("driver"), diagnostic_msgs::DiagnosticStatus::OK);
  EXPECT_EQ(diagLevel("wheel motor 1"), diagnostic_msgs::DiagnosticStatus::OK);
  EXPECT_EQ(diagLevel("wheel motor 2"), diagnostic_msgs::DiagnosticStatus::OK);
  EXPECT_EQ(diagLevel("bus"), diagnostic_msgs::DiagnosticStatus::OK);
  // The control loop's cycle statistics (snake_common::FixedRateLoop) are on /diagnostics: the cycles count up, and
  // with absolute deadlines the mean period is the configured one.
  const long cycles0 = std::atol(diagValue("bus", "cycles").c_str());
  ASSERT_TRUE(waitFor([&] { return std::atol(diagValue("bus", "cycles").c_str()) > cycles0; }, 5.0));
  double period_mean = NAN, period_p99 = NAN, period_max = NAN;
  ASSERT_EQ(std::sscanf(diagValue("bus", "period mean / p99 / max (ms)").c_str(), "%lf / %lf / %lf", &period_mean,
                        &period_p99, &period_max),
            3);
  EXPECT_NEAR(period_mean, 1e3 / options_.cycle_rate, 0.02e3 / options_.cycle_rate);
  for (const char* key :
       {"overruns", "real-time control thread", "cycle busy mean / p99 / max (ms)",
        "wake-up lateness mean / p99 / max (ms)", "round trip mean / p99 / max (ms)", "period histogram"})
    EXPECT_FALSE(diagValue("bus", key).empty()) << key;
  std::printf(
      "[ figures  ] cycle statistics on /diagnostics after the drive: %s cycles, %s overruns, real-time %s; period "
      "%s ms; busy %s ms; wake-up lateness %s ms; round trip %s ms; replies missed %s (driver late %s)\n",
      diagValue("bus", "cycles").c_str(), diagValue("bus", "overruns").c_str(),
      diagValue("bus", "real-time control thread").c_str(), diagValue("bus", "period mean / p99 / max (ms)").c_str(),
      diagValue("bus", "cycle busy mean / p99 / max (ms)").c_str(),
      diagValue("bus", "wake-up lateness mean / p99 / max (ms)").c_str(),
      diagValue("bus", "round trip mean / p99 / max (ms)").c_str(), diagValue("bus", "replies missed").c_str(),
      diagValue("bus", "replies missed, driver late").c_str());
}

TEST_F(BaseDriverNode, TimeoutStopsTheWheels) {
  waitForDriver();
  ASSERT_TRUE(driveUntil(
      0.5, 0.0, [&] { return lastOdomAll(10, [](const OdomSample& o) { return o.v > 0.49; }); }, 10.0));
  const double last = ros::Time::now().toSec();
  publish(0.5, 0.0);  // the last command
  ASSERT_TRUE(waitFor([&] { return atRest(); }, 10.0));
  // The watchdog starts the ramp cmd_timeout after the driver got the last command: not before the command was
  // sent plus cmd_timeout (less the 20 ms the ramp's start is read within), and not much after (the command's
  // delivery and a cycle).
  const double latency = expectStopWithinTheAccelerationLimit("watchdog", last, false);
  std::printf("[ figures  ] the watchdog's ramp started %.3f s after the last cmd_vel (cmd_timeout %.2f s)\n", latency,
              options_.cmd_timeout);
  EXPECT_GE(latency, options_.cmd_timeout - 0.02);
  EXPECT_LE(latency, options_.cmd_timeout + 0.15);
  // Until then the true base kept going at the commanded speed.
  const auto truth = truthHistory();
  const double before =
      truthTravel(truth, last + options_.cmd_timeout - 0.15, last + options_.cmd_timeout - 0.05, false);
  EXPECT_NEAR(before / 0.1, 0.5, 0.05);
  // And it stands still.
  const size_t n = truthCount();
  ASSERT_TRUE(waitFor([&] { return truthCount() >= n + 50 && atRest(); }, 10.0));
  EXPECT_EQ(diagLevel("driver"), diagnostic_msgs::DiagnosticStatus::OK);
}

TEST_F(BaseDriverNode, NanAndOverLimitCommandsAreRejectedOrClamped) {
  waitForDriver();
  ASSERT_TRUE(waitFor([&] { return atRest(); }, 10.0));
  const Stamped2D rest0 = truthHistory().back();
  geometry_msgs::Twist bad;
  bad.linear.x = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(publishUntil(
      bad, [&] { return logged(rosgraph_msgs::Log::ERROR, "linear.x: nan"); }, 10.0));
  bad.linear.x = 0.2;
  bad.angular.z = std::numeric_limits<double>::infinity();
  const size_t odom_n = odomCount();
  ASSERT_TRUE(publishUntil(
      bad, [&] { return logged(rosgraph_msgs::Log::ERROR, "angular.z: inf") && odomCount() > odom_n + 20; }, 10.0));
  // Rejected commands moved nothing: the true base stands where it stood (the driver had 20 odom cycles to act).
  ASSERT_TRUE(waitFor([&] { return atRest(); }, 10.0));
  const Stamped2D rest1 = truthHistory().back();
  EXPECT_LT(std::hypot(rest1.x - rest0.x, rest1.y - rest0.y), 1e-4);
  // Over the limit: clamped to 1 m/s, with an error naming the limit; neither the reported nor the true speed goes
  // above it while cruising at the clamp (20 odom messages at > 0.98 m/s).
  const double t_fast = ros::Time::now().toSec();
  ASSERT_TRUE(driveUntil(
      5.0, 0.0, [&] { return lastOdomAll(20, [](const OdomSample& o) { return o.v > 0.98; }); }, 10.0));
  double fastest = 0.0;
  for (const auto& o : odomSince(t_fast)) fastest = std::max(fastest, o.v);
  EXPECT_LE(fastest, options_.max_linear_velocity + 0.01);
  const auto truth = truthHistory();  // its newest sample: still cruising (the command continues)
  const double true_speed = truthTravel(truth, truth.back().t - 0.2, truth.back().t, false) / 0.2;
  EXPECT_NEAR(true_speed, options_.max_linear_velocity, 0.05 * options_.max_linear_velocity);  // 2 % wheel slip
  EXPECT_TRUE(waitFor([&] { return logged(rosgraph_msgs::Log::ERROR, "exceeds the limit 1 m/s"); }, 2.0));
  ASSERT_TRUE(stopAndSettle());
  // Components a differential drive cannot follow: warned about, the rest is driven.
  geometry_msgs::Twist side;
  side.linear.x = 0.2;
  side.linear.y = 0.3;
  ASSERT_TRUE(publishUntil(
      side, [&] { return lastOdomAll(10, [](const OdomSample& o) { return std::fabs(o.v - 0.2) < 0.01; }); }, 10.0));
  EXPECT_TRUE(waitFor([&] { return logged(rosgraph_msgs::Log::WARN, "cannot follow linear.y = 0.3"); }, 2.0));
  ASSERT_TRUE(stopAndSettle());
  std::string m;
  EXPECT_EQ(diagLevel("driver", &m), diagnostic_msgs::DiagnosticStatus::OK) << m;
}

TEST_F(BaseDriverNode, FaultDeadMotorAndOverTemperatureStopAndRecover) {
  std::string socket;
  ASSERT_TRUE(ros::param::get("~socket", socket));
  snake_base_driver::test::WheelRig rig(socket);
  waitForDriver(false);
  auto& emu = rig.emulator();
  auto cruising = [&] { return lastOdomAll(5, [](const OdomSample& o) { return o.v > 0.29; }); };
  ASSERT_TRUE(driveUntil(0.3, 0.0, cruising, 10.0));
  const FaultTimings dead = injectFault([&] { emu.setSilent(2, true); }, emu, 1);
  std::string m, code;
  diagLevel("driver", &m, "fault code", &code);
  EXPECT_NE(m.find("motor 2 (right): does not answer"), std::string::npos) << m;
  EXPECT_EQ(code, "no_reply");
  EXPECT_TRUE(waitFor([&] { return diagLevel("wheel motor 2") == diagnostic_msgs::DiagnosticStatus::ERROR; }, 5.0));
  // Ignored while latched: 20 more odom cycles of commands, the healthy wheel stays stopped.
  const size_t n = odomCount();
  driveUntil(
      0.3, 0.0, [&] { return odomCount() > n + 20; }, 10.0);
  EXPECT_EQ(emu.motor(1).mode, MotorMode::kStopped);
  EXPECT_LT(std::fabs(emu.motor(1).speed), 1e-6);
  EXPECT_FALSE(call("recover", &m));
  EXPECT_NE(m.find("motor 2 (right): does not answer"), std::string::npos) << m;
  emu.setSilent(2, false);
  EXPECT_TRUE(call("recover", &m)) << m;
  EXPECT_TRUE(waitFor([&] { return diagLevel("driver") == diagnostic_msgs::DiagnosticStatus::OK; }, 5.0));
  EXPECT_TRUE(driveUntil(0.3, 0.0, cruising, 10.0));

  const FaultTimings hot = injectFault([&] { emu.setOverTemperature(1, true); }, emu, 2);
  diagLevel("driver", &m, "fault code", &code);
  EXPECT_NE(m.find("motor 1 (left)"), std::string::npos) << m;
  EXPECT_EQ(code, "device");
  EXPECT_TRUE(waitFor([&] { return std::fabs(emu.motor(2).speed) < 1e-6; }, 5.0));
  EXPECT_FALSE(call("recover", &m));
  EXPECT_NE(m.find("motor 1 (left)"), std::string::npos) << m;
  emu.setOverTemperature(1, false);
  EXPECT_TRUE(call("recover", &m)) << m;
  // ~stop latches too.
  EXPECT_TRUE(call("stop", &m)) << m;
  EXPECT_TRUE(waitFor([&] { return diagLevel("driver") == diagnostic_msgs::DiagnosticStatus::WARN; }, 5.0));
  EXPECT_TRUE(call("recover", &m)) << m;
  EXPECT_TRUE(driveUntil(0.3, 0.0, cruising, 10.0));
  publish(0.0, 0.0);
  // Measured, not decided: the decision is the state (0x81 reached the healthy wheel, ERROR came); the core test
  // counts the cycles to the fault. Wall clock from the injection, polled every 1 ms.
  std::printf(
      "[ figures  ] dead wheel motor: healthy wheel stopped (0x81) after %.1f ms, ERROR on /diagnostics after %.1f "
      "ms (max_missed_cycles %d at %.0f Hz)\n",
      1e3 * dead.stop_s, 1e3 * dead.error_s, options_.max_missed_cycles, options_.cycle_rate);
  std::printf(
      "[ figures  ] over-temperature: healthy wheel stopped (0x81) after %.1f ms, ERROR on /diagnostics after "
      "%.1f ms\n",
      1e3 * hot.stop_s, 1e3 * hot.error_s);
}

// Run as a process beside the test (the master is rostest's): an unusable configuration or parameter stops the
// node at once with exit status 1 and one line naming the file and key, or the parameter.
TEST_F(BaseDriverNode, InvalidConfigurationExitsNamingTheKey) {
  int instance = 0;  // _param:= values stay on the master: a fresh node name per run
  const auto run = [&instance](const std::string& args) {
    const std::string cmd =
        std::string(BASE_DRIVER_EXE) + " __name:=base_driver_bad_" + std::to_string(++instance) + " " + args + " 2>&1";
    FILE* p = ::popen(cmd.c_str(), "r");
    std::string out;
    char line[512];
    while (p && std::fgets(line, sizeof(line), p)) out += line;
    const int status = p ? ::pclose(p) : -1;
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, out);
  };
  const std::string tag = std::to_string(::getpid());
  const auto write = [&](const std::string& source, const std::string& name,
                         const std::function<void(YAML::Node&)>& edit) {
    YAML::Node n = YAML::LoadFile(source);
    edit(n);
    const std::string path = "/tmp/test_base_driver_node_" + name + "_" + tag + ".yaml";
    std::ofstream(path) << n;
    return path;
  };
  const std::string good =
      std::string("_driver_config:=") + SNAKE_BASE_DRIVER_YAML + " _base_config:=" + SNAKE_BASE_YAML;
  // An unknown key in base_driver.yaml.
  const std::string unknown =
      write(SNAKE_BASE_DRIVER_YAML, "unknown", [](YAML::Node& n) { n["base_driver"]["limits"]["max_jerk"] = 3.0; });
  auto [code, out] = run("_driver_config:=" + unknown + " _base_config:=" + SNAKE_BASE_YAML);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find(unknown), std::string::npos) << out;
  EXPECT_NE(out.find("base_driver.limits.max_jerk"), std::string::npos) << out;
  // A value of the wrong type in base.yaml.
  const std::string typed =
      write(SNAKE_BASE_YAML, "typed", [](YAML::Node& n) { n["base"]["wheels"]["radius"] = "big"; });
  std::tie(code, out) = run(std::string("_driver_config:=") + SNAKE_BASE_DRIVER_YAML + " _base_config:=" + typed);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find(typed), std::string::npos) << out;
  EXPECT_NE(out.find("base.wheels.radius"), std::string::npos) << out;
  // A value out of its range, named in the file it came from.
  const std::string range =
      write(SNAKE_BASE_DRIVER_YAML, "range", [](YAML::Node& n) { n["base_driver"]["cycle_rate_hz"] = 5000.0; });
  std::tie(code, out) = run("_driver_config:=" + range + " _base_config:=" + SNAKE_BASE_YAML);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find(range), std::string::npos) << out;
  EXPECT_NE(out.find("base_driver.cycle_rate_hz"), std::string::npos) << out;
  // Parameters: missing, of the wrong type, unknown.
  std::tie(code, out) = run(std::string("_base_config:=") + SNAKE_BASE_YAML);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("~driver_config"), std::string::npos) << out;
  std::tie(code, out) = run(good + " _publish_rate:=fast");
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("~publish_rate"), std::string::npos) << out;
  std::tie(code, out) = run(good + " _publish_hz:=10.0");
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("~publish_hz"), std::string::npos) << out;
  for (const auto& f : {unknown, typed, range}) std::remove(f.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_base_driver_node");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
