// snake_arm_driver node: a thin ROS adapter around DriverCore (see driver_core.h for the behaviour).
//
// Parameters: ~driver_config (config/arm_driver.yaml), ~arm_config (config/arm.yaml), ~bus_uri (overrides the
// file), ~auto_init (enable at start-up, default false), ~home_at_init (the first init takes the pose then as the
// zero pose, not persisted: for the simulator, whose arm starts at its true zero; default false),
// ~motor_state_rate (Hz in (0, 1000], default 10; an invalid one is refused at start-up, naming it).
// Topics: joint_states (every cycle), ~motor_states, /diagnostics; ~command (sensor_msgs/JointState, streaming).
// Action: ~follow_joint_trajectory (snake_msgs/FollowJointTrajectory).
// Services: ~init, ~home, ~halt, ~recover (std_srvs/Trigger), ~set_brakes (snake_msgs/SetBrakes).
#include <actionlib/server/simple_action_server.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <snake_arm_driver/conversions.h>
#include <snake_arm_driver/driver_core.h>
#include <snake_kinematics/arm_model.h>
#include <snake_msgs/SetBrakes.h>
#include <std_srvs/Trigger.h>

#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace snake_arm_driver {

class ArmDriverNode {
 public:
  ArmDriverNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

  /** @brief Loads the options, opens the bus (retrying until it exists) and starts the core. */
  bool init() {
    std::string driver_config, arm_config;
    if (!pnh_.getParam("driver_config", driver_config) || !pnh_.getParam("arm_config", arm_config)) {
      ROS_FATAL("snake_arm_driver: parameters ~driver_config and ~arm_config (YAML paths) are required");
      return false;
    }
    try {
      options_ = loadDriverOptions(driver_config);
      model_ = snake_kinematics::loadArmModel(arm_config);
      joint_names_ = model_.jointNames();
    } catch (const std::exception& e) {
      ROS_FATAL("snake_arm_driver: %s", e.what());
      return false;
    }
    pnh_.param("bus_uri", options_.bus_uri, options_.bus_uri);
    NodeParameters params;
    pnh_.param("motor_state_rate", params.motor_state_rate, params.motor_state_rate);
    pnh_.param("auto_init", params.auto_init, params.auto_init);
    pnh_.param("home_at_init", params.home_at_init, params.home_at_init);
    try {
      options_.validate();  // again: ~bus_uri may have replaced the file's
      params.validate();
    } catch (const OptionsError& e) {
      ROS_FATAL("snake_arm_driver: parameter %s", e.what());
      return false;
    }
    std::unique_ptr<snake_can::CanBus> bus;
    try {
      bus = snake_can::openCanBusRetrying(
          options_.bus_uri, [] { return ros::ok(); },
          [&](const snake_can::CanError& e) {
            ROS_WARN_THROTTLE(5.0, "snake_arm_driver: bus %s not available yet (%s); retrying",
                              options_.bus_uri.c_str(), e.what());
          });
    } catch (const snake_can::CanError& e) {
      ROS_FATAL("snake_arm_driver: cannot use bus %s: %s", options_.bus_uri.c_str(), e.what());
      return false;
    }
    if (!bus) return false;
    core_ = std::make_unique<DriverCore>(
        options_, model_, std::make_unique<CableTransmission>(model_, options_.feed_metres_per_rad), std::move(bus));
    core_->setHomeAtFirstInit(params.home_at_init);
    core_->start();  // before any service can reach it

    joint_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 10);
    motor_pub_ = pnh_.advertise<snake_msgs::MotorStateArray>("motor_states", 10);
    // joint_states every cycle, once every motor's multi-turn angle is known.
    core_->setCycleCallback([this](const Snapshot& s) {
      if (joints_known(s)) joint_pub_.publish(toJointState(s, joint_names_, ros::Time::now()));
      if (s.state != cycle_state_) {
        // A state change (a fault above all) wakes the diagnostics thread now, not at its next period.
        cycle_state_ = s.state;
        {
          std::lock_guard<std::mutex> lock(diag_mutex_);
          diag_wake_ = true;
        }
        diag_cv_.notify_one();
      }
    });
    command_sub_ = pnh_.subscribe("command", 10, &ArmDriverNode::onCommand, this);
    services_.push_back(pnh_.advertiseService("init", &ArmDriverNode::onInit, this));
    services_.push_back(pnh_.advertiseService("home", &ArmDriverNode::onHome, this));
    services_.push_back(pnh_.advertiseService("halt", &ArmDriverNode::onHalt, this));
    services_.push_back(pnh_.advertiseService("recover", &ArmDriverNode::onRecover, this));
    services_.push_back(pnh_.advertiseService("set_brakes", &ArmDriverNode::onSetBrakes, this));

    updater_.setHardwareID(options_.bus_uri);
    updater_.add("driver", this, &ArmDriverNode::diagnoseDriver);
    updater_.add("bus", this, &ArmDriverNode::diagnoseBus);
    for (int i = 0; i < kMotors; ++i)
      updater_.add("motor " + std::to_string(options_.motorId(i)),
                   [this, i](diagnostic_updater::DiagnosticStatusWrapper& st) { diagnoseMotor(i, st); });

    motor_timer_ = nh_.createTimer(ros::Duration(1.0 / params.motor_state_rate), [this](const ros::TimerEvent&) {
      motor_pub_.publish(toMotorStates(core_->snapshot(), ros::Time::now()));
    });
    diag_thread_ = std::thread([this] { diagnosticsLoop(); });

    server_ = std::make_unique<actionlib::SimpleActionServer<snake_msgs::FollowJointTrajectoryAction>>(
        pnh_, "follow_joint_trajectory", [this](const auto& goal) { execute(goal); }, false);
    server_->start();
    if (params.auto_init) {
      // The motors may come up after the driver (simulator start-up, power sequencing): retry for 30 s.
      init_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) {
        std::string msg;
        if (core_->init(&msg)) {
          ROS_INFO("snake_arm_driver: auto init: %s", msg.c_str());
          init_timer_.stop();
        } else if (++init_attempts_ >= 30) {
          ROS_ERROR("snake_arm_driver: auto init gave up after 30 tries: %s", msg.c_str());
          init_timer_.stop();
        } else {
          ROS_WARN_THROTTLE(5.0, "snake_arm_driver: auto init: %s; retrying", msg.c_str());
        }
      });
    }
    ROS_INFO("snake_arm_driver: running on %s at %.0f Hz", options_.bus_uri.c_str(), options_.cycle_rate);
    return true;
  }

  void shutdown() {
    {
      std::lock_guard<std::mutex> lock(diag_mutex_);
      diag_stop_ = true;
    }
    diag_cv_.notify_one();
    if (diag_thread_.joinable()) diag_thread_.join();
    if (server_) server_->shutdown();
    if (core_) core_->stop();
  }

 private:
  static bool joints_known(const Snapshot& s) {
    for (const auto& m : s.motors)
      if (!m.angle_known) return false;
    return true;
  }

  /**
   * The updater belongs to this thread alone: it publishes every updater period, and at once (within a cycle of
   * the event) when the cycle callback reports a change of state, so a fault is on /diagnostics in well under
   * 50 ms instead of waiting for a 0.1 s timer.
   */
  void diagnosticsLoop() {
    std::unique_lock<std::mutex> lock(diag_mutex_);
    while (!diag_stop_) {
      diag_cv_.wait_for(lock, std::chrono::milliseconds(50), [this] { return diag_wake_ || diag_stop_; });
      if (diag_stop_) break;
      const bool force = diag_wake_;
      diag_wake_ = false;
      lock.unlock();
      if (force) updater_.force_update();
      else updater_.update();
      lock.lock();
    }
  }

  void onCommand(const sensor_msgs::JointState::ConstPtr& msg) {
    std::string why;
    if (core_->streamCommand(msg->name, msg->position, &why)) return;
    // One throttle per reason: a frequent refusal must not hide a different one. The reason is the message up to
    // its first digit, so "step of 3.1 deg" and "step of 4.2 deg" share a throttle.
    const std::string reason = why.substr(0, why.find_first_of("0123456789"));
    const ros::WallTime now = ros::WallTime::now();
    auto it = command_refusals_.find(reason);
    if (it != command_refusals_.end() && (now - it->second).toSec() < 1.0) return;
    command_refusals_[reason] = now;
    ROS_WARN("snake_arm_driver: ~command refused: %s", why.c_str());
  }

  bool trigger(bool ok, const std::string& msg, std_srvs::Trigger::Response& res, const char* what) {
    res.success = ok;
    res.message = msg;
    if (ok) ROS_INFO("snake_arm_driver: %s: %s", what, msg.c_str());
    else ROS_ERROR("snake_arm_driver: %s: %s", what, msg.c_str());
    return true;
  }
  bool onInit(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::string m;
    return trigger(core_->init(&m), m, res, "init");
  }
  bool onHome(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::string m;
    return trigger(core_->home(&m), m, res, "home");
  }
  bool onHalt(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::string m;
    return trigger(core_->halt(&m), m, res, "halt");
  }
  bool onRecover(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::string m;
    return trigger(core_->recover(&m), m, res, "recover");
  }
  bool onSetBrakes(snake_msgs::SetBrakes::Request& req, snake_msgs::SetBrakes::Response& res) {
    std::vector<int> ids(req.motor_ids.begin(), req.motor_ids.end());
    res.success = core_->setBrakes(req.engage, ids, &res.message);
    return true;
  }

  void execute(const snake_msgs::FollowJointTrajectoryGoalConstPtr& goal) {
    snake_msgs::FollowJointTrajectoryResult result;
    TrajectoryStatus status;
    Tolerances tolerances;
    try {
      tolerances = toTolerances(*goal, joint_names_);
    } catch (const std::invalid_argument& e) {
      result.error_code = snake_msgs::FollowJointTrajectoryResult::INVALID_JOINTS;
      result.error_string = std::string("refused: ") + e.what();
      ROS_WARN("snake_arm_driver: trajectory refused: %s", e.what());
      server_->setAborted(result, result.error_string);
      return;
    }
    const uint64_t id =
        core_->startTrajectory(goal->trajectory.joint_names, toRawPoints(goal->trajectory), tolerances, &status);
    if (id == 0) {
      result.error_code = toErrorCode(status.outcome);
      result.error_string = status.message;
      ROS_WARN("snake_arm_driver: trajectory refused: %s", status.message.c_str());
      server_->setAborted(result, status.message);
      return;
    }
    ros::Rate rate(20.0);
    while (ros::ok()) {
      status = core_->trajectoryStatus(id);
      if (status.outcome != TrajectoryOutcome::kRunning) break;
      if (server_->isPreemptRequested()) {
        core_->cancelTrajectory(id);
        result.error_code = snake_msgs::FollowJointTrajectoryResult::SUCCESSFUL;
        result.error_string = "canceled";
        server_->setPreempted(result, "canceled: the arm holds where it is");
        return;
      }
      server_->publishFeedback(toFeedback(status, joint_names_, ros::Time::now()));
      rate.sleep();
    }
    result.error_code = toErrorCode(status.outcome);
    result.error_string = status.message;
    if (status.outcome == TrajectoryOutcome::kSucceeded) {
      server_->setSucceeded(result, status.message);
    } else {
      ROS_ERROR("snake_arm_driver: trajectory failed: %s", status.message.c_str());
      server_->setAborted(result, status.message);
    }
  }

  void diagnoseDriver(diagnostic_updater::DiagnosticStatusWrapper& st) {
    const Snapshot s = core_->snapshot();
    using diagnostic_msgs::DiagnosticStatus;
    if (s.state == DriverState::kFault) st.summary(DiagnosticStatus::ERROR, "fault: " + s.fault);
    else if (s.state == DriverState::kUninitialized) st.summary(DiagnosticStatus::WARN, "not initialised (call ~init)");
    else if (!s.homed && !s.home_error.empty())
      st.summary(DiagnosticStatus::WARN, std::string(toString(s.state)) + ", not homed: " + s.home_error);
    else if (!s.homed) st.summary(DiagnosticStatus::WARN, std::string(toString(s.state)) + ", not homed");
    else st.summary(DiagnosticStatus::OK, toString(s.state));
    st.add("state", toString(s.state));
    st.add("fault", s.fault);
    st.add("homed", s.homed);
    if (!s.home_error.empty()) st.add("home file", s.home_error);
    st.add("trajectory active", s.trajectory_active);
    st.add("streaming", s.streaming);
    st.add("real-time control thread", s.realtime);
    char mask[16];
    std::snprintf(mask, sizeof(mask), "0x%07x", s.brake_holding_mask);
    st.add("brakes holding", mask);
  }

  void diagnoseBus(diagnostic_updater::DiagnosticStatusWrapper& st) {
    const Snapshot s = core_->snapshot();
    using diagnostic_msgs::DiagnosticStatus;
    const double expected = options_.cycle_rate;
    if (!s.bus_fault.empty()) st.summary(DiagnosticStatus::ERROR, s.bus_fault);
    else if (s.cycle_rate < 0.9 * expected) st.summary(DiagnosticStatus::WARN, "command cycle below its rate");
    else if (s.bus_load > 0.9) st.summary(DiagnosticStatus::WARN, "bus load above 90 %");
    else st.summary(DiagnosticStatus::OK, "ok");
    st.add("uri", options_.bus_uri);
    st.addf("cycle rate (Hz)", "%.1f", s.cycle_rate);
    st.addf("bus load (%)", "%.1f", 100.0 * s.bus_load);
    st.addf("round trip p99 (ms)", "%.3f", 1e3 * s.round_trip_p99);
    st.add("frames rejected", s.frames_rejected);
    st.add("replies missed", s.replies_missed);
    st.add("stale frames dropped", s.stale_frames_dropped);
    // Live motors that came near the fault (a loaded PC, a noisy bus): one line per new longest run of each.
    std::string near;
    for (int i = 0; i < kMotors; ++i) {
      const MotorStatus& m = s.motors[i];
      if (m.longest_silence < 2 || m.longest_silence <= logged_silence_[i] || m.missed_cycles != 0) continue;
      logged_silence_[i] = m.longest_silence;
      near += (near.empty() ? "" : ", ") + std::to_string(m.id) + " (" + std::to_string(m.longest_silence) + ")";
    }
    if (!near.empty()) {
      ROS_WARN("snake_arm_driver: motors answered again after a silence of several cycles (the fault comes at %d): %s",
               options_.max_missed_cycles, near.c_str());
    }
    // The control loop since start (snake_common::FixedRateLoop).
    st.add("cycles", s.loop.cycles);
    st.add("cycle overruns", s.loop.overruns);
    st.addf("cycle period p99 / max (ms)", "%.2f / %.2f", 1e3 * s.loop.period.quantile(0.99),
            1e3 * s.loop.period.max());
    st.addf("cycle busy p99 / max (ms)", "%.2f / %.2f", 1e3 * s.loop.busy.quantile(0.99), 1e3 * s.loop.busy.max());
    st.addf("cycle wake-up lateness max (ms)", "%.2f", 1e3 * s.loop.lateness.max());
    st.add("cycle busy histogram", s.loop.busy.toString());
  }

  void diagnoseMotor(int i, diagnostic_updater::DiagnosticStatusWrapper& st) {
    const Snapshot s = core_->snapshot();
    const MotorStatus& m = s.motors[i];
    using diagnostic_msgs::DiagnosticStatus;
    if (!m.responding && s.cycle > 0) st.summary(DiagnosticStatus::ERROR, "not answering");
    else if (m.error_flags) st.summary(DiagnosticStatus::ERROR, "error flags set");
    else if (m.temperature >= options_.max_temperature) st.summary(DiagnosticStatus::ERROR, "over-temperature");
    else if (m.temperature >= options_.warn_temperature) st.summary(DiagnosticStatus::WARN, "hot");
    else st.summary(DiagnosticStatus::OK, "ok");
    st.add("name", m.name);
    st.addf("angle (rad)", "%.5f", m.angle);
    st.addf("temperature (degC)", "%.0f", m.temperature);
    st.addf("current (A)", "%.2f", m.current);
    st.addf("voltage (V)", "%.1f", m.voltage);
    st.addf("error flags", "0x%02x", m.error_flags);
    st.add("brake holding", m.brake_holding);
    st.add("missed cycles", m.missed_cycles);
    st.add("longest silence (cycles)", m.longest_silence);
    st.addf("round trip (ms)", "%.3f", 1e3 * m.round_trip);
  }

  ros::NodeHandle nh_, pnh_;
  DriverOptions options_;
  snake_kinematics::ArmModel model_;
  std::vector<std::string> joint_names_;  ///< the model's, in DofVector order (joint_states, feedback, tolerances)
  std::unique_ptr<DriverCore> core_;
  std::array<int, kMotors> logged_silence_{};  ///< longest silence per motor already logged (diagnostics thread)
  ros::Publisher joint_pub_, motor_pub_;
  ros::Subscriber command_sub_;
  std::vector<ros::ServiceServer> services_;
  diagnostic_updater::Updater updater_;
  ros::Timer motor_timer_;
  std::thread diag_thread_;
  std::mutex diag_mutex_;
  std::condition_variable diag_cv_;
  bool diag_wake_ = false;
  bool diag_stop_ = false;
  DriverState cycle_state_ = DriverState::kUninitialized;  // control thread only
  std::map<std::string, ros::WallTime> command_refusals_;  // ~command callback only
  ros::WallTimer init_timer_;
  int init_attempts_ = 0;
  std::unique_ptr<actionlib::SimpleActionServer<snake_msgs::FollowJointTrajectoryAction>> server_;
};

}  // namespace snake_arm_driver

int main(int argc, char** argv) {
  ros::init(argc, argv, "snake_arm_driver");
  ros::AsyncSpinner spinner(2);  // the action's execute thread and the services must not block each other
  spinner.start();
  snake_arm_driver::ArmDriverNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  ros::waitForShutdown();
  node.shutdown();
  return 0;
}
