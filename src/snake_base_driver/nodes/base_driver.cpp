// base_driver node: a thin ROS adapter around BaseDriverCore (see driver_core.h for the behaviour).
//
// Parameters: ~driver_config (config/base_driver.yaml), ~base_config (config/base.yaml), ~bus_uri (overrides the
// file), ~publish_tf (default true), ~publish_rate (Hz, default 50; odom, tf, joint_states).
// Topics: cmd_vel (geometry_msgs/Twist, in), odom (nav_msgs/Odometry), tf odom -> base_link, joint_states (the two
// wheel joints), /diagnostics.  Services: ~stop, ~recover (std_srvs/Trigger).
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <snake_base_driver/conversions.h>
#include <snake_base_driver/driver_core.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace snake_base_driver {

class BaseDriverNode {
 public:
  BaseDriverNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

  /** @brief Loads the options, opens the bus (retrying until it exists) and starts the core. */
  bool init() {
    std::string driver_config, base_config;
    if (!pnh_.getParam("driver_config", driver_config) || !pnh_.getParam("base_config", base_config)) {
      ROS_FATAL("base_driver: parameters ~driver_config and ~base_config (YAML paths) are required");
      return false;
    }
    try {
      options_ = loadBaseDriverOptions(driver_config, base_config);
      pnh_.param("bus_uri", options_.bus_uri, options_.bus_uri);
      options_.validate();
    } catch (const OptionsError& e) {
      ROS_FATAL("base_driver: %s", e.what());
      return false;
    }
    pnh_.param("publish_tf", publish_tf_, true);
    double publish_rate = 50.0;
    pnh_.param("publish_rate", publish_rate, publish_rate);
    if (!std::isfinite(publish_rate) || publish_rate <= 0.0 || publish_rate > options_.cycle_rate) {
      ROS_FATAL("base_driver: ~publish_rate %g must be in (0, cycle_rate = %g] Hz", publish_rate, options_.cycle_rate);
      return false;
    }
    // Every publish_every-th cycle: the control loop runs at cycle_rate, the topics need less (tf listeners pay).
    publish_every_ = std::max<uint64_t>(1, static_cast<uint64_t>(std::lround(options_.cycle_rate / publish_rate)));
    std::unique_ptr<snake_can::CanBus> bus;
    while (ros::ok() && !bus) {
      try {
        bus = snake_can::openCanBus(options_.bus_uri);
      } catch (const snake_can::CanError& e) {
        if (e.status() == snake_can::CanStatus::kInvalidArgument || e.status() == snake_can::CanStatus::kUnsupported) {
          ROS_FATAL("base_driver: cannot use bus %s: %s", options_.bus_uri.c_str(), e.what());
          return false;
        }
        ROS_WARN_THROTTLE(5.0, "base_driver: bus %s not available yet (%s); retrying", options_.bus_uri.c_str(),
                          e.what());
        ros::WallDuration(0.2).sleep();
      }
    }
    if (!bus) return false;
    core_ = std::make_unique<BaseDriverCore>(options_, std::move(bus));

    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
    joint_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 10);
    // odom, tf and joint_states at ~publish_rate, once both motors' angles are anchored.
    core_->setCycleCallback([this](const Snapshot& s) {
      if (!s.odometry_valid || s.cycle % publish_every_ != 0) return;
      const ros::Time stamp = ros::Time::now();
      odom_pub_.publish(toOdometry(s, options_, stamp));
      joint_pub_.publish(toJointState(s, options_, stamp));
      if (publish_tf_) tf_.sendTransform(toTransform(s, options_, stamp));
    });
    core_->start();
    cmd_sub_ = nh_.subscribe("cmd_vel", 10, &BaseDriverNode::onCmdVel, this);
    services_.push_back(pnh_.advertiseService("stop", &BaseDriverNode::onStop, this));
    services_.push_back(pnh_.advertiseService("recover", &BaseDriverNode::onRecover, this));

    updater_.setHardwareID(options_.bus_uri);
    updater_.add("driver", this, &BaseDriverNode::diagnoseDriver);
    updater_.add("bus", this, &BaseDriverNode::diagnoseBus);
    for (int i = 0; i < kWheels; ++i)
      updater_.add("wheel motor " + std::to_string(i == kLeft ? options_.left.id : options_.right.id),
                   [this, i](diagnostic_updater::DiagnosticStatusWrapper& st) { diagnoseMotor(i, st); });
    diag_timer_ = nh_.createWallTimer(ros::WallDuration(0.1), [this](const ros::WallTimerEvent&) {
      const Snapshot s = core_->snapshot();
      if (s.state != last_state_) updater_.force_update();  // a new fault is published at once
      else updater_.update();
      last_state_ = s.state;
    });
    ROS_INFO("base_driver: wheel drives %d (left%s) and %d (right%s) on %s at %.0f Hz; cmd_timeout %.2f s",
             options_.left.id, options_.left.mirrored ? ", mirrored" : "", options_.right.id,
             options_.right.mirrored ? ", mirrored" : "", options_.bus_uri.c_str(), options_.cycle_rate,
             options_.cmd_timeout);
    return true;
  }

  void shutdown() {
    if (core_) core_->stop();
  }

 private:
  void onCmdVel(const geometry_msgs::Twist::ConstPtr& msg) {
    std::string problem, ignored;
    if (!checkTwist(*msg, &problem, &ignored)) {
      if (throttle(&rejected_log_, problem))
        ROS_ERROR("base_driver: cmd_vel rejected: %s is not finite (ignored; the watchdog keeps counting)",
                  problem.c_str());
      std::string why;
      core_->setVelocity(NAN, NAN, &why);  // counted as rejected
      return;
    }
    if (!ignored.empty() && throttle(&ignored_log_, ignored))
      ROS_WARN("base_driver: cmd_vel: a differential drive cannot follow %s (ignored)", ignored.c_str());
    std::string why;
    const CommandResult r = core_->setVelocity(msg->linear.x, msg->angular.z, &why);
    if (r == CommandResult::kClamped && throttle(&clamped_log_, why))
      ROS_ERROR("base_driver: cmd_vel over the limits: %s", why.c_str());
  }

  /// A log line at most once a second per kind of problem, but at once when the problem changes.
  struct LogThrottle {
    std::string last;
    ros::WallTime at;
  };
  static bool throttle(LogThrottle* t, const std::string& text) {
    const ros::WallTime now = ros::WallTime::now();
    if (text == t->last && (now - t->at).toSec() < 1.0) return false;
    t->last = text;
    t->at = now;
    return true;
  }

  bool trigger(bool ok, const std::string& msg, std_srvs::Trigger::Response& res, const char* what) {
    res.success = ok;
    res.message = msg;
    if (ok) ROS_INFO("base_driver: %s: %s", what, msg.c_str());
    else ROS_ERROR("base_driver: %s: %s", what, msg.c_str());
    return true;
  }
  bool onStop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::string m;
    return trigger(core_->stopMotion(&m), m, res, "stop");
  }
  bool onRecover(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::string m;
    return trigger(core_->recover(&m), m, res, "recover");
  }

  void diagnoseDriver(diagnostic_updater::DiagnosticStatusWrapper& st) {
    const Snapshot s = core_->snapshot();
    using diagnostic_msgs::DiagnosticStatus;
    if (s.state == BaseState::kFault) st.summary(DiagnosticStatus::ERROR, "fault: " + s.fault);
    else if (s.state == BaseState::kStopped) st.summary(DiagnosticStatus::WARN, s.fault + " (call ~recover)");
    else if (s.state == BaseState::kStarting) st.summary(DiagnosticStatus::WARN, s.fault);
    else if (s.watchdog_fired && s.command_age >= 0.0)
      st.summary(DiagnosticStatus::OK, "running, no cmd_vel (stopped by the watchdog)");
    else st.summary(DiagnosticStatus::OK, "running");
    st.add("state", toString(s.state));
    st.add("fault", s.fault);
    st.addf("command age (s)", "%.3f", s.command_age);
    st.add("watchdog fired", s.watchdog_fired);
    st.addf("target (m/s, rad/s)", "%.3f, %.3f", s.target.v, s.target.omega);
    st.addf("commanded (m/s, rad/s)", "%.3f, %.3f", s.commanded.v, s.commanded.omega);
    st.addf("measured (m/s, rad/s)", "%.3f, %.3f", s.measured.v, s.measured.omega);
    st.addf("odometry x, y (m), yaw (rad)", "%.4f, %.4f, %.4f", s.pose.x, s.pose.y, s.pose.yaw);
    st.addf("odometry distance (m)", "%.3f", s.distance);
    st.add("commands rejected", s.commands_rejected);
    st.add("commands clamped", s.commands_clamped);
    st.add("real-time control thread", s.realtime);
  }

  void diagnoseBus(diagnostic_updater::DiagnosticStatusWrapper& st) {
    const Snapshot s = core_->snapshot();
    using diagnostic_msgs::DiagnosticStatus;
    if (s.cycle_rate < 0.9 * options_.cycle_rate) st.summary(DiagnosticStatus::WARN, "command cycle below its rate");
    else if (s.bus_load > 0.9) st.summary(DiagnosticStatus::WARN, "bus load above 90 %");
    else st.summary(DiagnosticStatus::OK, "ok");
    st.add("uri", options_.bus_uri);
    st.addf("cycle rate (Hz)", "%.1f", s.cycle_rate);
    st.addf("bus load (%)", "%.2f", 100.0 * s.bus_load);
    st.addf("round trip p99 (ms)", "%.3f", 1e3 * s.round_trip_p99);
    st.add("frames rejected", s.frames_rejected);
    st.add("replies missed", s.replies_missed);
  }

  void diagnoseMotor(int i, diagnostic_updater::DiagnosticStatusWrapper& st) {
    const Snapshot s = core_->snapshot();
    const WheelMotorStatus& m = s.motors[i];
    using diagnostic_msgs::DiagnosticStatus;
    if (!m.responding && s.cycle > 0) st.summary(DiagnosticStatus::ERROR, "not answering");
    else if (m.error_flags) st.summary(DiagnosticStatus::ERROR, "error flags set");
    else if (m.temperature >= options_.max_temperature) st.summary(DiagnosticStatus::ERROR, "over-temperature");
    else if (m.temperature >= options_.warn_temperature) st.summary(DiagnosticStatus::WARN, "hot");
    else st.summary(DiagnosticStatus::OK, "ok");
    st.add("wheel", m.name);
    st.add("joint", i == kLeft ? options_.left_joint : options_.right_joint);
    st.addf("angle (rad)", "%.4f", m.angle);
    st.addf("speed (rad/s)", "%.3f", m.speed);
    st.addf("commanded speed (rad/s)", "%.3f", m.commanded_speed);
    st.addf("temperature (degC)", "%.0f", m.temperature);
    st.addf("current (A)", "%.2f", m.current);
    st.addf("voltage (V)", "%.1f", m.voltage);
    st.addf("error flags", "0x%02x", m.error_flags);
    st.add("missed cycles", m.missed_cycles);
    st.addf("round trip (ms)", "%.3f", 1e3 * m.round_trip);
  }

  ros::NodeHandle nh_, pnh_;
  BaseDriverOptions options_;
  bool publish_tf_ = true;
  uint64_t publish_every_ = 2;
  std::unique_ptr<BaseDriverCore> core_;
  ros::Publisher odom_pub_, joint_pub_;
  tf2_ros::TransformBroadcaster tf_;
  ros::Subscriber cmd_sub_;
  std::vector<ros::ServiceServer> services_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diag_timer_;
  BaseState last_state_ = BaseState::kStarting;
  LogThrottle rejected_log_, ignored_log_, clamped_log_;
};

}  // namespace snake_base_driver

int main(int argc, char** argv) {
  ros::init(argc, argv, "base_driver");
  ros::AsyncSpinner spinner(2);  // a blocking ~recover must not hold up cmd_vel
  spinner.start();
  snake_base_driver::BaseDriverNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  ros::waitForShutdown();
  node.shutdown();
  return 0;
}
