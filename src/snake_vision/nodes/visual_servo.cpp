// visual_servo: the closed loop of the probe through the eye-in-hand camera (issue 15), over snake_vision's core
// (PoseTracker, ArmCorrection).
//
// Tracking: every live cloud of camera/depth/points (at most one at a time; a cloud that comes while one is tracked
// is dropped) is matched to the part model (the capture node's latched merged cloud, world_frame) by PoseTracker,
// seeded by the FK camera pose at the cloud's stamp (tf world_frame -> the cloud's frame) times the kept correction.
// A good measurement is published as ~camera_pose, ~tool_pose, ~probe_pose (geometry_msgs/PoseWithCovarianceStamped
// in world_frame, the tracker's covariance); a rejected one is counted and named on /diagnostics.
//
// ~servo_to (snake_msgs/ServoTo): the camera cannot see the part at contact (minimum range 0.25 m), so the servo
// measures at a standoff back along the target's z: move there through arm_motion's move_tool (FREE), settle on
// joint_states, take measure_frames good tracked frames stamped after settling, fold the measured arm error
// (measured x FK^-1, world side) into the correction, and repeat at the corrected standoff until the measured error
// is inside tolerance or max_iterations; then contact with the same correction (the error model carried over the
// standoff distance). Without a good measurement (camera dropout, a view of mostly the wall, a model without the
// area, a jump) the last good correction is used with a WARN and degraded = true; a measured error beyond the
// correction limits is refused. Parameters: ~config (config/visual_servo.yaml).
#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/simple_action_server.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <pcl_conversions/pcl_conversions.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <pcl/conversions.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <string>

#include "snake_msgs/MoveToolAction.h"
#include "snake_msgs/ServoToAction.h"
#include "snake_vision/pose_tracker.h"
#include "snake_vision/servo_correction.h"
#include "snake_vision/servo_node_options.h"

namespace {

using snake_vision::Cloud;
using snake_vision::TrackResult;
using snake_vision::TrackStatus;
using Result = snake_msgs::ServoToResult;
constexpr double kDeg = 180.0 / M_PI;

/** @brief A refusal or failure of one goal: the result's code and message. */
struct GoalError : std::runtime_error {
  GoalError(int c, const std::string& m) : std::runtime_error(m), code(c) {}
  int code;
};

/** @brief One tracked cloud: its stamp, FK camera pose and the tracker's result. */
struct Tracked {
  ros::Time stamp;
  Eigen::Isometry3d fk = Eigen::Isometry3d::Identity();
  TrackResult result;
};

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

class ServoNode {
 public:
  ServoNode(ros::NodeHandle nh, ros::NodeHandle pnh)
      : nh_(nh),
        pnh_(pnh),
        tf_(ros::Duration(60.0)),
        listener_(tf_),
        server_(
            pnh, "servo_to", [this](const snake_msgs::ServoToGoalConstPtr& g) { execute(g); }, false) {}

  bool start(std::string* error) {
    std::string config;
    pnh_.param<std::string>("config", config, "");
    try {
      if (config.empty()) throw std::runtime_error("~config: not set (config/visual_servo.yaml)");
      o_ = snake_vision::loadServoNodeOptions(config);
      tracker_ = std::make_unique<snake_vision::PoseTracker>(o_.tracker);
    } catch (const std::exception& e) {
      *error = e.what();
      return false;
    }
    move_ = std::make_unique<actionlib::SimpleActionClient<snake_msgs::MoveToolAction>>(nh_, o_.move_action, false);
    camera_pub_ = pnh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("camera_pose", 5);
    tool_pub_ = pnh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("tool_pose", 5);
    probe_pub_ = pnh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("probe_pose", 5);
    joints_sub_ = nh_.subscribe(o_.joint_states_topic, 50, &ServoNode::onJoints, this);
    model_sub_ = nh_.subscribe(o_.model_topic, 1, &ServoNode::onModel, this);
    cloud_sub_ = nh_.subscribe(o_.cloud_topic, 1, &ServoNode::onCloud, this);
    updater_.setHardwareID("snake_vision");
    updater_.add("pose tracking", this, &ServoNode::diagnoseTracking);
    updater_.add("visual servo", this, &ServoNode::diagnoseServo);
    diag_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_.update(); });
    server_.start();
    ROS_INFO("visual_servo: ready (%s; model %s, clouds %s, move through %s)", config.c_str(), o_.model_topic.c_str(),
             o_.cloud_topic.c_str(), o_.move_action.c_str());
    return true;
  }

 private:
  // ------------------------------------------------------------------ inputs
  void onJoints(const sensor_msgs::JointState::ConstPtr& msg) {
    double v = 0.0;
    for (double x : msg->velocity) v = std::max(v, std::fabs(x));
    std::lock_guard<std::mutex> lock(mutex_);
    joint_speeds_.emplace_back(msg->header.stamp, v);
    if (joint_speeds_.size() > 200) joint_speeds_.pop_front();
    cond_.notify_all();
  }

  void onModel(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    if (!msg->header.frame_id.empty() && msg->header.frame_id != o_.world_frame) {
      ROS_ERROR("visual_servo: model in frame '%s', not world_frame '%s': ignored", msg->header.frame_id.c_str(),
                o_.world_frame.c_str());
      return;
    }
    Cloud cloud;
    pcl::fromROSMsg(*msg, cloud);
    std::lock_guard<std::mutex> track_lock(track_mutex_);
    const std::size_t n = tracker_->setModel(cloud);
    std::lock_guard<std::mutex> lock(mutex_);
    model_points_ = n;
    ROS_INFO("visual_servo: part model of %zu points (%zu after the voxel filter)", cloud.size(), n);
  }

  void onCloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::unique_lock<std::mutex> track_lock(track_mutex_, std::try_to_lock);
    if (!track_lock.owns_lock()) return;  // still tracking the previous one
    Tracked t;
    t.stamp = msg->header.stamp;
    const ros::WallTime received = ros::WallTime::now();
    const double age_in = (ros::Time::now() - msg->header.stamp).toSec();
    Eigen::Isometry3d prediction;
    try {
      t.fk = lookup(o_.world_frame, msg->header.frame_id, msg->header.stamp);
      std::lock_guard<std::mutex> lock(mutex_);
      prediction = correction_.predict(t.fk);
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(5.0, "visual_servo: no FK camera pose at the cloud's stamp: %s", e.what());
      return;
    }
    Cloud live;
    pcl::fromROSMsg(*msg, live);
    snake_vision::TrackRegion region;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (have_region_ && o_.region_radius > 0.0) {
        region.centre = region_centre_;
        region.radius = o_.region_radius;
      }
    }
    t.result = tracker_->track(live, prediction, region);
    track_lock.unlock();
    const double latency = age_in + (ros::WallTime::now() - received).toSec();
    if (t.result.ok()) publish(t);
    std::lock_guard<std::mutex> lock(mutex_);
    tracked_.push_back(t);
    if (tracked_.size() > 50) tracked_.pop_front();
    ++tracked_count_;
    if (!t.result.ok()) ++rejected_[t.result.status];
    last_latency_ = latency;
    last_track_time_ = t.result.time_s;
    rate_stamps_.push_back(ros::WallTime::now());
    while (!rate_stamps_.empty() && (ros::WallTime::now() - rate_stamps_.front()).toSec() > 5.0)
      rate_stamps_.pop_front();
    cond_.notify_all();
  }

  void publish(const Tracked& t) {
    geometry_msgs::PoseWithCovarianceStamped m;
    m.header.stamp = t.stamp;
    m.header.frame_id = o_.world_frame;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) m.pose.covariance[static_cast<std::size_t>(6 * i + j)] = t.result.covariance(i, j);
    m.pose.pose = tf2::toMsg(t.result.pose);
    camera_pub_.publish(m);
    try {
      const Eigen::Isometry3d cam_T_tool = lookup(o_.camera_frame, o_.tool_frame, ros::Time(0));
      const Eigen::Isometry3d cam_T_probe = lookup(o_.camera_frame, o_.probe_frame, ros::Time(0));
      m.pose.pose = tf2::toMsg(t.result.pose * cam_T_tool);
      tool_pub_.publish(m);
      m.pose.pose = tf2::toMsg(t.result.pose * cam_T_probe);
      probe_pub_.publish(m);
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(5.0, "visual_servo: no hand-eye / probe transform: %s", e.what());
    }
  }

  Eigen::Isometry3d lookup(const std::string& target, const std::string& source, const ros::Time& stamp) {
    return tf2::transformToEigen(tf_.lookupTransform(target, source, stamp, ros::Duration(o_.tf_timeout_s)));
  }

  // ------------------------------------------------------------------ the servo
  template <class F>
  bool waitFor(std::unique_lock<std::mutex>& lock, double timeout_s, F done) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (!done()) {
      if (!ros::ok() || server_.isPreemptRequested()) return false;
      if (ros::WallTime::now() > end) return false;
      cond_.wait_for(lock, std::chrono::milliseconds(50));
    }
    return true;
  }

  void setState(const std::string& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = s;
  }

  /** @brief Moves @p tip to @p pose (world_frame) through move_tool, FREE; throws GoalError on failure. */
  void move(const Eigen::Isometry3d& pose, const std::string& tip, double speed, uint8_t mode,
            const std::string& what) {
    snake_msgs::MoveToolGoal mg;
    mg.target.header.frame_id = o_.world_frame;
    mg.target.pose = tf2::toMsg(pose);
    mg.tip_frame = tip;
    mg.mode = mode;
    mg.speed_scale = speed;
    move_->sendGoal(mg);
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(o_.move_timeout_s);
    while (true) {
      if (server_.isPreemptRequested() || !ros::ok()) {
        move_->cancelGoal();
        throw GoalError(Result::PREEMPTED, "preempted while moving to the " + what);
      }
      if (move_->waitForResult(ros::Duration(0.05))) break;
      if (ros::WallTime::now() > end) {
        move_->cancelGoal();
        throw GoalError(Result::MOTION_FAILED, "the move to the " + what + " did not finish within move_timeout_s");
      }
    }
    const auto r = move_->getResult();
    if (move_->getState() != actionlib::SimpleClientGoalState::SUCCEEDED || !r ||
        r->error_code != snake_msgs::MoveToolResult::SUCCESS)
      throw GoalError(Result::MOTION_FAILED, "move_tool to the " + what + " failed (code " +
                                                 std::to_string(r ? r->error_code : -1) + ": " +
                                                 (r ? r->message : std::string("no result")) + ")");
  }

  /** @brief Waits until settled; then measure_frames good tracked frames after it. */
  struct Measurement {
    bool ok = false;
    std::string reason;  // camera_dropout | <track status> | not_settled
    std::string message;
    Eigen::Isometry3d fk = Eigen::Isometry3d::Identity();        // camera by FK (last frame)
    Eigen::Isometry3d measured = Eigen::Isometry3d::Identity();  // camera measured (mean)
    double fitness_rms = 0.0, overlap = 0.0;
  };

  Measurement measure() {
    Measurement m;
    const ros::Time moved = ros::Time::now();
    std::unique_lock<std::mutex> lock(mutex_);
    const bool settled = waitFor(lock, o_.settle_timeout_s, [&] {
      int quiet = 0;
      for (auto it = joint_speeds_.rbegin(); it != joint_speeds_.rend() && it->first >= moved; ++it) {
        if (it->second >= o_.settle_velocity) return false;
        if (++quiet >= o_.settle_samples) return true;
      }
      return false;
    });
    if (server_.isPreemptRequested()) throw GoalError(Result::PREEMPTED, "preempted while settling");
    if (!settled) {
      m.reason = "not_settled";
      m.message = "the arm did not settle within settle_timeout_s";
      return m;
    }
    const ros::Time after = ros::Time::now();
    std::vector<Tracked> good;
    std::size_t seen = 0;
    Tracked last_bad;
    waitFor(lock, o_.measure_timeout_s, [&] {
      good.clear();
      seen = 0;
      for (const auto& t : tracked_) {
        if (t.stamp < after) continue;
        ++seen;
        if (t.result.ok()) good.push_back(t);
        else last_bad = t;
      }
      return static_cast<int>(good.size()) >= o_.measure_frames;
    });
    if (server_.isPreemptRequested()) throw GoalError(Result::PREEMPTED, "preempted while measuring");
    // Fewer than measure_frames good frames within the timeout (a slow camera): what came is used; none: degraded.
    if (good.empty()) {
      if (seen == 0) {
        m.reason = "camera_dropout";
        m.message = fmt("no cloud tracked within %.1f s of settling (camera dropout)", o_.measure_timeout_s);
      } else {
        m.reason = toString(last_bad.result.status);
        m.message =
            std::to_string(good.size()) + " good of " + std::to_string(seen) + " frames: " + last_bad.result.message;
      }
      return m;
    }
    // Mean of the measured poses (the arm is still: one FK pose).
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Vector4d q = Eigen::Vector4d::Zero();
    const Eigen::Quaterniond q0(good.front().result.pose.rotation());
    for (const auto& t : good) {
      p += t.result.pose.translation();
      Eigen::Quaterniond qi(t.result.pose.rotation());
      if (qi.dot(q0) < 0) qi.coeffs() = -qi.coeffs();
      q += qi.coeffs();
      m.fitness_rms += t.result.fitness_rms / static_cast<double>(good.size());
      m.overlap += t.result.overlap / static_cast<double>(good.size());
    }
    m.measured.setIdentity();
    m.measured.translation() = p / static_cast<double>(good.size());
    m.measured.linear() = Eigen::Quaterniond(q.normalized()).toRotationMatrix();
    m.fk = good.back().fk;
    m.ok = true;
    return m;
  }

  void execute(const snake_msgs::ServoToGoalConstPtr& goal) {
    const ros::WallTime t0 = ros::WallTime::now();
    Result res;
    res.error_code = Result::SUCCESS;
    try {
      run(*goal, &res);
    } catch (const GoalError& e) {
      res.error_code = e.code;
      res.message = e.what();
    } catch (const std::exception& e) {
      res.error_code = Result::INVALID_INPUT;
      res.message = e.what();
    }
    res.duration = (ros::WallTime::now() - t0).toSec();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      have_region_ = false;
      state_ = "idle";
      last_result_ = res.message;
      if (res.error_code == Result::SUCCESS) ++goals_ok_;
      else ++goals_failed_;
      last_degraded_ = res.degraded_reason;
    }
    if (res.error_code == Result::SUCCESS) {
      ROS_INFO("visual_servo: %s", res.message.c_str());
      server_.setSucceeded(res, res.message);
    } else if (res.error_code == Result::PREEMPTED) {
      server_.setPreempted(res, res.message);
    } else {
      ROS_WARN("visual_servo: %s", res.message.c_str());
      server_.setAborted(res, res.message);
    }
  }

  void run(const snake_msgs::ServoToGoal& g, Result* res) {
    // ---- the goal
    const std::string tip = g.tip_frame.empty() ? o_.probe_frame : g.tip_frame;
    if (tip != o_.probe_frame && tip != o_.tool_frame)
      throw GoalError(Result::INVALID_INPUT,
                      "tip_frame '" + tip + "': must be " + o_.probe_frame + " or " + o_.tool_frame);
    Eigen::Isometry3d target_in;
    tf2::fromMsg(g.target.pose, target_in);
    const auto& qm = g.target.pose.orientation;
    const double qn = std::sqrt(qm.x * qm.x + qm.y * qm.y + qm.z * qm.z + qm.w * qm.w);
    if (!target_in.matrix().allFinite() || !std::isfinite(qn) || std::fabs(qn - 1.0) > 1e-3)
      throw GoalError(Result::INVALID_INPUT, "target.pose: not finite or not a unit quaternion");
    const double standoff = g.standoff > 0.0 ? g.standoff : o_.servo.standoff;
    const double tolerance = g.tolerance > 0.0 ? g.tolerance : o_.servo.tolerance;
    const int max_it = g.max_iterations > 0 ? static_cast<int>(g.max_iterations) : o_.servo.max_iterations;
    const double speed = g.speed_scale > 0.0 ? g.speed_scale : o_.speed_scale;
    if (!std::isfinite(g.standoff) || g.standoff < 0.0 || g.standoff > 1.0 || !std::isfinite(g.tolerance) ||
        g.tolerance < 0.0 || g.tolerance > 0.05 || g.max_iterations > 20 || !std::isfinite(g.speed_scale) ||
        g.speed_scale < 0.0 || g.speed_scale > 1.0)
      throw GoalError(Result::INVALID_INPUT,
                      "standoff in [0, 1] m, tolerance in [0, 0.05] m, max_iterations <= 20, "
                      "speed_scale in [0, 1] (0: defaults)");
    if (g.mode != snake_msgs::MoveToolGoal::FREE && g.mode != snake_msgs::MoveToolGoal::KEEP_SPINE)
      throw GoalError(Result::INVALID_INPUT, "mode " + std::to_string(g.mode) + ": must be FREE (0) or KEEP_SPINE (1)");
    const std::string frame = g.target.header.frame_id.empty() ? o_.world_frame : g.target.header.frame_id;
    Eigen::Isometry3d target;
    try {
      target = lookup(o_.world_frame, frame, ros::Time(0)) * target_in;
    } catch (const tf2::TransformException& e) {
      throw GoalError(Result::INVALID_INPUT, "target.header.frame_id: no transform from '" + frame + "' to '" +
                                                 o_.world_frame + "': " + e.what());
    }
    Eigen::Isometry3d cam_T_tip;
    try {
      cam_T_tip = lookup(o_.camera_frame, tip, ros::Time(0));
    } catch (const tf2::TransformException& e) {
      throw GoalError(Result::NOT_READY, "no transform " + o_.camera_frame + " -> " + tip + ": " + e.what());
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (model_points_ == 0) throw GoalError(Result::NOT_READY, "no part model yet on " + o_.model_topic);
      // The region the view must mostly see: the target (the contact point on the part).
      region_centre_ = target.translation();
      have_region_ = true;
    }
    if (!move_->waitForServer(ros::Duration(o_.server_wait_s)))
      throw GoalError(Result::NOT_READY, "no move_tool server on " + o_.move_action);

    // ---- measure at the standoff until inside tolerance
    const Eigen::Isometry3d at_standoff = snake_vision::standoffPose(target, standoff);
    bool converged = false;
    int it = 0;
    std::string degraded;
    while (it < max_it) {
      ++it;
      Eigen::Isometry3d command;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        command = correction_.command(at_standoff);
        state_ = "standoff " + std::to_string(it);
      }
      feedback("approach", it, nullptr, degraded);
      move(command, tip, speed, g.mode, "standoff (iteration " + std::to_string(it) + ")");
      feedback("measuring", it, nullptr, degraded);
      const Measurement m = measure();
      if (!m.ok) {
        degraded = m.reason;
        res->degraded = true;
        res->degraded_reason = m.reason;
        ROS_WARN("visual_servo: iteration %d: no good measurement (%s: %s): the last good correction stays", it,
                 m.reason.c_str(), m.message.c_str());
        feedback("measuring", it, &m, m.reason);
        break;
      }
      const Eigen::Isometry3d measured_tip = m.measured * cam_T_tip;
      const Eigen::Isometry3d fk_tip = m.fk * cam_T_tip;
      const Eigen::Isometry3d err = measured_tip * at_standoff.inverse();
      res->position_error = (measured_tip.translation() - at_standoff.translation()).norm();
      res->orientation_error = Eigen::AngleAxisd(err.rotation()).angle();
      res->iterations = static_cast<uint32_t>(it);
      feedback("correcting", it, &m, "", res->position_error, res->orientation_error);
      std::string why;
      bool updated;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        updated =
            correction_.update(fk_tip, measured_tip, o_.servo.gain, o_.servo.max_translation, o_.servo.max_angle, &why);
      }
      if (!updated) {
        degraded = "correction_refused";
        res->degraded = true;
        res->degraded_reason = degraded;
        ROS_WARN("visual_servo: iteration %d: %s: the last good correction stays", it, why.c_str());
        break;
      }
      if (res->position_error <= tolerance && res->orientation_error <= o_.servo.angle_tolerance) {
        converged = true;
        break;
      }
    }
    bool have_correction;
    Eigen::Isometry3d contact_command;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      have_correction = correction_.valid();
      contact_command = correction_.command(target);
      res->correction_translation = correction_.translationAt(target.translation());
      res->correction_angle = correction_.angle();
    }
    if (!have_correction)
      throw GoalError(Result::NO_MEASUREMENT,
                      "no good measurement and no earlier correction (" + degraded + "): stopped at the standoff");
    // ---- contact with the kept correction
    if (!g.stay_at_standoff) {
      setState("contact");
      feedback("contact", it, nullptr, degraded);
      move(contact_command, tip, speed, g.mode, "target");
    }
    feedback("done", it, nullptr, degraded);
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "%s in %d iteration(s): standoff error %.2f mm / %.2f deg, correction %.1f mm / "
                  "%.2f deg%s%s",
                  converged ? "converged" : "not converged", it, res->position_error * 1e3,
                  res->orientation_error * kDeg, res->correction_translation * 1e3, res->correction_angle * kDeg,
                  res->degraded ? ", DEGRADED: " : "", res->degraded_reason.c_str());
    res->message = buf;
    if (!converged && !res->degraded) res->error_code = Result::NOT_CONVERGED;
  }

  void feedback(const std::string& phase, int it, const Measurement* m, const std::string& reason, double pe = 0.0,
                double oe = 0.0) {
    snake_msgs::ServoToFeedback fb;
    fb.phase = phase;
    fb.iteration = static_cast<uint32_t>(it);
    fb.position_error = pe;
    fb.orientation_error = oe;
    fb.measurement_ok = m && m->ok;
    if (m) {
      fb.fitness_rms = m->fitness_rms;
      fb.overlap = m->overlap;
    }
    fb.reason = reason;
    server_.publishFeedback(fb);
  }

  // ------------------------------------------------------------------ diagnostics
  void diagnoseTracking(diagnostic_updater::DiagnosticStatusWrapper& st) {
    std::lock_guard<std::mutex> lock(mutex_);
    const double rate = rate_stamps_.size() > 1
                            ? (rate_stamps_.size() - 1) / (rate_stamps_.back() - rate_stamps_.front()).toSec()
                            : 0.0;
    if (model_points_ == 0) {
      st.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no part model yet (" + o_.model_topic + ")");
    } else if (tracked_.empty()) {
      st.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no cloud tracked yet (" + o_.cloud_topic + ")");
    } else if (!tracked_.back().result.ok()) {
      st.summary(
          diagnostic_msgs::DiagnosticStatus::WARN,
          "last view rejected: " + toString(tracked_.back().result.status) + ": " + tracked_.back().result.message);
    } else {
      st.summary(diagnostic_msgs::DiagnosticStatus::OK, "tracking");
    }
    st.add("model points", model_points_);
    st.add("rate [Hz]", rate);
    st.add("latency [s]", last_latency_);
    st.add("track time [s]", last_track_time_);
    st.add("clouds tracked", tracked_count_);
    for (const auto& kv : rejected_) st.add("rejected: " + toString(kv.first), kv.second);
    if (!tracked_.empty()) {
      const TrackResult& r = tracked_.back().result;
      st.add("last status", toString(r.status));
      st.add("fitness rms [m]", r.fitness_rms);
      st.add("overlap", r.overlap);
      st.add("region fraction", r.region_fraction);
      st.add("constraint", r.constraint);
      st.add("jump [m]", r.jump_translation);
      st.add("jump [deg]", r.jump_angle * kDeg);
    }
  }

  void diagnoseServo(diagnostic_updater::DiagnosticStatusWrapper& st) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!last_degraded_.empty())
      st.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                 "last goal degraded (" + last_degraded_ + "): moved with the last good correction");
    else st.summary(diagnostic_msgs::DiagnosticStatus::OK, state_);
    st.add("state", state_);
    st.add("degraded", last_degraded_);
    st.add("goals succeeded", goals_ok_);
    st.add("goals failed", goals_failed_);
    st.add("last result", last_result_);
    st.add("correction valid", correction_.valid());
    st.add("correction measurements", correction_.measurements());
    st.add("correction [deg]", correction_.angle() * kDeg);
  }

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener listener_;
  actionlib::SimpleActionServer<snake_msgs::ServoToAction> server_;
  std::unique_ptr<actionlib::SimpleActionClient<snake_msgs::MoveToolAction>> move_;
  ros::Publisher camera_pub_, tool_pub_, probe_pub_;
  ros::Subscriber joints_sub_, model_sub_, cloud_sub_;
  diagnostic_updater::Updater updater_;
  ros::Timer diag_timer_;
  snake_vision::ServoNodeOptions o_;

  std::mutex track_mutex_;  // guards tracker_ (one cloud at a time; the model is swapped under it)
  std::unique_ptr<snake_vision::PoseTracker> tracker_;

  std::mutex mutex_;  // guards everything below
  std::condition_variable cond_;
  std::deque<std::pair<ros::Time, double>> joint_speeds_;
  std::deque<Tracked> tracked_;
  std::deque<ros::WallTime> rate_stamps_;
  std::map<TrackStatus, int> rejected_;
  std::size_t model_points_ = 0;
  int tracked_count_ = 0, goals_ok_ = 0, goals_failed_ = 0;
  double last_latency_ = 0.0, last_track_time_ = 0.0;
  snake_vision::ArmCorrection correction_;
  Eigen::Vector3d region_centre_ = Eigen::Vector3d::Zero();
  bool have_region_ = false;
  std::string state_ = "idle", last_result_ = "none", last_degraded_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "visual_servo");
  ServoNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  std::string error;
  if (!node.start(&error)) {
    ROS_FATAL("visual_servo: %s", error.c_str());
    return 1;
  }
  ros::AsyncSpinner spinner(3);
  spinner.start();
  ros::waitForShutdown();
  return 0;
}
