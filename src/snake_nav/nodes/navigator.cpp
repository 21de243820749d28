// navigator: the base's move_base.  Serves the move_base_msgs/MoveBase action `move_base` (rviz's 2D Nav Goal on
// move_base_simple/goal is forwarded to it): plans on the map (`map`, latched, from the localization node) inflated by
// the robot's radius (snake_nav::planPath), follows the plan with snake_nav::PathFollower to cmd_vel within the base's
// limits, slows and stops for what the live `scan` shows ahead, re-plans a blocked path with the scan's points added
// as obstacles, and docks at the work pose (snake_nav::DockEstimator on the scan, turn - drive - turn moves on the
// wheel odometry) when the goal is the configured dock pose.  The pose is tf map -> base_link (localization's map ->
// odom and the driver's odom -> base_link); localization/pose gives the localisation's spread.  Publishes the plan on
// ~plan (nav_msgs/Path), feedback with the current pose, and /diagnostics (planner state, lidar, localisation).
// A scan older than scan_timeout_s stops the base, aborts the goal and reports ERROR.  Never reads sim/.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <actionlib/server/simple_action_server.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/Twist.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/Path.h>
#include <tf2_ros/transform_listener.h>

#include "ros_glue.h"
#include "snake_nav/controller.h"
#include "snake_nav/docking.h"
#include "snake_nav/navigator_options.h"
#include "snake_nav/planner.h"

namespace {

namespace sn = snake_nav;
using Server = actionlib::SimpleActionServer<move_base_msgs::MoveBaseAction>;

enum class State { kIdle, kFollowing, kBlocked, kDockMeasure, kDockTurn1, kDockDrive, kDockTurn2 };

const char* name(State s) {
  switch (s) {
    case State::kIdle: return "idle";
    case State::kFollowing: return "following";
    case State::kBlocked: return "blocked";
    case State::kDockMeasure: return "docking: measuring";
    case State::kDockTurn1: return "docking: turning";
    case State::kDockDrive: return "docking: driving";
    case State::kDockTurn2: return "docking: final turn";
  }
  return "?";
}

double clampAbs(double v, double m) { return std::max(-m, std::min(m, v)); }

class Navigator {
 public:
  Navigator(ros::NodeHandle& nh, ros::NodeHandle& pnh)
      : nh_(nh),
        options_(sn::loadNavigatorOptions(snake_nav_nodes::requiredPath(pnh, "config", "config/navigator.yaml"))),
        follower_(options_.controller, options_.planner.robot_radius),
        dock_(options_.docking),
        listener_(buffer_),
        server_(nh, "move_base", false) {
    cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 5);
    plan_pub_ = pnh.advertise<nav_msgs::Path>("plan", 1, true);
    goal_pub_ = nh.advertise<move_base_msgs::MoveBaseActionGoal>("move_base/goal", 1);
    map_sub_ = nh.subscribe("map", 1, &Navigator::onMap, this);
    scan_sub_ = nh.subscribe("scan", 5, &Navigator::onScan, this);
    loc_sub_ = nh.subscribe("localization/pose", 5, &Navigator::onLocalization, this);
    simple_sub_ = nh.subscribe("move_base_simple/goal", 1, &Navigator::onSimpleGoal, this);
    server_.registerGoalCallback([this] { onGoal(); });
    server_.registerPreemptCallback([this] { onPreempt(); });
    server_.start();
    updater_.setHardwareID("navigator");
    updater_.add("navigator", this, &Navigator::diagnose);
    timer_ = nh.createTimer(ros::Duration(1.0 / options_.control_rate), &Navigator::onTimer, this);
    diag_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_.update(); });
    ROS_INFO("navigator: move_base action server up (robot radius %.3f + %.3f m, v <= %.2f m/s, w <= %.2f rad/s)",
             options_.planner.robot_radius, options_.planner.inflation_margin, options_.controller.max_linear,
             options_.controller.max_angular);
  }

 private:
  // ---- inputs ----
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
    sn::GridMap m;
    m.width = static_cast<int>(msg->info.width);
    m.height = static_cast<int>(msg->info.height);
    m.resolution = msg->info.resolution;
    m.origin_x = msg->info.origin.position.x;
    m.origin_y = msg->info.origin.position.y;
    m.data = msg->data;
    try {
      static_grid_ = std::make_unique<sn::CostGrid>(m, options_.planner);
      map_frame_ok_ = msg->header.frame_id.empty() || msg->header.frame_id == options_.frames.map;
      ROS_INFO("navigator: map %dx%d at %.3f m", m.width, m.height, m.resolution);
    } catch (const std::exception& e) {
      ROS_ERROR("navigator: map refused: %s", e.what());
    }
  }

  void onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
    if (!have_mount_) {
      try {
        base_T_laser_ = snake_nav_nodes::toPose2(
            buffer_.lookupTransform(options_.frames.base, msg->header.frame_id, ros::Time(0)).transform);
        have_mount_ = true;
      } catch (const tf2::TransformException& e) {
        ROS_WARN_THROTTLE(5.0, "navigator: no laser mount yet: %s", e.what());
        return;
      }
    }
    last_scan_ = ros::Time::now();
    ++scans_;
    scan_ = sn::scanPoints(snake_nav_nodes::toScan(*msg, base_T_laser_), options_.docking.max_range);
    if (state_ == State::kDockMeasure && msg->header.stamp > settle_until_) measureDock(msg->header.stamp);
  }

  void onLocalization(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    const auto& c = msg->pose.covariance;
    loc_std_xy_ = std::sqrt(std::max(c[0], c[7]));
    loc_std_yaw_ = std::sqrt(c[35]);
    last_loc_ = ros::Time::now();
  }

  void onSimpleGoal(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    move_base_msgs::MoveBaseActionGoal g;
    g.header.stamp = ros::Time::now();
    g.goal_id.stamp = g.header.stamp;
    g.goal_id.id = "move_base_simple/" + std::to_string(++simple_goals_);
    g.goal.target_pose = *msg;
    goal_pub_.publish(g);
  }

  // ---- goals ----
  void onGoal() {
    const move_base_msgs::MoveBaseGoalConstPtr goal = server_.acceptNewGoal();
    goal_ = goal->target_pose;
    goal_start_ = ros::Time::now();
    replans_ = 0;
    dock_moves_ = 0;
    have_dock_odom_ = false;
    const std::string& f = goal_.header.frame_id;
    if (!f.empty() && f != options_.frames.map) {
      try {
        geometry_msgs::PoseStamped in = goal_;
        in.header.stamp = ros::Time(0);
        goal_ = buffer_.transform(in, options_.frames.map, ros::Duration(0.2));
      } catch (const tf2::TransformException& e) {
        return abort("goal frame '" + f + "' has no transform to '" + options_.frames.map + "': " + e.what());
      }
    }
    const double yaw = tf2::getYaw(goal_.pose.orientation);
    goal_pose_ = {goal_.pose.position.x, goal_.pose.position.y, std::isfinite(yaw) ? yaw : 0.0};
    if (!std::isfinite(goal_pose_.x) || !std::isfinite(goal_pose_.y)) return abort("goal is not finite");
    const sn::DockingOptions& d = options_.docking;
    docking_ = d.enabled &&
               std::hypot(goal_pose_.x - d.dock_pose.x, goal_pose_.y - d.dock_pose.y) <= d.capture_radius &&
               std::abs(sn::wrapAngle(goal_pose_.yaw - d.dock_pose.yaw)) <= d.capture_yaw;
    if (docking_) goal_pose_ = d.dock_pose;
    if (!lidarOk()) return abort("lidar lost: no scan for over " + std::to_string(options_.scan_timeout) + " s");
    ROS_INFO("navigator: goal (%.3f, %.3f, %.1f deg)%s", goal_pose_.x, goal_pose_.y, goal_pose_.yaw * 180 / M_PI,
             docking_ ? ", docking at the work pose" : "");
    plan(false);
  }

  void onPreempt() {
    stop();
    state_ = State::kIdle;
    last_result_ = "preempted";
    server_.setPreempted();
  }

  void abort(const std::string& reason) {
    stop();
    state_ = State::kIdle;
    last_result_ = "aborted: " + reason;
    ROS_WARN("navigator: goal aborted: %s", reason.c_str());
    if (server_.isActive()) server_.setAborted(move_base_msgs::MoveBaseResult(), reason);
  }

  void succeed(const std::string& how) {
    stop();
    state_ = State::kIdle;
    last_result_ = "succeeded: " + how;
    ROS_INFO("navigator: goal reached (%s)", how.c_str());
    if (server_.isActive()) server_.setSucceeded(move_base_msgs::MoveBaseResult(), how);
  }

  /// Plans from the current pose; with @p with_scan the live scan's points are obstacles too.
  void plan(bool with_scan) {
    if (!static_grid_) return abort("no map received on 'map'");
    sn::Pose2 pose;
    std::string error;
    if (!currentPose(&pose, &error, options_.pose_timeout)) return abort("no localisation: " + error);
    sn::CostGrid grid = *static_grid_;
    if (with_scan) grid.addObstacles(scanInMap(pose));
    const sn::PlanResult r = sn::planPath(grid, {pose.x, pose.y}, {goal_pose_.x, goal_pose_.y});
    last_plan_ms_ = r.milliseconds;
    last_plan_status_ = sn::toString(r.status);
    if (r.status != sn::PlanStatus::kOk) return abort("planner: " + r.reason);
    path_length_ = r.length;
    follower_.setPath(r.path, goal_pose_.yaw);
    nav_msgs::Path path;
    path.header.stamp = ros::Time::now();
    path.header.frame_id = options_.frames.map;
    for (const sn::Point2& p : r.path) {
      geometry_msgs::PoseStamped ps;
      ps.header = path.header;
      ps.pose.position.x = p.x;
      ps.pose.position.y = p.y;
      ps.pose.orientation.w = 1.0;
      path.poses.push_back(ps);
    }
    plan_pub_.publish(path);
    ++plans_;
    state_ = State::kFollowing;
    ROS_INFO("navigator: plan %zu points, %.2f m, %zu cells, %.1f ms%s", r.path.size(), r.length, r.expanded,
             r.milliseconds, with_scan ? " (around the scan's obstacles)" : "");
  }

  // ---- helpers ----
  bool lidarOk() const {
    return !last_scan_.isZero() && (ros::Time::now() - last_scan_).toSec() <= options_.scan_timeout;
  }

  /// tf map -> base_link now; @p wait: how long to wait for it to appear (the tf listener has its own thread).
  bool currentPose(sn::Pose2* pose, std::string* error, double wait = 0.0) {
    try {
      const geometry_msgs::TransformStamped t =
          buffer_.lookupTransform(options_.frames.map, options_.frames.base, ros::Time(0), ros::Duration(wait));
      if ((ros::Time::now() - t.header.stamp).toSec() > options_.pose_timeout + 0.2) {
        *error = "tf " + options_.frames.map + " -> " + options_.frames.base + " is stale";
        return false;
      }
      *pose = snake_nav_nodes::toPose2(t.transform);
      return true;
    } catch (const tf2::TransformException& e) {
      *error = e.what();
      return false;
    }
  }

  bool odomPose(sn::Pose2* pose) {
    try {
      *pose = snake_nav_nodes::toPose2(
          buffer_.lookupTransform(options_.frames.odom, options_.frames.base, ros::Time(0)).transform);
      return true;
    } catch (const tf2::TransformException&) {
      return false;
    }
  }

  std::vector<sn::Point2> scanInMap(const sn::Pose2& pose) const {
    std::vector<sn::Point2> out;
    out.reserve(scan_.size());
    for (const sn::Point2& p : scan_) {
      const sn::Pose2 q = sn::compose(pose, {p.x, p.y, 0.0});
      out.push_back({q.x, q.y});
    }
    return out;
  }

  void command(double v, double w) {
    geometry_msgs::Twist t;
    t.linear.x = clampAbs(v, options_.controller.max_linear);
    t.angular.z = clampAbs(w, options_.controller.max_angular);
    cmd_pub_.publish(t);
    v_ = t.linear.x;
    w_ = t.angular.z;
    watchStall();
  }

  /// A base that does not follow a motion command (a driver fault, a wheel stuck) for stall_timeout_s aborts the goal.
  void watchStall() {
    if (std::abs(v_) < 1e-4 && std::abs(w_) < 1e-4) {
      stall_since_ = ros::Time();
      return;
    }
    sn::Pose2 odom;
    if (!odomPose(&odom)) return;
    const ros::Time now = ros::Time::now();
    if (stall_since_.isZero() || std::hypot(odom.x - stall_ref_.x, odom.y - stall_ref_.y) > options_.stall_distance ||
        std::abs(sn::wrapAngle(odom.yaw - stall_ref_.yaw)) > options_.stall_angle) {
      stall_since_ = now;
      stall_ref_ = odom;
      return;
    }
    if ((now - stall_since_).toSec() > options_.stall_timeout && state_ != State::kIdle) {
      ++stalls_;
      stall_since_ = ros::Time();
      abort("the base does not follow cmd_vel (odometry still for " +
            std::to_string(options_.stall_timeout).substr(0, 4) + " s: base driver fault?)");
    }
  }
  void stop() { command(0.0, 0.0); }
  ros::Time stall_since_;
  sn::Pose2 stall_ref_;
  std::uint64_t stalls_ = 0;

  // ---- control loop ----
  void onTimer(const ros::TimerEvent&) {
    if (state_ == State::kIdle) return;
    if (!lidarOk()) {
      return abort("lidar lost: no scan for over " + std::to_string(options_.scan_timeout).substr(0, 4) +
                   " s: base stopped");
    }
    if ((ros::Time::now() - goal_start_).toSec() > options_.goal_timeout) return abort("goal timeout");
    sn::Pose2 pose;
    std::string error;
    if (!currentPose(&pose, &error)) {
      stop();
      ROS_WARN_THROTTLE(2.0, "navigator: base stopped: %s", error.c_str());
      return;
    }
    pose_ = pose;
    move_base_msgs::MoveBaseFeedback fb;
    fb.base_position.header.stamp = ros::Time::now();
    fb.base_position.header.frame_id = options_.frames.map;
    const geometry_msgs::Transform t = snake_nav_nodes::toTransform(pose);
    fb.base_position.pose.position.x = t.translation.x;
    fb.base_position.pose.position.y = t.translation.y;
    fb.base_position.pose.orientation = t.rotation;
    if (server_.isActive()) server_.publishFeedback(fb);

    switch (state_) {
      case State::kFollowing: {
        const sn::ControlCommand c = follower_.update(pose, scan_, scanInMap(pose));
        control_state_ = c.state;
        free_distance_ = c.free_distance;
        if (c.reached) {
          if (docking_) {
            startDockMeasure();
          } else {
            succeed("within " + std::to_string(options_.controller.xy_tolerance) + " m");
          }
          return;
        }
        if (c.blocked || c.stopped_for_obstacle) {
          stop();
          ++blocked_events_;
          state_ = State::kBlocked;
          blocked_since_ = ros::Time::now();
          ROS_WARN("navigator: path %s: stopping to re-plan", c.blocked ? "blocked" : "obstructed ahead");
          return;
        }
        command(c.v, c.w);
        return;
      }
      case State::kBlocked: {
        stop();
        if ((ros::Time::now() - blocked_since_).toSec() < options_.blocked_wait) return;
        if (++replans_ > options_.max_replans)
          return abort("path blocked: " + std::to_string(options_.max_replans) + " re-plans did not clear it");
        plan(true);
        return;
      }
      case State::kDockMeasure: stop(); return;
      case State::kDockTurn1:
      case State::kDockTurn2:
      case State::kDockDrive: dockMove(); return;
      case State::kIdle: return;
    }
  }

  // ---- docking ----
  void startDockMeasure() {
    stop();
    state_ = State::kDockMeasure;
    dock_samples_.clear();
    settle_until_ = ros::Time::now() + ros::Duration(0.4);
  }

  void measureDock(const ros::Time& stamp) {
    (void)stamp;
    sn::Pose2 odom;
    if (!odomPose(&odom)) return;
    sn::Pose2 prior;
    if (have_dock_odom_) {
      prior = sn::compose(dock_T_odom_, odom);
    } else {
      prior = sn::compose(sn::inverse(options_.docking.dock_pose), pose_);
    }
    const sn::DockEstimate e = dock_.estimate(scan_, prior);
    if (!e.ok) {
      if (++dock_failures_in_row_ > 3 * options_.docking.average_scans) {
        dock_failures_in_row_ = 0;
        return abort("docking: " + e.reason);
      }
      return;
    }
    dock_failures_in_row_ = 0;
    dock_samples_.push_back(sn::compose(e.dock_T_base, sn::inverse(odom)));  // dock_T_odom of this scan
    dock_rms_ = e.rms;
    if (static_cast<int>(dock_samples_.size()) < options_.docking.average_scans) return;
    dock_T_odom_ = sn::averagePoses(dock_samples_);
    have_dock_odom_ = true;
    const sn::Pose2 dock_T_base = sn::compose(dock_T_odom_, odom);
    dock_estimate_ = dock_T_base;
    if (std::hypot(dock_T_base.x, dock_T_base.y) > options_.docking.max_correction) {
      return abort("docking: the registration puts the base " +
                   std::to_string(std::hypot(dock_T_base.x, dock_T_base.y)) +
                   " m from the dock (over max_correction_m)");
    }
    const sn::DockMove m = sn::planDockMove(dock_T_base, options_.docking.xy_tolerance, options_.docking.yaw_tolerance);
    ROS_INFO("navigator: dock estimate x %.4f y %.4f yaw %.3f deg (rms %.1f mm), move %d", dock_T_base.x, dock_T_base.y,
             dock_T_base.yaw * 180 / M_PI, 1e3 * e.rms, dock_moves_);
    if (m.done) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "docked: %.1f mm, %.3f deg from the dock by the scan after %d moves",
                    1e3 * std::hypot(dock_T_base.x, dock_T_base.y), std::abs(dock_T_base.yaw) * 180 / M_PI,
                    dock_moves_);
      return succeed(buf);
    }
    if (++dock_moves_ > options_.docking.max_moves) return abort("docking: not within tolerance after max_moves");
    // Targets in odom.
    move_yaw1_ = sn::wrapAngle(odom.yaw + m.first_turn);
    move_start_ = odom;
    move_distance_ = m.distance;
    move_yaw2_ = sn::wrapAngle(move_yaw1_ + m.last_turn);
    state_ = std::abs(m.first_turn) > options_.docking.odom_yaw_tolerance ? State::kDockTurn1 : State::kDockDrive;
    if (state_ == State::kDockDrive) move_start_ = odom;
    if (std::abs(m.distance) <= options_.docking.odom_xy_tolerance) state_ = State::kDockTurn2;
  }

  void dockMove() {
    sn::Pose2 odom;
    if (!odomPose(&odom)) return stop();
    const sn::DockingOptions& d = options_.docking;
    auto turnTo = [&](double target) {
      const double err = sn::wrapAngle(target - odom.yaw);
      if (std::abs(err) <= d.odom_yaw_tolerance) return true;
      double w = clampAbs(1.5 * err, d.move_angular);
      if (std::abs(w) < 0.004) w = std::copysign(0.004, err);
      command(0.0, w);
      return false;
    };
    if (state_ == State::kDockTurn1) {
      if (turnTo(move_yaw1_)) {
        stop();
        move_start_ = odom;
        state_ = std::abs(move_distance_) > d.odom_xy_tolerance ? State::kDockDrive : State::kDockTurn2;
      }
    } else if (state_ == State::kDockDrive) {
      const double s =
          (odom.x - move_start_.x) * std::cos(move_yaw1_) + (odom.y - move_start_.y) * std::sin(move_yaw1_);
      const double err = move_distance_ - s;
      if (std::abs(err) <= d.odom_xy_tolerance) {
        stop();
        state_ = State::kDockTurn2;
        return;
      }
      double v = clampAbs(1.0 * err, d.move_linear);
      if (std::abs(v) < 0.003) v = std::copysign(0.003, err);
      command(v, clampAbs(1.5 * sn::wrapAngle(move_yaw1_ - odom.yaw), 0.05));
    } else if (state_ == State::kDockTurn2) {
      if (turnTo(move_yaw2_)) startDockMeasure();
    }
  }

  // ---- diagnostics ----
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& s) {
    using diagnostic_msgs::DiagnosticStatus;
    const double scan_age = last_scan_.isZero() ? -1.0 : (ros::Time::now() - last_scan_).toSec();
    const bool loc_fresh = !last_loc_.isZero() && (ros::Time::now() - last_loc_).toSec() < 2.0;
    sn::Pose2 pose_now;
    std::string pose_error;
    const bool have_pose = currentPose(&pose_now, &pose_error);
    if (!lidarOk()) {
      s.summary(DiagnosticStatus::ERROR, last_scan_.isZero()
                                             ? "no scan received: cannot navigate"
                                             : "lidar lost: no scan for over scan_timeout_s, base stopped");
    } else if (!static_grid_) {
      s.summary(DiagnosticStatus::ERROR, "no map on 'map'");
    } else if (!have_pose) {
      s.summary(DiagnosticStatus::WARN,
                "no pose (tf " + options_.frames.map + " -> " + options_.frames.base + "): " + pose_error);
    } else if (!loc_fresh) {
      s.summary(DiagnosticStatus::WARN, "no localization/pose for 2 s");
    } else if (loc_std_xy_ > options_.warn_std_xy) {
      s.summary(DiagnosticStatus::WARN, "localisation spread above warn_std_xy_m");
    } else {
      s.summary(DiagnosticStatus::OK, name(state_));
    }
    s.add("state", name(state_));
    s.add("control", control_state_);
    s.add("goal_x_m", goal_pose_.x);
    s.add("goal_y_m", goal_pose_.y);
    s.add("goal_yaw_deg", goal_pose_.yaw * 180 / M_PI);
    s.add("docking", docking_ ? "true" : "false");
    s.add("x_m", pose_.x);
    s.add("y_m", pose_.y);
    s.add("yaw_deg", pose_.yaw * 180 / M_PI);
    s.add("plans", plans_);
    s.add("replans", replans_);
    s.add("blocked_events", blocked_events_);
    s.add("last_plan", last_plan_status_);
    s.add("last_plan_ms", last_plan_ms_);
    s.add("path_length_m", path_length_);
    s.add("free_distance_m", free_distance_);
    s.add("scan_age_s", scan_age);
    s.add("scans", scans_);
    s.add("localization_std_xy_m", loc_std_xy_);
    s.add("localization_std_yaw_deg", loc_std_yaw_ * 180 / M_PI);
    s.add("dock_x_m", dock_estimate_.x);
    s.add("dock_y_m", dock_estimate_.y);
    s.add("dock_yaw_deg", dock_estimate_.yaw * 180 / M_PI);
    s.add("dock_rms_m", dock_rms_);
    s.add("dock_moves", dock_moves_);
    s.add("stalls", stalls_);
    s.add("cmd_v_m_s", v_);
    s.add("cmd_w_rad_s", w_);
    s.add("last_result", last_result_);
  }

  ros::NodeHandle nh_;
  sn::NavigatorOptions options_;
  sn::PathFollower follower_;
  sn::DockEstimator dock_;
  tf2_ros::Buffer buffer_;
  tf2_ros::TransformListener listener_;
  Server server_;
  diagnostic_updater::Updater updater_;
  ros::Publisher cmd_pub_, plan_pub_, goal_pub_;
  ros::Subscriber map_sub_, scan_sub_, loc_sub_, simple_sub_;
  ros::Timer timer_, diag_timer_;

  std::unique_ptr<sn::CostGrid> static_grid_;
  bool map_frame_ok_ = true;
  bool have_mount_ = false;
  sn::Pose2 base_T_laser_;
  std::vector<sn::Point2> scan_;
  ros::Time last_scan_, last_loc_;
  std::uint64_t scans_ = 0, simple_goals_ = 0, plans_ = 0, blocked_events_ = 0;
  double loc_std_xy_ = 0.0, loc_std_yaw_ = 0.0;

  State state_ = State::kIdle;
  geometry_msgs::PoseStamped goal_;
  sn::Pose2 goal_pose_, pose_;
  bool docking_ = false;
  ros::Time goal_start_, blocked_since_, settle_until_;
  int replans_ = 0;
  std::string control_state_ = "-", last_plan_status_ = "-", last_result_ = "-";
  double last_plan_ms_ = 0.0, path_length_ = 0.0, free_distance_ = 0.0, v_ = 0.0, w_ = 0.0;

  std::vector<sn::Pose2> dock_samples_;
  sn::Pose2 dock_T_odom_, dock_estimate_;
  bool have_dock_odom_ = false;
  int dock_moves_ = 0, dock_failures_in_row_ = 0;
  double dock_rms_ = 0.0;
  sn::Pose2 move_start_;
  double move_yaw1_ = 0.0, move_yaw2_ = 0.0, move_distance_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "navigator");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    Navigator navigator(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("navigator: %s", e.what());
    return 1;
  }
  return 0;
}
