// base_driver node: a thin ROS adapter around BaseDriverCore (see driver_core.h for the behaviour).
//
// Parameters: ~driver_config (config/base_driver.yaml), ~base_config (config/base.yaml), ~bus_uri (overrides the
// file), ~publish_tf (default true), ~publish_rate (Hz, default 50; odom, tf, joint_states), ~diagnostic_period
// (diagnostic_updater's). Each is checked for its type and range, and a private parameter the node does not know
// stops it, naming the parameter.
// Topics: cmd_vel (geometry_msgs/Twist, in), odom (nav_msgs/Odometry), tf odom -> base_link, joint_states (the two
// wheel joints), /diagnostics.  Services: ~stop, ~recover (std_srvs/Trigger).
//
// Threads: the core's control thread (real-time) only posts a semaphore; one normal-priority publisher thread
// publishes odom, tf, joint_states and diagnostics, so no ROS lock is ever taken at the control thread's priority.
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <semaphore.h>
#include <snake_base_driver/conversions.h>
#include <snake_base_driver/driver_core.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <ctime>
#include <memory>
#include <set>
#include <thread>

namespace snake_base_driver {
namespace {

using snake_common::FaultCode;

/// A node parameter that cannot be used; what() names it.
struct ParameterError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Reads the private parameter @p name into @p value: false (value kept) where it is not set; throws
/// ParameterError where it is set to a value of another type (roscpp's param() would quietly use the default).
template <class T>
bool readParam(const ros::NodeHandle& pnh, const std::string& name, const char* type, T* value) {
  if (!pnh.hasParam(name)) return false;
  if (!pnh.getParam(name, *value)) throw ParameterError("~" + name + " must be " + type);
  return true;
}

void histogramDiagnostics(diagnostic_updater::DiagnosticStatusWrapper& st, const std::string& what,
                          const snake_common::DurationHistogram& h) {
  st.addf(what + " mean / p99 / max (ms)", "%.3f / %.3f / %.3f", 1e3 * h.mean(), 1e3 * h.quantile(0.99), 1e3 * h.max());
  st.add(what + " histogram", h.toString());
}

}  // namespace

class BaseDriverNode {
 public:
  BaseDriverNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) { ::sem_init(&cycle_sem_, 0, 0); }
  ~BaseDriverNode() {
    shutdown();
    ::sem_destroy(&cycle_sem_);
  }

  /** @brief Loads and checks the parameters and options, opens the bus (retrying until it exists), starts. */
  bool init() {
    double publish_rate = 50.0;
    std::string bus_uri;
    bool have_bus_uri = false;
    try {
      refuseUnknownParameters();
      std::string driver_config, base_config;
      if (!readParam(pnh_, "driver_config", "a string (path of base_driver.yaml)", &driver_config) ||
          !readParam(pnh_, "base_config", "a string (path of base.yaml)", &base_config))
        throw ParameterError("~driver_config and ~base_config (paths of base_driver.yaml and base.yaml) are required");
      options_ = loadBaseDriverOptions(driver_config, base_config);
      have_bus_uri = readParam(pnh_, "bus_uri", "a string (sim:///path, socketcan://can1, ...)", &bus_uri);
      readParam(pnh_, "publish_tf", "true or false", &publish_tf_);
      readParam(pnh_, "publish_rate", "a number (Hz)", &publish_rate);
      if (!std::isfinite(publish_rate) || publish_rate <= 0.0 || publish_rate > options_.cycle_rate)
        throw ParameterError("~publish_rate " + std::to_string(publish_rate) +
                             " must be in (0, cycle_rate = " + std::to_string(options_.cycle_rate) + "] Hz");
      double diagnostic_period = 1.0;
      if (readParam(pnh_, "diagnostic_period", "a number (s)", &diagnostic_period) &&
          !(std::isfinite(diagnostic_period) && diagnostic_period > 0.0 && diagnostic_period <= 60.0))
        throw ParameterError("~diagnostic_period must be in (0, 60] s");
    } catch (const ParameterError& e) {
      ROS_FATAL("base_driver: %s", e.what());
      return false;
    } catch (const OptionsError& e) {
      ROS_FATAL("base_driver: %s", e.what());
      return false;
    }
    if (have_bus_uri) {
      options_.bus_uri = bus_uri;
      try {
        options_.validate();
      } catch (const OptionsError& e) {
        ROS_FATAL("base_driver: ~bus_uri: %s", e.reason().c_str());
        return false;
      }
    }
    // Every publish_every-th cycle: the control loop runs at cycle_rate, the topics need less (tf listeners pay).
    publish_every_ = std::max<uint64_t>(1, static_cast<uint64_t>(std::lround(options_.cycle_rate / publish_rate)));
    std::unique_ptr<snake_can::CanBus> bus;
    try {
      bus = snake_can::openCanBusRetrying(
          options_.bus_uri, [] { return ros::ok(); },
          [&](const snake_can::CanError& e) {
            ROS_WARN_THROTTLE(5.0, "base_driver: bus %s not available yet (%s); retrying", options_.bus_uri.c_str(),
                              e.what());
          });
    } catch (const snake_can::CanError& e) {
      ROS_FATAL("base_driver: cannot use bus %s: %s", options_.bus_uri.c_str(), e.what());
      return false;
    }
    if (!bus) return false;
    core_ = std::make_unique<BaseDriverCore>(options_, std::move(bus));

    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
    joint_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 10);
    updater_.setHardwareID(options_.bus_uri);
    updater_.add("driver", this, &BaseDriverNode::diagnoseDriver);
    updater_.add("bus", this, &BaseDriverNode::diagnoseBus);
    for (int i = 0; i < kWheels; ++i)
      updater_.add("wheel motor " + std::to_string(i == kLeft ? options_.left.id : options_.right.id),
                   [this, i](diagnostic_updater::DiagnosticStatusWrapper& st) { diagnoseMotor(i, st); });
    // The control thread wakes the publisher every publish_every-th cycle, and at once when the state changes.
    core_->setCycleCallback([this](const Snapshot& s) {
      const bool changed = s.state != callback_state_;
      callback_state_ = s.state;
      if (changed || s.cycle % publish_every_ == 0) ::sem_post(&cycle_sem_);
    });
    publishing_ = true;
    publisher_ = std::thread(&BaseDriverNode::publishLoop, this);
    core_->start();
    cmd_sub_ = nh_.subscribe("cmd_vel", 10, &BaseDriverNode::onCmdVel, this);
    services_.push_back(pnh_.advertiseService("stop", &BaseDriverNode::onStop, this));
    services_.push_back(pnh_.advertiseService("recover", &BaseDriverNode::onRecover, this));
    ROS_INFO("base_driver: wheel drives %d (left%s) and %d (right%s) on %s at %.0f Hz; cmd_timeout %.2f s",
             options_.left.id, options_.left.mirrored ? ", mirrored" : "", options_.right.id,
             options_.right.mirrored ? ", mirrored" : "", options_.bus_uri.c_str(), options_.cycle_rate,
             options_.cmd_timeout);
    return true;
  }

  void shutdown() {
    if (core_) core_->stop();
    if (publishing_.exchange(false)) {
      ::sem_post(&cycle_sem_);
      publisher_.join();
    }
  }

 private:
  void refuseUnknownParameters() const {
    static const std::set<std::string> known = {"driver_config", "base_config", "bus_uri",           "publish_tf",
                                                "publish_rate",  "stop",        "diagnostic_period", "recover"};
    std::vector<std::string> names;
    if (!ros::param::getParamNames(names)) return;
    const std::string prefix = pnh_.getNamespace() + "/";
    for (const auto& n : names) {
      if (n.rfind(prefix, 0) != 0) continue;
      const std::string key = n.substr(prefix.size());
      if (!known.count(key.substr(0, key.find('/'))))
        throw ParameterError("~" + key +
                             " is not a parameter of base_driver (driver_config, base_config, bus_uri, "
                             "publish_tf, publish_rate, diagnostic_period)");
    }
  }

  void publishLoop() {
    uint64_t published = 0;
    BaseState last_state = BaseState::kStarting;
    while (publishing_) {
      timespec until{};
      ::clock_gettime(CLOCK_REALTIME, &until);
      until.tv_nsec += 100000000;  // at least every 0.1 s, for the diagnostics of a driver whose cycle stalls
      if (until.tv_nsec >= 1000000000) {
        until.tv_nsec -= 1000000000;
        ++until.tv_sec;
      }
      while (::sem_timedwait(&cycle_sem_, &until) != 0 && errno == EINTR) {
      }
      while (::sem_trywait(&cycle_sem_) == 0) {  // posts that piled up while publishing: one snapshot serves them
      }
      if (!publishing_ || !core_) break;
      const Snapshot s = core_->snapshot();
      if (s.odometry_valid && s.cycle != published) {
        published = s.cycle;
        const ros::Time stamp = toRosTime(s.time, Snapshot::Clock::now(), ros::Time::now());
        odom_pub_.publish(toOdometry(s, options_, stamp));
        joint_pub_.publish(toJointState(s, options_, stamp));
        if (publish_tf_) tf_.sendTransform(toTransform(s, options_, stamp));
      }
      if (s.state != last_state) updater_.force_update();  // a new fault is published at once
      else updater_.update();
      last_state = s.state;
    }
  }

  void onCmdVel(const geometry_msgs::Twist::ConstPtr& msg) {
    std::string ignored;
    const snake_common::Status check = checkTwist(*msg, &ignored);
    if (!check) {
      if (throttle(&rejected_log_, check.message()))
        ROS_ERROR("base_driver: cmd_vel rejected: %s (ignored; the watchdog keeps counting)", check.message().c_str());
      core_->setVelocity(NAN, NAN);  // counted as rejected
      return;
    }
    if (!ignored.empty() && throttle(&ignored_log_, ignored))
      ROS_WARN("base_driver: cmd_vel: a differential drive cannot follow %s (ignored)", ignored.c_str());
    const CommandOutcome r = core_->setVelocity(msg->linear.x, msg->angular.z);
    if (r.result == CommandResult::kClamped && throttle(&clamped_log_, r.status.message()))
      ROS_ERROR("base_driver: cmd_vel over the limits: %s", r.status.message().c_str());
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

  bool onStop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    const snake_common::Status st = core_->stopMotion();
    res.success = st.isOk();
    res.message = st ? "stopped: both motors hold (0x81) until ~recover" : "stop failed: " + st.message();
    if (st) ROS_INFO("base_driver: %s", res.message.c_str());
    else ROS_ERROR("base_driver: %s", res.message.c_str());
    return true;
  }
  bool onRecover(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    const snake_common::Status st = core_->recover();
    res.success = st.isOk();
    res.message = st ? "recovered: both motors answer without errors; running" : "recover refused: " + st.message();
    if (st) ROS_INFO("base_driver: %s", res.message.c_str());
    else ROS_ERROR("base_driver: %s", res.message.c_str());
    return true;
  }

  void diagnoseDriver(diagnostic_updater::DiagnosticStatusWrapper& st) {
    const Snapshot s = core_->snapshot();
    using diagnostic_msgs::DiagnosticStatus;
    const std::string why = s.fault.describe();
    if (s.state == BaseState::kFault) st.summary(DiagnosticStatus::ERROR, "fault: " + why);
    else if (s.state == BaseState::kStopped) st.summary(DiagnosticStatus::WARN, why + " (call ~recover)");
    else if (s.state == BaseState::kStarting) st.summary(DiagnosticStatus::WARN, "start-up check: " + why);
    else if (s.watchdog_fired && s.command_age >= 0.0)
      st.summary(DiagnosticStatus::OK, "running, no cmd_vel (stopped by the watchdog)");
    else st.summary(DiagnosticStatus::OK, "running");
    st.add("state", toString(s.state));
    st.add("fault", why);
    st.add("fault code", snake_common::toString(s.fault.code));
    st.addf("command age (s)", "%.3f", s.command_age);
    st.add("watchdog fired", s.watchdog_fired);
    st.addf("target (m/s, rad/s)", "%.3f, %.3f", s.target.v, s.target.omega);
    st.addf("commanded (m/s, rad/s)", "%.3f, %.3f", s.commanded.v, s.commanded.omega);
    st.addf("measured (m/s, rad/s)", "%.3f, %.3f", s.measured.v, s.measured.omega);
    st.addf("odometry x, y (m), yaw (rad)", "%.4f, %.4f, %.4f", s.pose.x, s.pose.y, s.pose.yaw);
    st.addf("odometry distance (m)", "%.3f", s.distance);
    st.add("commands rejected", s.commands_rejected);
    st.add("commands clamped", s.commands_clamped);
  }

  void diagnoseBus(diagnostic_updater::DiagnosticStatusWrapper& st) {
    const Snapshot s = core_->snapshot();
    const snake_common::CycleStatistics loop = core_->loopStatistics();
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
    st.add("replies missed, driver late", s.replies_missed_driver_late);
    st.add("real-time control thread", loop.realtime);
    st.add("cycles", loop.cycles);
    st.add("overruns", loop.overruns);
    histogramDiagnostics(st, "period", loop.period);
    histogramDiagnostics(st, "cycle busy", loop.busy);
    histogramDiagnostics(st, "wake-up lateness", loop.lateness);
    histogramDiagnostics(st, "round trip", s.round_trip);
    histogramDiagnostics(st, "exchange end after deadline", s.exchange_end);
  }

  void diagnoseMotor(int i, diagnostic_updater::DiagnosticStatusWrapper& st) {
    const Snapshot s = core_->snapshot();
    const WheelMotorStatus& m = s.motors[i];
    using diagnostic_msgs::DiagnosticStatus;
    if (m.fault.code != FaultCode::kNone) st.summary(DiagnosticStatus::ERROR, m.fault.message);
    else if (m.missed_cycles > 0)
      st.summary(DiagnosticStatus::WARN, "missed " + std::to_string(m.missed_cycles) + " cycle(s)");
    else if (m.temperature >= options_.warn_temperature) st.summary(DiagnosticStatus::WARN, "hot");
    else st.summary(DiagnosticStatus::OK, "ok");
    st.add("wheel", m.name);
    st.add("joint", i == kLeft ? options_.left_joint : options_.right_joint);
    st.add("fault code", snake_common::toString(m.fault.code));
    st.addf("angle (rad)", "%.4f", m.angle);
    st.addf("speed (rad/s)", "%.3f", m.speed);
    st.addf("commanded speed (rad/s)", "%.3f", m.commanded_speed);
    st.addf("temperature (degC)", "%.0f", m.temperature);
    st.addf("current (A)", "%.2f", m.current);
    st.addf("voltage (V)", "%.1f", m.voltage);
    st.addf("error flags", "0x%02x", m.error_flags);
    st.add("missed cycles", m.missed_cycles);
    st.add("longest silence (cycles)", m.longest_silence);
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
  sem_t cycle_sem_;
  BaseState callback_state_ = BaseState::kStarting;  // control thread only
  std::atomic<bool> publishing_{false};
  std::thread publisher_;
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
