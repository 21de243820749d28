// capture: the multi-view capture node over snake_vision's core (issue 14).  Serves snake_msgs/CaptureScene on
// ~capture_scene: for each viewpoint (the goal's camera poses, or the default set of config/vision_capture.yaml
// around the region of interest) it moves the camera there through arm_motion's move_tool (camera pose -> tool0
// pose through the hand-eye transform), waits until every joint of joint_states is slower than settle_velocity,
// averages frames_per_view clouds of camera/depth/points taken after that and keeps the view with its FK camera pose
// (tf of tool0 at the cloud's stamp x hand-eye), published on ~views (snake_msgs/CaptureView: a bag of ~views,
// ~merged_cloud, ~scan_plan and ~surface_marker is one capture whole, which vision_offline --bag registers again).
// Then registration (registerViews), the merged cloud published latched on ~merged_cloud and written with the views
// and poses.txt (writeCapture) into ~output_dir/capture_<n>, and, when part_model.enabled, the part model:
// segmentation, B-spline surface (~surface_marker), scan plan (~scan_plan, ~scan_plan_markers, latched), the part
// written beside the capture (writePartModel: part.pcd, surface.ply, surface.yaml).
// Parameters: ~config (config/vision_capture.yaml), ~vision_config (config/vision.yaml), ~output_dir,
// ~hand_eye_file ("" = tool0 -> camera_frame from tf, the URDF's nominal mounting), ~hand_eye_save_file (where
// ~save_hand_eye writes; "" = ~hand_eye_file, or output_dir/hand_eye.yaml when that is empty too).
// After each capture of at least 3 registered views whose tool turns by 1 deg or more, the camera mounting is
// estimated from the registered against the FK poses (estimateHandEye) and reported in the result; the service
// ~save_hand_eye (std_srvs/Trigger) writes the last estimate as a calibration file (writeHandEyeFile), reads it back
// through the validated reader the node loads ~hand_eye_file with, and names the file in its answer.
#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/simple_action_server.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <pcl_conversions/pcl_conversions.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/Marker.h>
#include <visualization_msgs/MarkerArray.h>

#include <pcl/conversions.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "snake_msgs/CaptureSceneAction.h"
#include "snake_msgs/CaptureView.h"
#include "snake_msgs/MoveToolAction.h"
#include "snake_msgs/ScanPlan.h"
#include "snake_vision/capture_io.h"
#include "snake_vision/capture_options.h"
#include "snake_vision/capture_ros.h"
#include "snake_vision/hand_eye.h"
#include "snake_vision/part_model.h"
#include "snake_vision/registration.h"
#include "snake_vision/scan_plan.h"
#include "snake_vision/segmentation.h"
#include "snake_vision/surface.h"
#include "snake_vision/vision_options.h"

namespace {

using snake_vision::Cloud;

/** @brief A refusal or failure of one goal, with the message the result carries. */
struct GoalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

bool finitePose(const geometry_msgs::Pose& p, std::string* what) {
  if (!std::isfinite(p.position.x) || !std::isfinite(p.position.y) || !std::isfinite(p.position.z)) {
    *what = "pose.position: not finite";
    return false;
  }
  const auto& q = p.orientation;
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w)) {
    *what = "pose.orientation: not finite";
    return false;
  }
  if (std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w) < 0.5) {
    *what = "pose.orientation: not a unit quaternion";
    return false;
  }
  return true;
}

class CaptureNode {
 public:
  CaptureNode(ros::NodeHandle nh, ros::NodeHandle pnh)
      : nh_(nh),
        pnh_(pnh),
        tf_(ros::Duration(120.0)),
        listener_(tf_),
        server_(
            pnh, "capture_scene", [this](const snake_msgs::CaptureSceneGoalConstPtr& g) { execute(g); }, false) {}

  /** @brief Loads the options, connects everything; false with @p error naming the problem. */
  bool start(std::string* error) {
    std::string config, vision_config;
    pnh_.param<std::string>("config", config, "");
    pnh_.param<std::string>("vision_config", vision_config, "");
    pnh_.param<std::string>("output_dir", output_dir_, "");
    pnh_.param<std::string>("hand_eye_file", hand_eye_file_, "");
    pnh_.param<std::string>("hand_eye_save_file", hand_eye_save_file_, "");
    if (hand_eye_save_file_.empty()) hand_eye_save_file_ = hand_eye_file_;
    if (hand_eye_save_file_.empty() && !output_dir_.empty())
      hand_eye_save_file_ = (std::filesystem::path(output_dir_) / "hand_eye.yaml").string();
    try {
      if (config.empty()) throw std::runtime_error("~config: not set (config/vision_capture.yaml)");
      if (vision_config.empty()) throw std::runtime_error("~vision_config: not set (config/vision.yaml)");
      o_ = snake_vision::loadCaptureNodeOptions(config);
      vo_ = snake_vision::loadVisionOptions(vision_config);
      if (!hand_eye_file_.empty()) {
        hand_eye_ = snake_vision::readHandEyeFile(hand_eye_file_);
        have_hand_eye_ = true;
      }
    } catch (const std::exception& e) {
      *error = e.what();
      return false;
    }
    move_ = std::make_unique<actionlib::SimpleActionClient<snake_msgs::MoveToolAction>>(nh_, o_.move_action, false);
    joints_sub_ = nh_.subscribe(o_.joint_states_topic, 50, &CaptureNode::onJoints, this);
    merged_pub_ = pnh_.advertise<sensor_msgs::PointCloud2>(o_.merged_topic, 1, true);
    surface_pub_ = pnh_.advertise<visualization_msgs::Marker>("surface_marker", 1, true);
    plan_pub_ = pnh_.advertise<snake_msgs::ScanPlan>("scan_plan", 1, true);
    views_pub_ = pnh_.advertise<snake_msgs::CaptureView>("views", 16);
    plan_markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("scan_plan_markers", 1, true);
    save_hand_eye_srv_ = pnh_.advertiseService("save_hand_eye", &CaptureNode::saveHandEye, this);
    updater_.setHardwareID("snake_vision");
    updater_.add("capture", this, &CaptureNode::diagnose);
    diag_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_.update(); });
    server_.start();
    ROS_INFO("capture: ready (%s, move through %s, output %s)", config.c_str(), o_.move_action.c_str(),
             output_dir_.empty() ? "none" : output_dir_.c_str());
    return true;
  }

 private:
  // ------------------------------------------------------------------ inputs
  void onJoints(const sensor_msgs::JointState::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    double v = 0.0;
    if (msg->velocity.size() == msg->position.size() && !msg->velocity.empty()) {
      for (double x : msg->velocity) v = std::max(v, std::fabs(x));
    } else if (last_joints_ && last_joints_->position.size() == msg->position.size()) {
      const double dt = (msg->header.stamp - last_joints_->header.stamp).toSec();
      if (dt <= 0.0) return;
      for (std::size_t i = 0; i < msg->position.size(); ++i)
        v = std::max(v, std::fabs(msg->position[i] - last_joints_->position[i]) / dt);
    } else {
      last_joints_ = msg;
      return;
    }
    last_joints_ = msg;
    joint_speeds_.emplace_back(msg->header.stamp, v);
    if (joint_speeds_.size() > 200) joint_speeds_.pop_front();
    cond_.notify_all();
  }

  void onCloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (msg->header.stamp < cloud_after_) return;
    clouds_.push_back(msg);
    cond_.notify_all();
  }

  /** @brief Waits (condition variable, no fixed sleep) until @p done holds; false after @p timeout_s. */
  template <class F>
  bool waitFor(std::unique_lock<std::mutex>& lock, double timeout_s, F done) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (!done()) {
      if (!ros::ok() || server_.isPreemptRequested()) return false;
      if (ros::WallTime::now() > end) return false;
      cond_.wait_for(lock, std::chrono::milliseconds(100));
    }
    return true;
  }

  void feedback(const std::string& stage, std::size_t view, std::size_t total) {
    snake_msgs::CaptureSceneFeedback fb;
    fb.stage = stage;
    fb.view = static_cast<uint32_t>(view);
    fb.views_total = static_cast<uint32_t>(total);
    fb.progress = total ? std::min(1.0, static_cast<double>(view) / total) : 0.0;
    server_.publishFeedback(fb);
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = stage + " " + std::to_string(view) + "/" + std::to_string(total);
  }

  Eigen::Isometry3d lookup(const std::string& target, const std::string& source, const ros::Time& stamp) {
    return tf2::transformToEigen(tf_.lookupTransform(target, source, stamp, ros::Duration(o_.tf_timeout_s)));
  }

  // ------------------------------------------------------------------ the goal
  void execute(const snake_msgs::CaptureSceneGoalConstPtr& goal) {
    snake_msgs::CaptureSceneResult result;
    try {
      run(*goal, &result);
      result.success = true;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        last_result_ = result.message;
        state_ = "idle";
        ++captures_ok_;
      }
      server_.setSucceeded(result, result.message);
    } catch (const std::exception& e) {
      result.success = false;
      result.message = e.what();
      ROS_WARN("capture: %s", e.what());
      {
        std::lock_guard<std::mutex> lock(mutex_);
        last_result_ = result.message;
        state_ = "idle";
        ++captures_failed_;
      }
      if (server_.isPreemptRequested()) server_.setPreempted(result, result.message);
      else server_.setAborted(result, result.message);
    }
  }

  void run(const snake_msgs::CaptureSceneGoal& goal, snake_msgs::CaptureSceneResult* result) {
    // Inputs first: a bad viewpoint is refused before the arm moves.
    if (!std::isfinite(goal.voxel_size) || goal.voxel_size < 0.0 || goal.voxel_size > 0.1)
      throw GoalError("voxel_size: must be in [0, 0.1] m (0: default)");
    std::vector<Eigen::Isometry3d> cameras;
    for (std::size_t i = 0; i < goal.viewpoints.size(); ++i) {
      const auto& vp = goal.viewpoints[i];
      const std::string name = "viewpoints[" + std::to_string(i) + "]";
      std::string what;
      if (!finitePose(vp.pose, &what)) throw GoalError(name + "." + what);
      const std::string frame = vp.header.frame_id.empty() ? o_.world_frame : vp.header.frame_id;
      Eigen::Isometry3d world_T_frame;
      try {
        world_T_frame = lookup(o_.world_frame, frame, ros::Time(0));
      } catch (const tf2::TransformException& e) {
        throw GoalError(name + ".header.frame_id: no transform from '" + frame + "' to '" + o_.world_frame +
                        "': " + e.what());
      }
      Eigen::Isometry3d p;
      tf2::fromMsg(vp.pose, p);
      p.linear() = Eigen::Quaterniond(p.linear()).normalized().toRotationMatrix();
      cameras.push_back(world_T_frame * p);
    }
    if (cameras.empty()) cameras = snake_vision::defaultViewpoints(o_.viewpoints);
    Eigen::Isometry3d tool_T_camera = hand_eye_;
    if (!have_hand_eye_) {
      try {
        tool_T_camera = lookup(o_.tool_frame, o_.camera_frame, ros::Time(0));
      } catch (const tf2::TransformException& e) {
        throw GoalError("hand-eye: no transform " + o_.tool_frame + " -> " + o_.camera_frame + ": " + e.what());
      }
    }
    if (!move_->waitForServer(ros::Duration(o_.server_wait_s)))
      throw GoalError("no move action server '" + o_.move_action + "'");

    const std::size_t n = cameras.size();
    const int capture_number = ++capture_count_;
    std::vector<snake_vision::CapturedView> views;
    std::vector<std::string> problems;
    for (std::size_t i = 0; i < n; ++i) {
      char id[32];
      std::snprintf(id, sizeof id, "view_%03zu", i);
      // ---- move
      feedback("moving", i, n);
      snake_msgs::MoveToolGoal mg;
      mg.target.header.frame_id = o_.world_frame;
      mg.target.header.stamp = ros::Time(0);
      mg.target.pose = tf2::toMsg(cameras[i] * tool_T_camera.inverse());
      mg.tip_frame = o_.tool_frame;
      mg.mode = snake_msgs::MoveToolGoal::FREE;
      mg.speed_scale = o_.speed_scale;
      move_->sendGoal(mg);
      bool finished = false;
      const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(o_.move_timeout_s);
      while (ros::ok() && ros::WallTime::now() < end) {
        if (server_.isPreemptRequested()) {
          move_->cancelGoal();
          throw GoalError("preempted while moving to " + std::string(id));
        }
        if (move_->waitForResult(ros::Duration(0.1))) {
          finished = true;
          break;
        }
      }
      if (!finished) {
        move_->cancelGoal();
        throw GoalError(std::string(id) + ": the move did not finish within move_timeout_s");
      }
      const auto mr = move_->getResult();
      if (move_->getState() != actionlib::SimpleClientGoalState::SUCCEEDED || !mr ||
          mr->error_code != snake_msgs::MoveToolResult::SUCCESS) {
        const std::string why = std::string(id) + ": move failed (" + (mr ? mr->message : "no result") + "), left out";
        ROS_WARN("capture: %s", why.c_str());
        problems.push_back(why);
        continue;
      }
      const ros::Time moved = ros::Time::now();
      // ---- settle: settle_samples consecutive joint states after the move, every joint slower than the limit
      feedback("settling", i, n);
      std::unique_lock<std::mutex> lock(mutex_);
      const bool settled = waitFor(lock, o_.settle_timeout_s, [&] {
        int quiet = 0;
        for (auto it = joint_speeds_.rbegin(); it != joint_speeds_.rend() && it->first >= moved; ++it) {
          if (it->second >= o_.settle_velocity) return false;
          if (++quiet >= o_.settle_samples) return true;
        }
        return false;
      });
      if (server_.isPreemptRequested()) throw GoalError("preempted while settling at " + std::string(id));
      if (!settled) {
        lock.unlock();
        const std::string why = std::string(id) + ": the arm did not settle within settle_timeout_s, left out";
        ROS_WARN("capture: %s", why.c_str());
        problems.push_back(why);
        continue;
      }
      // ---- capture: frames stamped after the arm settled (the camera renders only while subscribed)
      clouds_.clear();
      cloud_after_ = joint_speeds_.back().first;
      lock.unlock();
      feedback("capturing", i, n);
      ros::Subscriber cloud_sub = nh_.subscribe(o_.cloud_topic, 2, &CaptureNode::onCloud, this);
      lock.lock();
      const bool got =
          waitFor(lock, o_.cloud_timeout_s, [&] { return static_cast<int>(clouds_.size()) >= o_.frames_per_view; });
      std::vector<sensor_msgs::PointCloud2::ConstPtr> msgs(clouds_.begin(), clouds_.end());
      clouds_.clear();
      lock.unlock();
      cloud_sub.shutdown();
      if (server_.isPreemptRequested()) throw GoalError("preempted while capturing " + std::string(id));
      if (!got || msgs.empty()) {
        const std::string why = std::string(id) + ": no cloud on " + o_.cloud_topic + " within cloud_timeout_s";
        ROS_WARN("capture: %s", why.c_str());
        problems.push_back(why);
        continue;
      }
      std::vector<Cloud::ConstPtr> frames;
      for (const auto& m : msgs) {
        Cloud::Ptr c(new Cloud);
        pcl::fromROSMsg(*m, *c);
        frames.push_back(c);
      }
      snake_vision::CapturedView view;
      view.id = id;
      try {
        view.cloud = snake_vision::averageFrames(frames);
      } catch (const std::invalid_argument&) {  // unorganised or differing frames: the last one alone
        view.cloud.reset(new Cloud(*frames.back()));
      }
      try {
        view.fk_pose = lookup(o_.world_frame, o_.tool_frame, msgs.back()->header.stamp) * tool_T_camera;
      } catch (const tf2::TransformException& e) {
        const std::string why = std::string(id) + ": no FK pose at the cloud's stamp: " + e.what();
        ROS_WARN("capture: %s", why.c_str());
        problems.push_back(why);
        continue;
      }
      ROS_INFO("capture: %s: %zu frames averaged, camera at (%.3f, %.3f, %.3f)", id, frames.size(),
               view.fk_pose.translation().x(), view.fk_pose.translation().y(), view.fk_pose.translation().z());
      if (views_pub_.getNumSubscribers() > 0)  // a full view is 15 MB: converted only for a listener (a bag recorder)
        views_pub_.publish(snake_vision::toViewMsg(view, capture_number, i, n, frames.size(), msgs.back()->header.stamp,
                                                   tool_T_camera, o_.world_frame, o_.camera_frame, o_.tool_frame));
      views.push_back(view);
    }
    if (views.empty()) throw GoalError("no view captured: " + join(problems));

    // ---- registration
    feedback("registering", n, n);
    snake_vision::RegistrationOptions ro = vo_.registration;
    if (goal.voxel_size > 0.0) ro.voxel_size = goal.voxel_size;
    const snake_vision::RegistrationResult reg = snake_vision::registerViews(views, ro);
    for (const auto& v : reg.views) {
      if (v.used) {
        ROS_INFO("capture: %s registered: correction %.1f mm %.2f deg, fitness %.2f mm, overlap %.2f", v.id.c_str(),
                 1e3 * v.correction_translation, v.correction_angle * 180.0 / M_PI, 1e3 * v.fitness_rms, v.overlap);
      } else {
        const std::string why = v.id + ": registration failed: " + v.reason + ", left out";
        ROS_WARN("capture: %s", why.c_str());
        problems.push_back(why);
        feedback("rejected " + v.id, n, n);
      }
    }
    if (reg.views_used == 0 || !reg.merged) throw GoalError("no view registered: " + join(problems));
    const std::string hand_eye_sentence = estimateMounting(views, reg, tool_T_camera);

    // ---- merge: publish latched, write the files
    feedback("merging", n, n);
    sensor_msgs::PointCloud2 out;
    pcl::toROSMsg(*reg.merged, out);
    out.header.frame_id = o_.world_frame;
    out.header.stamp = ros::Time::now();
    merged_pub_.publish(out);
    result->views_used = static_cast<uint32_t>(reg.views_used);
    result->fitness_rms = reg.fitness_rms;
    result->cloud_topic = merged_pub_.getTopic();
    std::string capture_dir;
    if (!output_dir_.empty()) {
      snake_vision::Capture capture;
      capture.frame = o_.world_frame;
      capture.hand_eye = tool_T_camera;
      capture.views = views;
      capture.merged = reg.merged;
      snake_vision::applyRegistration(reg, &capture);
      char name[64];
      std::snprintf(name, sizeof name, "capture_%03d_%u", capture_number, out.header.stamp.sec);
      const std::string dir = (std::filesystem::path(output_dir_) / name).string();
      snake_vision::writeCapture(dir, capture);  // throws naming the file
      result->file = dir + "/merged.pcd";
      capture_dir = dir;
    }
    std::ostringstream msg;
    msg << reg.views_used << " of " << n << " views registered, fitness RMS " << 1e3 * reg.fitness_rms << " mm, "
        << reg.merged->size() << " points";
    if (!problems.empty()) msg << "; " << join(problems);
    msg << "; " << hand_eye_sentence;

    // ---- part model
    if (o_.part_model.enabled) {
      feedback("modelling", n, n);
      const Eigen::Vector3d viewpoint = reg.views[static_cast<std::size_t>(reg.reference)].pose.translation();
      msg << "; " << partModel(*reg.merged, viewpoint, out.header.stamp, capture_dir);
    }
    result->message = msg.str();
    ROS_INFO("capture: %s", result->message.c_str());
    std::lock_guard<std::mutex> lock(mutex_);
    last_views_used_ = reg.views_used;
    last_fitness_ = reg.fitness_rms;
    last_file_ = result->file;
  }

  /**
   * @brief The hand-eye check of one capture: the mounting estimated from the used views' FK tool poses and their
   *        registered camera poses, kept for ~save_hand_eye; a sentence of the outcome (never throws).
   */
  std::string estimateMounting(const std::vector<snake_vision::CapturedView>& views,
                               const snake_vision::RegistrationResult& reg, const Eigen::Isometry3d& tool_T_camera) {
    std::vector<Eigen::Isometry3d> world_T_tool, model_T_camera;
    for (std::size_t i = 0; i < views.size() && i < reg.views.size(); ++i) {
      if (!reg.views[i].used) continue;
      world_T_tool.push_back(views[i].fk_pose * tool_T_camera.inverse());
      model_T_camera.push_back(reg.views[i].pose);
    }
    char buf[200];
    try {
      const snake_vision::HandEyeResult r = snake_vision::estimateHandEye(world_T_tool, model_T_camera, tool_T_camera);
      std::snprintf(buf, sizeof buf, "hand-eye from %d views: %.1f mm / %.2f deg from the mounting in use%s", r.poses,
                    1e3 * r.translation_from_nominal, r.angle_from_nominal * 180.0 / M_PI,
                    plausible(r) ? "" : " (implausible: the views turn too little to tell it; not saved)");
      std::lock_guard<std::mutex> lock(mutex_);
      hand_eye_estimate_ = r;
      last_hand_eye_ = buf;
    } catch (const std::invalid_argument& e) {
      std::snprintf(buf, sizeof buf, "no hand-eye estimate (%s)", e.what());
      std::lock_guard<std::mutex> lock(mutex_);
      last_hand_eye_ = buf;
    }
    return buf;
  }

  // An estimate farther than this from the mounting in use is not saved (a camera does not move 50 mm / 10 deg on its
  // bracket; views that turn by a few degrees give estimates metres off).
  static constexpr double kMaxMountingChange = 0.050;
  static constexpr double kMaxMountingTurn = 10.0 * M_PI / 180.0;
  static bool plausible(const snake_vision::HandEyeResult& r) {
    return r.translation_from_nominal <= kMaxMountingChange && r.angle_from_nominal <= kMaxMountingTurn;
  }

  /** @brief ~save_hand_eye: the last estimate into hand_eye_save_file_, read back through the validated reader. */
  bool saveHandEye(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::optional<snake_vision::HandEyeResult> estimate;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      estimate = hand_eye_estimate_;
    }
    res.success = false;
    if (!estimate) {
      res.message = "no hand-eye estimate yet: capture at least 3 views whose tool turns by 1 deg or more";
    } else if (!plausible(*estimate)) {
      char buf[240];
      std::snprintf(buf, sizeof buf,
                    "the estimate is %.1f mm / %.2f deg from the mounting in use (more than %.0f mm / %.0f deg: the "
                    "views turn too little to tell it), not saved",
                    1e3 * estimate->translation_from_nominal, estimate->angle_from_nominal * 180.0 / M_PI,
                    1e3 * kMaxMountingChange, kMaxMountingTurn * 180.0 / M_PI);
      res.message = buf;
    } else if (hand_eye_save_file_.empty()) {
      res.message = "no file to save to: set ~hand_eye_save_file, ~hand_eye_file or ~output_dir";
    } else {
      try {
        snake_vision::writeHandEyeFile(hand_eye_save_file_, *estimate, o_.camera_frame);
        const Eigen::Isometry3d back = snake_vision::readHandEyeFile(hand_eye_save_file_);
        const auto d = snake_vision::poseDifference(back, estimate->tool_T_camera);
        if (d.first > 1e-6 || d.second > 1e-6) throw std::runtime_error("it reads back differently");
        res.success = true;
        char buf[160];
        std::snprintf(buf, sizeof buf, ": %.1f mm / %.2f deg from the nominal mounting, %d views",
                      1e3 * estimate->translation_from_nominal, estimate->angle_from_nominal * 180.0 / M_PI,
                      estimate->poses);
        res.message = hand_eye_save_file_ + buf;
      } catch (const std::exception& e) {
        res.message = "saving the hand-eye estimate to " + hand_eye_save_file_ + " failed: " + e.what();
      }
    }
    if (res.success) ROS_INFO("capture: save_hand_eye: %s", res.message.c_str());
    else ROS_WARN("capture: save_hand_eye: %s", res.message.c_str());
    return true;
  }

  /** @brief Segmentation, surface, scan plan on the merged cloud, the part written beside the capture when @p dir is
   *  not empty; a sentence of what came out (never throws). */
  std::string partModel(const Cloud& merged, const Eigen::Vector3d& viewpoint, const ros::Time& stamp,
                        const std::string& dir) {
    std::ostringstream s;
    try {
      const snake_vision::PartSurface part = snake_vision::fitPart(merged, o_.part_model.box, vo_, viewpoint);
      const snake_vision::SurfaceMesh mesh = part.surface.mesh(o_.part_model.mesh_step);
      publishMesh(mesh, stamp);
      if (!dir.empty())
        snake_vision::writePartModel(dir, *part.segmentation.part, part.surface, part.fit, mesh, o_.world_frame);
      publishSpecimen(part, stamp);
      s << "part " << part.points.size() << " points, surface fit RMS " << 1e3 * part.fit.rms << " mm";
      const snake_vision::ScanPlanResult plan = snake_vision::planOnPart(part, o_.part_model.region, vo_.scan_plan);
      publishPlan(plan, stamp);
      s << ", scan plan '" << plan.roi_id << "' " << plan.points << " points on " << plan.lines.size()
        << " lines, coverage " << 100.0 * plan.coverage << " %";
      if (!plan.clipping.empty()) s << " (" << plan.clipping << ")";
      if (!plan.alignment.empty()) s << "; " << plan.alignment;
      std::lock_guard<std::mutex> lock(mutex_);
      last_part_ = s.str();
    } catch (const std::exception& e) {
      s << "part model failed: " << e.what();
      ROS_WARN("capture: %s", s.str().c_str());
      std::lock_guard<std::mutex> lock(mutex_);
      last_part_ = s.str();
    }
    return s.str();
  }

  /** @brief tf world -> specimen_frame of the fitted part (snake_vision::specimenFrame: the scene files' convention,
   *  the world's z up). */
  void publishSpecimen(const snake_vision::PartSurface& part, const ros::Time& stamp) {
    if (o_.part_model.specimen_frame.empty()) return;
    Eigen::Isometry3d t;
    try {
      t = snake_vision::specimenFrame(part, o_.part_model.region, Eigen::Vector3d::UnitZ());
    } catch (const std::invalid_argument& e) {  // planScan reports the line direction too
      ROS_WARN("capture: no %s frame: %s", o_.part_model.specimen_frame.c_str(), e.what());
      return;
    }
    geometry_msgs::TransformStamped msg = tf2::eigenToTransform(t);
    msg.header.frame_id = o_.world_frame;
    msg.header.stamp = stamp;
    msg.child_frame_id = o_.part_model.specimen_frame;
    static_tf_.sendTransform(msg);
  }

  void publishMesh(const snake_vision::SurfaceMesh& mesh, const ros::Time& stamp) {
    surface_pub_.publish(snake_vision::toMeshMarker(mesh, o_.world_frame, stamp));
  }

  void publishPlan(const snake_vision::ScanPlanResult& plan, const ros::Time& stamp) {
    const snake_msgs::ScanPlan msg = snake_vision::toScanPlanMsg(plan, o_.world_frame, stamp);
    visualization_msgs::MarkerArray arrows;
    visualization_msgs::Marker clear;
    clear.action = visualization_msgs::Marker::DELETEALL;
    arrows.markers.push_back(clear);
    int id = 0;
    for (const auto& line : plan.lines)
      for (const auto& pt : line.points) {
        visualization_msgs::Marker a;
        a.header = msg.header;
        a.ns = "scan_plan";
        a.id = id++;
        a.type = visualization_msgs::Marker::ARROW;
        a.pose.orientation.w = 1.0;
        const Eigen::Vector3d p = pt.pose.translation(), z = pt.pose.linear().col(2);
        a.points.push_back(tf2::toMsg(Eigen::Vector3d(p - 0.02 * z)));  // from outside along the inward normal
        a.points.push_back(tf2::toMsg(p));
        a.scale.x = 0.0015;
        a.scale.y = 0.003;
        a.scale.z = 0.004;
        a.color.r = 1.0f;
        a.color.g = 0.5f;
        a.color.a = 1.0f;
        arrows.markers.push_back(a);
      }
    plan_pub_.publish(msg);
    plan_markers_pub_.publish(arrows);
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : "; ") + x;
    return s.empty() ? "-" : s;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& st) {
    std::lock_guard<std::mutex> lock(mutex_);
    const bool connected = move_ && move_->isServerConnected();
    if (!connected) st.summary(diagnostic_updater::DiagnosticStatusWrapper::WARN, "no move_tool server");
    else st.summary(diagnostic_updater::DiagnosticStatusWrapper::OK, state_);
    st.add("state", state_);
    st.add("captures_succeeded", captures_ok_);
    st.add("captures_failed", captures_failed_);
    st.add("last_views_used", last_views_used_);
    st.add("last_fitness_rms_m", last_fitness_);
    st.add("last_file", last_file_);
    st.add("last_result", last_result_);
    st.add("last_part_model", last_part_);
    st.add("last_hand_eye", last_hand_eye_);
    st.add("hand_eye_save_file", hand_eye_save_file_);
    st.add("joint_states", joint_speeds_.empty() ? std::string("none yet") : std::string("receiving"));
  }

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener listener_;
  actionlib::SimpleActionServer<snake_msgs::CaptureSceneAction> server_;
  std::unique_ptr<actionlib::SimpleActionClient<snake_msgs::MoveToolAction>> move_;
  ros::Subscriber joints_sub_;
  ros::Publisher merged_pub_, surface_pub_, plan_pub_, plan_markers_pub_, views_pub_;
  ros::ServiceServer save_hand_eye_srv_;
  diagnostic_updater::Updater updater_;
  ros::Timer diag_timer_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  snake_vision::CaptureNodeOptions o_;
  snake_vision::VisionOptions vo_;
  std::string output_dir_, hand_eye_file_, hand_eye_save_file_;
  Eigen::Isometry3d hand_eye_ = Eigen::Isometry3d::Identity();
  bool have_hand_eye_ = false;
  int capture_count_ = 0;

  std::mutex mutex_;  // guards everything below
  std::condition_variable cond_;
  sensor_msgs::JointState::ConstPtr last_joints_;
  std::deque<std::pair<ros::Time, double>> joint_speeds_;  // (stamp, largest joint speed)
  ros::Time cloud_after_;
  std::vector<sensor_msgs::PointCloud2::ConstPtr> clouds_;
  std::string state_ = "idle", last_result_ = "none", last_part_ = "none", last_file_, last_hand_eye_ = "none";
  std::optional<snake_vision::HandEyeResult> hand_eye_estimate_;
  int captures_ok_ = 0, captures_failed_ = 0, last_views_used_ = 0;
  double last_fitness_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "capture");
  CaptureNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  std::string error;
  if (!node.start(&error)) {
    ROS_FATAL("capture: %s", error.c_str());
    return 1;
  }
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ros::waitForShutdown();
  return 0;
}
