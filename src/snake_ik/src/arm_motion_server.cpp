// The arm motion server (arm_motion_server.h): ROS wiring of snake_motion_planning and the IK plugins.
#include "snake_ik/arm_motion_server.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/simple_action_server.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <snake_common/joint_state.h>
#include <snake_common/options.h>
#include <snake_msgs/FollowJointTrajectoryAction.h>
#include <snake_msgs/FollowToolPathAction.h>
#include <snake_msgs/InsertCloud.h>
#include <snake_msgs/MoveToolAction.h>
#include <snake_msgs/SolveIk.h>
#include <snake_msgs/Spine.h>
#include <snake_msgs/WorldModelFile.h>
#include <std_srvs/Trigger.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>
#include <pluginlib/class_loader.hpp>

#include "snake_ik/arm_motion_options.h"
#include "snake_ik/conversions.h"
#include "snake_ik/ik_solver_plugin.h"
#include "snake_ik/motion_conversions.h"
#include "snake_kinematics/kinematics.h"
#include "snake_kinematics/spine.h"
#include "snake_motion_planning/collision_checker.h"
#include "snake_motion_planning/insertion_planner.h"
#include "snake_motion_planning/options.h"
#include "snake_motion_planning/trajectory.h"
#include "snake_motion_planning/world_model.h"

namespace snake_ik {
namespace sk = snake_kinematics;
namespace smp = snake_motion_planning;
using snake_msgs::FollowToolPathResult;
using snake_msgs::IkStatus;
using snake_msgs::MoveToolGoal;
using snake_msgs::MoveToolResult;

namespace {

const char* const kSolvers[] = {"pseudo_inverse", "ftl", "hybrid"};

/// drive() for a motion that no action goal owns (the world capture's views): never preempted.
struct NeverPreempted {
  bool isPreemptRequested() const { return false; }
};

/// Outcome of one trajectory sent to the driver.
struct DriveOutcome {
  int code = MoveToolResult::SUCCESS;  ///< MoveToolResult codes
  std::string message;
};

}  // namespace

struct ArmMotionServer::Impl {
  ros::NodeHandle nh, pnh;
  ArmMotionOptions opt;
  smp::MotionPlanningOptions mp;
  sk::ArmModel model;
  std::unique_ptr<pluginlib::ClassLoader<IkSolverPlugin>> loader;
  std::map<std::string, pluginlib::UniquePtr<IkSolverPlugin>> solvers;
  tf2_ros::Buffer tf_buffer;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener;

  // Latest joint state.
  std::mutex js_mutex;
  std::optional<sk::DofVector> joints;
  ros::Time joints_stamp;
  ros::WallTime joints_received;

  // World model.
  std::mutex world_mutex;
  std::unique_ptr<smp::WorldModel> world;
  std::uint64_t published_revision = ~0ull;
  std::mutex capture_mutex;
  std::condition_variable capture_cv;
  bool capture_requested = false;
  std::string capture_result;
  bool capture_done = false;
  ros::Time capture_not_before;  // a requested capture takes only a cloud stamped at or after this
  std::mutex views_mutex;        // one ~capture_world at a time
  ros::WallTime last_auto_capture;

  // Planned spine (mount frame) and the last insertion (for retrace).
  std::mutex plan_mutex;
  std::optional<sk::CubicBSpline> planned_spine;
  smp::Points planned_tip_path;  // world frame
  std::optional<smp::InsertionPlan> last_insertion;
  std::atomic<bool> moving{false};
  std::atomic<bool> halted_by_us{false};

  // Diagnostics figures.
  std::mutex diag_mutex;
  std::string last_motion = "none";
  std::string last_motion_status = "";
  double last_planning_time = 0.0;

  ros::Subscriber js_sub, cloud_sub;
  std::mutex subscriber_mutex;
  ros::Publisher spine_pub, planned_pub, markers_pub, cells_pub, cell_markers_pub;
  std::vector<ros::ServiceServer> services;
  ros::Timer spine_timer, world_timer;
  std::unique_ptr<actionlib::SimpleActionClient<snake_msgs::FollowJointTrajectoryAction>> driver;
  std::mutex driver_mutex;
  ros::ServiceClient halt_client, init_client;
  std::unique_ptr<actionlib::SimpleActionServer<snake_msgs::MoveToolAction>> move_server;
  std::unique_ptr<actionlib::SimpleActionServer<snake_msgs::FollowToolPathAction>> path_server;
  std::mutex continue_mutex;
  std::condition_variable continue_cv;
  bool continue_requested = false;
  diagnostic_updater::Updater updater;
  ros::Timer diag_timer;

  Impl(const ros::NodeHandle& n, const ros::NodeHandle& p) : nh(n), pnh(p), updater(n, p) {}

  // ------------------------------------------------------------------ set-up
  bool start(std::string* error) {
    std::string config, arm_config, mp_config;
    if (!pnh.getParam("config", config) || !pnh.getParam("arm_config", arm_config) ||
        !pnh.getParam("motion_planning_config", mp_config)) {
      *error = "parameters ~config, ~arm_config and ~motion_planning_config are required";
      return false;
    }
    try {
      opt = loadArmMotionOptions(config);
      mp = smp::loadMotionPlanningOptions(mp_config);
      model = sk::loadArmModel(arm_config);
      world = std::make_unique<smp::WorldModel>(mp.world);
    } catch (const std::exception& e) {
      *error = e.what();
      return false;
    }
    try {
      loader = std::make_unique<pluginlib::ClassLoader<IkSolverPlugin>>("snake_ik", "snake_ik::IkSolverPlugin");
      for (const char* name : kSolvers) {
        auto plugin = loader->createUniqueInstance(std::string("snake_ik/") + name);
        plugin->initialize(arm_config, ros::NodeHandle(pnh, std::string("ik/") + name));
        solvers[name] = std::move(plugin);
      }
    } catch (const std::exception& e) {
      *error = std::string("IK plugins: ") + e.what();
      return false;
    }
    tf_listener = std::make_unique<tf2_ros::TransformListener>(tf_buffer, nh);

    js_sub = nh.subscribe("joint_states", 10, &Impl::onJointState, this);
    // The simulated camera renders its cloud only for subscribers: subscribe while a capture waits (or always with
    // auto_capture), so that an idle server costs the camera nothing.
    if (opt.world.auto_capture) cloud_sub = nh.subscribe(opt.world.camera_topic, 1, &Impl::onCloud, this);
    spine_pub = pnh.advertise<snake_msgs::Spine>("spine", 1, true);
    planned_pub = pnh.advertise<snake_msgs::Spine>("planned_spine", 1, true);
    markers_pub = pnh.advertise<visualization_msgs::MarkerArray>("markers", 1, true);
    cells_pub = pnh.advertise<sensor_msgs::PointCloud2>("occupied_cells", 1, true);
    cell_markers_pub = pnh.advertise<visualization_msgs::MarkerArray>("occupied_cell_markers", 1, true);
    services.push_back(pnh.advertiseService("solve_ik", &Impl::onSolveIk, this));
    services.push_back(pnh.advertiseService("capture_world", &Impl::onCaptureWorld, this));
    services.push_back(pnh.advertiseService("insert_cloud", &Impl::onInsertCloud, this));
    services.push_back(pnh.advertiseService("clear_world", &Impl::onClearWorld, this));
    services.push_back(pnh.advertiseService("save_world", &Impl::onSaveWorld, this));
    services.push_back(pnh.advertiseService("load_world", &Impl::onLoadWorld, this));
    services.push_back(pnh.advertiseService("continue_tool_path", &Impl::onContinue, this));
    halt_client = nh.serviceClient<std_srvs::Trigger>(opt.move.halt_service);
    init_client = nh.serviceClient<std_srvs::Trigger>(opt.move.init_service);
    driver = std::make_unique<actionlib::SimpleActionClient<snake_msgs::FollowJointTrajectoryAction>>(
        nh, opt.move.driver_action, true);

    move_server = std::make_unique<actionlib::SimpleActionServer<snake_msgs::MoveToolAction>>(
        pnh, "move_tool", [this](const auto& goal) { executeMove(goal); }, false);
    move_server->registerPreemptCallback([this] { haltNow("move_tool preempted"); });
    move_server->start();
    path_server = std::make_unique<actionlib::SimpleActionServer<snake_msgs::FollowToolPathAction>>(
        pnh, "follow_tool_path", [this](const auto& goal) { executePath(goal); }, false);
    path_server->registerPreemptCallback([this] {
      haltNow("follow_tool_path preempted");
      continue_cv.notify_all();
    });
    path_server->start();

    spine_timer =
        nh.createTimer(ros::Duration(1.0 / opt.spine_rate), [this](const ros::TimerEvent&) { publishSpines(); });
    world_timer = nh.createTimer(ros::Duration(opt.world.publish_period),
                                 [this](const ros::TimerEvent&) { publishWorld(false); });
    updater.setHardwareID("arm_motion");
    updater.add("arm_motion", this, &Impl::diagnose);
    diag_timer = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater.update(); });
    publishWorld(true);
    ROS_INFO("arm_motion: ready (default solver %s, world frame %s, %.0f mm cells)", opt.default_solver.c_str(),
             opt.world_frame.c_str(), mp.world.resolution * 1e3);
    return true;
  }

  // ------------------------------------------------------------------ state
  void onJointState(const sensor_msgs::JointState::ConstPtr& msg) {
    try {
      const sk::DofVector x = fromJointState(*msg, model);
      std::lock_guard<std::mutex> lock(js_mutex);
      joints = x;
      joints_stamp = msg->header.stamp;
      joints_received = ros::WallTime::now();
    } catch (const std::exception&) {
      // Other publishers (the base's wheels) share joint_states: a message without the arm's joints is not ours.
    }
  }

  /// The current configuration if a fresh one is known (clamped into the limits).
  std::optional<sk::DofVector> currentJoints() {
    std::lock_guard<std::mutex> lock(js_mutex);
    if (!joints || (ros::WallTime::now() - joints_received).toSec() > opt.joint_state_timeout) return std::nullopt;
    return clampToLimits(model, *joints);
  }

  bool lookup(const std::string& target, const std::string& source, const ros::Time& stamp, Eigen::Isometry3d* out,
              std::string* why) {
    try {
      geometry_msgs::TransformStamped t;
      try {
        t = tf_buffer.lookupTransform(target, source, stamp, ros::Duration(opt.tf_timeout));
      } catch (const tf2::ExtrapolationException&) {
        t = tf_buffer.lookupTransform(target, source, ros::Time(0), ros::Duration(opt.tf_timeout));
      }
      *out = tf2::transformToEigen(t);
      return true;
    } catch (const tf2::TransformException& e) {
      *why = e.what();
      return false;
    }
  }

  void haltNow(const std::string& why) {
    std_srvs::Trigger srv;
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = halt_client.call(srv) && srv.response.success;
    halted_by_us = true;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (ok) ROS_INFO("arm_motion: %s: driver halted (%.1f ms)", why.c_str(), ms);
    else ROS_ERROR("arm_motion: %s: driver halt failed: %s", why.c_str(), srv.response.message.c_str());
    std::lock_guard<std::mutex> lock(driver_mutex);
    if (driver && moving) driver->cancelGoal();
  }

  // ------------------------------------------------------------------ IK service
  bool onSolveIk(snake_msgs::SolveIk::Request& req, snake_msgs::SolveIk::Response& res) {
    const auto t0 = std::chrono::steady_clock::now();
    solveIk(req, res);
    if (res.solve_time == 0.0)
      res.solve_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return true;
  }

  static void refuse(snake_msgs::SolveIk::Response& res, uint8_t status, const std::string& message) {
    res.status.value = status;
    res.status.message = message;
  }

  void solveIk(const snake_msgs::SolveIk::Request& req, snake_msgs::SolveIk::Response& res) {
    const std::string name = req.solver.empty() ? opt.default_solver : req.solver;
    auto it = solvers.find(name);
    if (it == solvers.end())
      return refuse(res, IkStatus::INVALID_INPUT, "solver: unknown '" + name + "' (pseudo_inverse, ftl or hybrid)");
    sk::Pose tip;
    if (!tipOffset(model, req.tip_frame, &tip))
      return refuse(res, IkStatus::INVALID_INPUT, "tip_frame: unknown '" + req.tip_frame + "' (tool0 or probe)");
    const std::string bad = checkPose(req.target.pose, "target.pose");
    if (!bad.empty()) return refuse(res, IkStatus::INVALID_INPUT, bad);
    for (const auto& [value, field] : {std::pair<double, const char*>{req.position_tolerance, "position_tolerance"},
                                       {req.orientation_tolerance, "orientation_tolerance"},
                                       {req.timeout, "timeout"}}) {
      if (!std::isfinite(value) || value < 0.0)
        return refuse(res, IkStatus::INVALID_INPUT, std::string(field) + ": must be finite and >= 0");
    }
    if (req.target.header.frame_id.empty())
      return refuse(res, IkStatus::INVALID_INPUT, "target.header.frame_id: empty");
    Eigen::Isometry3d mount_from_target;
    std::string why;
    if (!lookup(opt.mount_frame, req.target.header.frame_id, req.target.header.stamp, &mount_from_target, &why))
      return refuse(res, IkStatus::INVALID_INPUT,
                    "target.header.frame_id: no transform from '" + req.target.header.frame_id + "': " + why);
    // Seed.
    IkRequest request;
    if (req.seed.position.empty() && req.seed.name.empty()) {
      const std::optional<sk::DofVector> x = currentJoints();
      if (!x) return refuse(res, IkStatus::INVALID_INPUT, "seed: empty and no recent joint_states");
      request.seed = *x;
    } else if (req.seed.name.empty()) {
      if (req.seed.position.size() != static_cast<std::size_t>(sk::kNumDof))
        return refuse(res, IkStatus::INVALID_INPUT,
                      "seed: " + std::to_string(req.seed.position.size()) +
                          " positions without names, expected 17 (feed_joint, snake_joint_1..16)");
      for (int i = 0; i < sk::kNumDof; ++i) request.seed[i] = req.seed.position[i];
      if (!request.seed.allFinite()) return refuse(res, IkStatus::INVALID_INPUT, "seed.position: not finite");
    } else {
      if (req.seed.name.size() != req.seed.position.size())
        return refuse(res, IkStatus::INVALID_INPUT,
                      "seed: " + std::to_string(req.seed.name.size()) + " names but " +
                          std::to_string(req.seed.position.size()) + " positions");
      try {
        request.seed = fromJointState(req.seed, model);
      } catch (const std::exception& e) {
        return refuse(res, IkStatus::INVALID_INPUT, std::string("seed: ") + e.what());
      }
    }
    if (!model.withinLimits(request.seed))
      return refuse(res, IkStatus::INVALID_INPUT, "seed: outside the joint / feed limits");
    request.target = fromMsg(req.target.pose);
    request.target = mount_from_target * request.target * tip.inverse();
    request.position_tolerance = req.position_tolerance;
    request.orientation_tolerance = req.orientation_tolerance;
    request.timeout = req.timeout;
    const double beyond = outOfReach(model, request.target.translation());
    res.solution = toJointState(request.seed, model);
    if (beyond > 0.0) {
      char text[160];
      std::snprintf(text, sizeof(text), "target is %.4f m out of reach (beyond the straight arm at any feed)", beyond);
      res.position_error = beyond;
      return refuse(res, IkStatus::UNREACHABLE, text);
    }
    const IkReply reply = it->second->solve(request);
    res.status.value = reply.status;
    res.status.message =
        reply.message.empty() && !reply.success() ? std::string(msgStatusName(reply.status)) : reply.message;
    res.solution = toJointState(reply.solution, model);
    res.solution.header.stamp = ros::Time::now();
    res.position_error = reply.position_error;
    res.orientation_error = reply.orientation_error;
    res.iterations = reply.iterations;
    res.solve_time = reply.solve_time;
  }

  // ------------------------------------------------------------------ world model
  void onCloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    bool requested;
    {
      std::lock_guard<std::mutex> lock(capture_mutex);
      requested = capture_requested && msg->header.stamp >= capture_not_before;
    }
    const bool automatic = opt.world.auto_capture && !moving &&
                           (ros::WallTime::now() - last_auto_capture).toSec() >= opt.world.auto_capture_period;
    if (!requested && !automatic) return;
    if (automatic) last_auto_capture = ros::WallTime::now();
    snake_msgs::InsertCloud::Response r;
    const auto t0 = std::chrono::steady_clock::now();
    insertCloud(*msg, Eigen::Vector3d::Zero(), opt.world.point_stride, opt.world.max_point_range, &r);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ROS_INFO("arm_motion: camera cloud: %s, %u points inserted in %.2f s, %u occupied cells",
             r.success ? "ok" : r.message.c_str(), r.points_inserted, seconds, r.occupied_cells);
    if (requested) {
      std::lock_guard<std::mutex> lock(capture_mutex);
      capture_requested = false;
      capture_done = true;
      capture_result = r.success ? "inserted " + std::to_string(r.points_inserted) + " points in " +
                                       std::to_string(seconds) + " s (" + std::to_string(r.points_self) +
                                       " of the arm dropped), " + std::to_string(r.occupied_cells) + " occupied cells"
                                 : r.message;
      if (!r.success) capture_result = "failed: " + capture_result;
      capture_cv.notify_all();
    }
  }

  /// Inserts every @p stride-th point of a cloud through tf; points farther than @p max_range (> 0) from the sensor
  /// origin are dropped.
  void insertCloud(const sensor_msgs::PointCloud2& cloud, const Eigen::Vector3d& origin_in_cloud, int stride,
                   double max_range, snake_msgs::InsertCloud::Response* res) {
    res->success = false;
    Eigen::Isometry3d world_from_cloud, world_from_mount;
    std::string why;
    if (cloud.header.frame_id.empty()) {
      res->message = "cloud.header.frame_id: empty";
      return;
    }
    if (!lookup(opt.world_frame, cloud.header.frame_id, cloud.header.stamp, &world_from_cloud, &why)) {
      res->message = "cloud.header.frame_id: no transform from '" + cloud.header.frame_id + "': " + why;
      return;
    }
    if (!origin_in_cloud.allFinite()) {
      res->message = "sensor_origin: not finite";
      return;
    }
    std::vector<smp::LinkSegment> links;
    const std::optional<sk::DofVector> x = currentJoints();
    if (x && lookup(opt.world_frame, opt.mount_frame, cloud.header.stamp, &world_from_mount, &why))
      links = smp::armLinkSegments(model, world_from_mount, *x, mp.collision.tool_length);
    try {
      std::vector<Eigen::Vector3d> points = fromCloud(cloud, stride, world_from_cloud);
      const Eigen::Vector3d origin = world_from_cloud * origin_in_cloud;
      if (max_range > 0.0)
        points.erase(std::remove_if(points.begin(), points.end(),
                                    [&](const Eigen::Vector3d& p) { return (p - origin).norm() > max_range; }),
                     points.end());
      std::lock_guard<std::mutex> lock(world_mutex);
      const smp::InsertStats stats = world->insertPointCloud(points, origin, links);
      res->points_inserted = static_cast<uint32_t>(stats.points_inserted);
      res->points_self = static_cast<uint32_t>(stats.points_self);
      res->occupied_cells = static_cast<uint32_t>(world->occupiedCount());
      res->success = true;
      if (links.empty()) res->message = "no joint state or mount transform: the arm's own points were not filtered";
    } catch (const std::exception& e) {
      res->message = e.what();
    }
  }

  /// Inserts the next camera cloud stamped at or after @p not_before; false with the reason in @p message.
  bool captureOnce(const ros::Time& not_before, std::string* message) {
    {
      std::lock_guard<std::mutex> sub_lock(subscriber_mutex);
      if (!cloud_sub) cloud_sub = nh.subscribe(opt.world.camera_topic, 1, &Impl::onCloud, this);
    }
    std::unique_lock<std::mutex> lock(capture_mutex);
    capture_requested = true;
    capture_done = false;
    capture_not_before = not_before;
    const bool done = capture_cv.wait_for(lock, std::chrono::duration<double>(opt.world.capture_timeout),
                                          [this] { return capture_done; });
    capture_requested = false;
    const bool ok = done && capture_result.rfind("failed", 0) != 0;
    *message =
        done ? capture_result
             : "no cloud on " + opt.world.camera_topic + " within " + std::to_string(opt.world.capture_timeout) + " s";
    lock.unlock();
    if (!opt.world.auto_capture) {
      std::lock_guard<std::mutex> sub_lock(subscriber_mutex);
      cloud_sub.shutdown();
      cloud_sub = ros::Subscriber();
    }
    return ok;
  }

  /// Checks a joint-space motion against the world model as it is now; "" when free, else why not.
  std::string checkJointMotion(const std::vector<sk::DofVector>& waypoints, const Eigen::Isometry3d& world_from_mount) {
    std::shared_ptr<const octomap::OcTree> snapshot;
    {
      std::lock_guard<std::mutex> lock(world_mutex);
      snapshot = world->snapshot();
    }
    const smp::CollisionChecker checker(snapshot, mp.collision);
    const smp::MotionCheck c = smp::checkMotion(checker, model, world_from_mount, waypoints, opt.move.max_check_step);
    return c.describe(waypoints.size());
  }

  /// Free joint move of the arm to @p target (interpolated, checked against the world model, timed, driven).
  std::string moveJoints(const sk::DofVector& from, const sk::DofVector& target) {
    Eigen::Isometry3d world_from_mount;
    std::string why;
    if (!lookup(opt.world_frame, opt.mount_frame, ros::Time(0), &world_from_mount, &why))
      return "no transform " + opt.world_frame + " <- " + opt.mount_frame + ": " + why;
    const std::vector<sk::DofVector> waypoints = interpolateJoints(from, target, opt.move.joint_step);
    const std::string blocked = checkJointMotion(waypoints, world_from_mount);
    if (!blocked.empty()) return "the move would collide: " + blocked;
    smp::TimingOptions timing = mp.timing;
    timing.speed_scale *= opt.world.capture_speed_scale;
    smp::JointTrajectory trajectory;
    try {
      trajectory = smp::parameterize(model, waypoints, timing);
    } catch (const std::exception& e) {
      return std::string("trajectory: ") + e.what();
    }
    NeverPreempted never;
    const DriveOutcome out = drive(never, trajectory, [](double) {});
    return out.code == MoveToolResult::SUCCESS ? "" : out.message;
  }

  bool onCaptureWorld(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::unique_lock<std::mutex> views_lock(views_mutex, std::try_to_lock);
    if (!views_lock.owns_lock() || moving || move_server->isActive() || path_server->isActive()) {
      res.success = false;
      res.message = "busy: the arm is moving or another capture runs";
      return true;
    }
    res.success = true;
    std::string message;
    int clouds = 0;
    if (opt.world.capture_at_current) {
      std::string m;
      const bool ok = captureOnce(ros::Time::now(), &m);
      message = "current pose: " + m;
      res.success = ok;
      clouds += ok ? 1 : 0;
    }
    if (res.success && !opt.world.capture_views.empty()) {
      const std::optional<sk::DofVector> start = currentJoints();
      if (!start) {
        res.success = false;
        message += std::string(message.empty() ? "" : "; ") + "no recent joint_states: the views were not visited";
      } else {
        sk::DofVector here = *start;
        for (const CaptureView& view : opt.world.capture_views) {
          sk::DofVector target = *start;
          target[0] = view.feed;
          for (int j = 0; j < sk::kNumJoints; ++j) target[1 + j] = view.joints[static_cast<std::size_t>(j)];
          target = clampToLimits(model, target);
          std::string m = moveJoints(here, target);
          if (!m.empty()) {
            message += std::string(message.empty() ? "" : "; ") + "view '" + view.name + "' skipped: " + m;
            const std::optional<sk::DofVector> now = currentJoints();
            if (now) here = *now;
            continue;
          }
          here = target;
          const bool ok = captureOnce(ros::Time::now() + ros::Duration(opt.world.capture_settle), &m);
          clouds += ok ? 1 : 0;
          message += std::string(message.empty() ? "" : "; ") + "view '" + view.name + "': " + m;
        }
        const std::optional<sk::DofVector> now = currentJoints();
        const std::string back = moveJoints(now ? *now : here, *start);
        if (!back.empty()) {
          res.success = false;
          message += "; back to the start configuration FAILED: " + back;
        }
      }
    }
    if (clouds == 0) res.success = false;
    res.message = std::to_string(clouds) + " cloud(s): " + message;
    ROS_INFO("arm_motion: capture_world: %s", res.message.c_str());
    publishWorld(true);
    return true;
  }

  bool onInsertCloud(snake_msgs::InsertCloud::Request& req, snake_msgs::InsertCloud::Response& res) {
    const Eigen::Vector3d origin(req.sensor_origin.x, req.sensor_origin.y, req.sensor_origin.z);
    insertCloud(req.cloud, origin, 1, 0.0, &res);  // a given cloud is inserted whole
    if (res.success) publishWorld(true);
    return true;
  }

  bool onClearWorld(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    {
      std::lock_guard<std::mutex> lock(world_mutex);
      world->clear();
    }
    res.success = true;
    res.message = "world model cleared";
    publishWorld(true);
    return true;
  }

  bool onSaveWorld(snake_msgs::WorldModelFile::Request& req, snake_msgs::WorldModelFile::Response& res) {
    try {
      std::lock_guard<std::mutex> lock(world_mutex);
      if (req.path.empty()) throw std::invalid_argument("path: empty");
      world->save(req.path);
      res.success = true;
      res.message = "saved " + std::to_string(world->occupiedCount()) + " occupied cells to " + req.path;
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
    }
    return true;
  }

  bool onLoadWorld(snake_msgs::WorldModelFile::Request& req, snake_msgs::WorldModelFile::Response& res) {
    try {
      std::lock_guard<std::mutex> lock(world_mutex);
      if (req.path.empty()) throw std::invalid_argument("path: empty");
      world->load(req.path);
      res.success = true;
      res.message = "loaded " + std::to_string(world->occupiedCount()) + " occupied cells from " + req.path;
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
    }
    if (res.success) publishWorld(true);
    return true;
  }

  void publishWorld(bool force) {
    std::vector<Eigen::Vector3d> cells;
    {
      std::lock_guard<std::mutex> lock(world_mutex);
      if (!force && world->revision() == published_revision) return;
      published_revision = world->revision();
      cells = world->occupiedCellCentres();
    }
    std_msgs::Header header;
    header.frame_id = opt.world_frame;
    header.stamp = ros::Time::now();
    cells_pub.publish(toCloud(cells, header));
    visualization_msgs::MarkerArray array;
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = "occupied_cells";
    m.id = 0;
    m.type = visualization_msgs::Marker::CUBE_LIST;
    m.action = cells.empty() ? visualization_msgs::Marker::DELETE : visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = mp.world.resolution;
    m.color.r = 0.9f;
    m.color.g = 0.4f;
    m.color.b = 0.1f;
    m.color.a = 0.6f;
    for (const Eigen::Vector3d& c : cells) {
      geometry_msgs::Point p;
      p.x = c.x();
      p.y = c.y();
      p.z = c.z();
      m.points.push_back(p);
    }
    array.markers.push_back(m);
    cell_markers_pub.publish(array);  // a latched topic of its own: ~markers' latest message holds the spines only
  }

  // ------------------------------------------------------------------ spines
  void publishSpines() {
    const std::optional<sk::DofVector> x = currentJoints();
    std_msgs::Header header;
    header.frame_id = opt.mount_frame;
    header.stamp = ros::Time::now();
    visualization_msgs::MarkerArray array;
    if (x) {
      try {
        sk::FtlNodes nodes;
        const sk::CubicBSpline spine = sk::spineFromConfiguration(model, *x, sk::SpineExtension(), &nodes);
        const Eigen::Vector3d tool = sk::forwardKinematics(model, *x).translation();
        const double u_tip = spine.closestPoint(tool).u;
        spine_pub.publish(toSpineMsg(spine, committedCount(spine, u_tip), header));
        const auto m = spineMarkers(spine, u_tip, header, "spine", {0.1f, 0.8f, 0.2f});
        array.markers.insert(array.markers.end(), m.markers.begin(), m.markers.end());
      } catch (const std::exception& e) {
        ROS_WARN_THROTTLE(10.0, "arm_motion: spine of the current configuration: %s", e.what());
      }
    }
    std::lock_guard<std::mutex> lock(plan_mutex);
    if (planned_spine) {
      double u_tip = planned_spine->maxParameter();
      if (x) u_tip = planned_spine->closestPoint(sk::forwardKinematics(model, *x).translation()).u;
      planned_pub.publish(toSpineMsg(*planned_spine, committedCount(*planned_spine, u_tip), header));
      const auto m = spineMarkers(*planned_spine, u_tip, header, "planned_spine", {0.2f, 0.4f, 1.0f});
      array.markers.insert(array.markers.end(), m.markers.begin(), m.markers.end());
      visualization_msgs::Marker path;
      path.header = header;
      path.header.frame_id = opt.world_frame;
      path.ns = "planned_tip_path";
      path.type = visualization_msgs::Marker::LINE_STRIP;
      path.action = visualization_msgs::Marker::ADD;
      path.pose.orientation.w = 1.0;
      path.scale.x = 0.004;
      path.color.r = 1.0f;
      path.color.g = 1.0f;
      path.color.a = 0.9f;
      for (const Eigen::Vector3d& p : planned_tip_path) {
        geometry_msgs::Point q;
        q.x = p.x();
        q.y = p.y();
        q.z = p.z();
        path.points.push_back(q);
      }
      if (!path.points.empty()) array.markers.push_back(path);
    }
    if (!array.markers.empty()) markers_pub.publish(array);
  }

  /// Control points whose support ends before the tip parameter: the committed (permanent) part.
  static std::uint32_t committedCount(const sk::CubicBSpline& spine, double u_tip) {
    const auto& knots = spine.knots();
    std::uint32_t n = 0;
    for (std::size_t i = 0; i < spine.controlPoints().size(); ++i) {
      const double greville = (knots[i + 1] + knots[i + 2] + knots[i + 3]) / 3.0;
      if (greville <= u_tip) n = static_cast<std::uint32_t>(i + 1);
    }
    return n;
  }

  // ------------------------------------------------------------------ driving
  /// Sends a trajectory and waits for it; @p feedback is called at feedback_rate with the elapsed time.
  template <class Server>
  DriveOutcome drive(Server& server, const smp::JointTrajectory& trajectory,
                     const std::function<void(double elapsed)>& feedback) {
    DriveOutcome out;
    if (!driver->waitForServer(ros::Duration(opt.move.server_wait))) {
      out.code = MoveToolResult::NOT_READY;
      out.message = "driver action " + opt.move.driver_action + " is not available";
      return out;
    }
    if (halted_by_us && opt.move.reenable_after_halt) {
      std_srvs::Trigger srv;
      if (!init_client.call(srv) || !srv.response.success) {
        out.code = MoveToolResult::NOT_READY;
        out.message = "driver init after the last halt failed: " + srv.response.message;
        return out;
      }
      halted_by_us = false;
      ros::WallDuration(0.5).sleep();  // brakes release brake_release_delay after enabling
    }
    snake_msgs::FollowJointTrajectoryGoal goal;
    goal.trajectory = toTrajectoryMsg(trajectory);
    goal.goal_time_tolerance = ros::Duration(opt.move.goal_time_tolerance);
    {
      std::lock_guard<std::mutex> lock(driver_mutex);
      moving = true;
      driver->sendGoal(goal);
    }
    const ros::WallTime start = ros::WallTime::now();
    ros::WallRate rate(opt.move.feedback_rate);
    while (ros::ok()) {
      if (driver->waitForResult(ros::Duration(1.0 / opt.move.feedback_rate))) break;
      if (server.isPreemptRequested()) {
        // haltNow() ran in the preempt callback already; make sure of it here as well.
        if (!halted_by_us) haltNow("preempted");
        driver->waitForResult(ros::Duration(1.0));
        moving = false;
        out.code = MoveToolResult::PREEMPTED;
        out.message = "preempted: the driver was halted";
        return out;
      }
      feedback((ros::WallTime::now() - start).toSec());
    }
    moving = false;
    const actionlib::SimpleClientGoalState state = driver->getState();
    const auto result = driver->getResult();
    if (server.isPreemptRequested()) {
      out.code = MoveToolResult::PREEMPTED;
      out.message = "preempted: the driver was halted";
    } else if (state != actionlib::SimpleClientGoalState::SUCCEEDED) {
      out.code = MoveToolResult::DRIVER_FAULT;
      out.message = "driver: " + (result && !result->error_string.empty() ? result->error_string : state.getText());
      if (out.message == "driver: ") out.message = "driver: trajectory " + state.toString();
    }
    return out;
  }

  // ------------------------------------------------------------------ move_tool
  void finishMove(MoveToolResult& r, int code, const std::string& message) {
    r.error_code = code;
    r.message = message;
    {
      std::lock_guard<std::mutex> lock(diag_mutex);
      last_motion = "move_tool";
      last_motion_status = message.empty() ? "success" : message;
      last_planning_time = r.planning_time;
    }
    if (code == MoveToolResult::SUCCESS) {
      move_server->setSucceeded(r);
    } else if (code == MoveToolResult::PREEMPTED) {
      move_server->setPreempted(r, message);
    } else {
      ROS_WARN("arm_motion: move_tool: %s", message.c_str());
      move_server->setAborted(r, message);
    }
  }

  void executeMove(const snake_msgs::MoveToolGoalConstPtr& goal) {
    MoveToolResult r;
    snake_msgs::MoveToolFeedback fb;
    fb.phase = "planning";
    move_server->publishFeedback(fb);
    const double scale = goal->speed_scale == 0.0 ? 1.0 : goal->speed_scale;
    if (!std::isfinite(scale) || scale <= 0.0 || scale > 1.0)
      return finishMove(r, MoveToolResult::INVALID_INPUT, "speed_scale: must be in (0, 1], 0 = 1");
    if (goal->mode > MoveToolGoal::RETRACE)
      return finishMove(r, MoveToolResult::INVALID_INPUT, "mode: unknown " + std::to_string(goal->mode));
    sk::Pose tip;
    if (!tipOffset(model, goal->tip_frame, &tip))
      return finishMove(r, MoveToolResult::INVALID_INPUT,
                        "tip_frame: unknown '" + goal->tip_frame + "' (tool0 or probe)");
    const std::optional<sk::DofVector> x0 = currentJoints();
    if (!x0) return finishMove(r, MoveToolResult::NOT_READY, "no recent joint_states");
    Eigen::Isometry3d world_from_mount;
    std::string why;
    if (!lookup(opt.world_frame, opt.mount_frame, ros::Time(0), &world_from_mount, &why))
      return finishMove(r, MoveToolResult::NOT_READY,
                        "no transform " + opt.world_frame + " <- " + opt.mount_frame + ": " + why);
    std::vector<sk::DofVector> waypoints;
    sk::Pose target_mount = sk::forwardKinematics(model, *x0);  // tool0 target in the mount frame
    const auto t_plan = std::chrono::steady_clock::now();
    std::shared_ptr<const octomap::OcTree> snapshot;
    {
      std::lock_guard<std::mutex> lock(world_mutex);
      snapshot = world->snapshot();
    }
    const smp::CollisionChecker checker(snapshot, mp.collision);
    if (goal->mode == MoveToolGoal::RETRACE) {
      std::lock_guard<std::mutex> lock(plan_mutex);
      if (!last_insertion) return finishMove(r, MoveToolResult::NOT_READY, "retrace: no insertion to retrace");
      waypoints = last_insertion->retraceWaypoints();
      const sk::DofVector d = (waypoints.front() - *x0).cwiseAbs();
      if (d[0] > 0.005 || d.tail<sk::kNumJoints>().maxCoeff() > 2.0 * M_PI / 180.0) {
        // The arm has moved on from the insertion's end (keep_spine moves at the work site): back to that end by a
        // joint move, checked as keep_spine's are, then out along the spine. Refused, not driven, if it collides.
        std::vector<sk::DofVector> back = interpolateJoints(*x0, waypoints.front(), opt.move.joint_step);
        const smp::MotionCheck c = smp::checkMotion(checker, model, world_from_mount, back, opt.move.max_check_step);
        if (c.collision)
          return finishMove(r, MoveToolResult::COLLISION,
                            "retrace: the move back to the end of the last insertion (" +
                                std::to_string(d.tail<sk::kNumJoints>().maxCoeff() * 180.0 / M_PI) + " deg, feed " +
                                std::to_string(d[0] * 1e3) +
                                " mm off it) refused, not driven: " + c.describe(back.size()));
        back.insert(back.end(), waypoints.begin() + 1, waypoints.end());
        waypoints = std::move(back);
      } else {
        waypoints.front() = *x0;
      }
      target_mount = sk::forwardKinematics(model, waypoints.back());
    } else {
      const std::string bad = checkPose(goal->target.pose, "target.pose");
      if (!bad.empty()) return finishMove(r, MoveToolResult::INVALID_INPUT, bad);
      if (goal->target.header.frame_id.empty())
        return finishMove(r, MoveToolResult::INVALID_INPUT, "target.header.frame_id: empty");
      Eigen::Isometry3d world_from_target;
      if (!lookup(opt.world_frame, goal->target.header.frame_id, goal->target.header.stamp, &world_from_target, &why))
        return finishMove(r, MoveToolResult::INVALID_INPUT,
                          "target.header.frame_id: no transform from '" + goal->target.header.frame_id + "': " + why);
      const sk::Pose goal_world = world_from_target * fromMsg(goal->target.pose) * tip.inverse();
      target_mount = world_from_mount.inverse() * goal_world;
      const double beyond = outOfReach(model, target_mount.translation());
      if (beyond > 0.0) {
        char text[160];
        std::snprintf(text, sizeof(text), "target is %.4f m out of reach (beyond the straight arm at any feed)",
                      beyond);
        r.position_error = beyond;
        return finishMove(r, MoveToolResult::UNREACHABLE, text);
      }
      if (goal->mode == MoveToolGoal::INSERTION) {
        smp::InsertionPlanner planner(model, checker, mp.insertion);
        smp::InsertionRequest request;
        request.mount = world_from_mount;
        request.start = *x0;
        request.goal = goal_world;
        smp::InsertionPlan plan = planner.plan(request);
        r.planning_time = plan.planning_time;
        if (!plan.success()) {
          int code = MoveToolResult::NO_PATH;
          switch (plan.status) {
            case smp::InsertionStatus::kInvalidInput: code = MoveToolResult::INVALID_INPUT; break;
            case smp::InsertionStatus::kOutOfReach: code = MoveToolResult::UNREACHABLE; break;
            case smp::InsertionStatus::kStartInCollision:
            case smp::InsertionStatus::kGoalInCollision:
            case smp::InsertionStatus::kApproachBlocked: code = MoveToolResult::COLLISION; break;
            default: break;
          }
          return finishMove(r, code, std::string(smp::toString(plan.status)) + ": " + plan.message);
        }
        r.min_clearance = plan.min_clearance;
        waypoints = plan.forwardWaypoints();
        std::lock_guard<std::mutex> lock(plan_mutex);
        planned_spine = plan.spine;
        planned_tip_path = plan.tip_path;
        last_insertion = std::move(plan);
      } else {
        const bool free_move = goal->mode == MoveToolGoal::FREE;
        const std::string solver = free_move ? "pseudo_inverse" : "hybrid";
        // keep_spine: the hybrid solver with its own spine joints first; a solution whose motion touches the world
        // model (a joint behind or in an opening bent its link into the rim) is tried again with more joints kept
        // on the spine, never released (10, 12, 14: only the tail beyond the opening bends).
        std::vector<int> kept = {0};
        if (!free_move) kept.insert(kept.end(), {10, 12, 14});
        std::string refusal;
        bool solved = false, moved = false;
        for (const int m : kept) {
          IkRequest request;
          request.seed = *x0;
          request.target = target_mount;
          request.spine_joints = m;
          const IkReply reply = solvers.at(solver)->solve(request);
          r.planning_time += reply.solve_time;
          if (!reply.success()) {
            if (!solved) {  // of the best iterate: how far out of reach
              r.position_error = reply.position_error;
              r.orientation_error = reply.orientation_error;
              if (refusal.empty())
                refusal = std::string("IK (") + solver + "): " + msgStatusName(reply.status) + ": " + reply.message;
            }
            continue;
          }
          solved = true;
          waypoints = interpolateJoints(*x0, reply.solution, opt.move.joint_step);
          // The whole interpolated motion, not only its waypoints: checked whenever a link end moved max_check_step.
          const smp::MotionCheck c =
              smp::checkMotion(checker, model, world_from_mount, waypoints, opt.move.max_check_step);
          if (!c.collision) {
            moved = true;
            break;
          }
          const std::string what = c.describe(waypoints.size());
          refusal = refusal.empty() || refusal.rfind("IK", 0) == 0
                        ? std::string(free_move ? "free" : "keep_spine") + " move refused, not driven: " + what
                        : refusal + "; with " + std::to_string(m) + " joints kept on the spine: " + what;
        }
        if (!moved) return finishMove(r, solved ? MoveToolResult::COLLISION : MoveToolResult::UNREACHABLE, refusal);
      }
    }
    if (r.planning_time == 0.0)
      r.planning_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_plan).count();
    smp::JointTrajectory trajectory;
    try {
      smp::TimingOptions timing = mp.timing;
      timing.speed_scale = timing.speed_scale * scale;
      trajectory = smp::parameterize(model, waypoints, timing);
    } catch (const std::exception& e) {
      return finishMove(r, MoveToolResult::INVALID_INPUT, std::string("trajectory: ") + e.what());
    }
    r.duration = trajectory.duration();
    const sk::Pose final_pose = sk::forwardKinematics(model, trajectory.positions.back());
    r.position_error = ((final_pose * tip).translation() - (target_mount * tip).translation()).norm();
    r.orientation_error = sk::rotationDistance(final_pose, target_mount);
    fb.phase = "moving";
    const DriveOutcome out = drive(*move_server, trajectory, [&](double elapsed) {
      fb.elapsed = elapsed;
      fb.remaining_time = std::max(0.0, trajectory.duration() - elapsed);
      const sk::Pose now = sk::forwardKinematics(model, trajectory.sample(elapsed));
      fb.remaining_distance = ((now * tip).translation() - (final_pose * tip).translation()).norm();
      move_server->publishFeedback(fb);
    });
    fb.phase = "done";
    fb.remaining_time = out.code == MoveToolResult::SUCCESS ? 0.0 : fb.remaining_time;
    move_server->publishFeedback(fb);
    finishMove(r, out.code, out.message);
  }

  // ------------------------------------------------------------------ follow_tool_path
  bool onContinue(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(continue_mutex);
    continue_requested = true;
    continue_cv.notify_all();
    res.success = true;
    res.message = "continuing";
    return true;
  }

  void finishPath(FollowToolPathResult& r, int code, const std::string& message) {
    r.error_code = code;
    r.message = message;
    {
      std::lock_guard<std::mutex> lock(diag_mutex);
      last_motion = "follow_tool_path";
      last_motion_status = message.empty() ? "success" : message;
    }
    if (code == FollowToolPathResult::SUCCESS) path_server->setSucceeded(r);
    else if (code == FollowToolPathResult::PREEMPTED) path_server->setPreempted(r, message);
    else path_server->setAborted(r, message);
  }

  void executePath(const snake_msgs::FollowToolPathGoalConstPtr& goal) {
    FollowToolPathResult r;
    r.failed_point = -1;
    snake_msgs::FollowToolPathFeedback fb;
    fb.phase = "planning";
    path_server->publishFeedback(fb);
    sk::Pose tip;
    const std::string tip_name = goal->tip_frame.empty() ? "probe" : goal->tip_frame;
    if (!tipOffset(model, tip_name, &tip))
      return finishPath(r, FollowToolPathResult::INVALID_INPUT, "tip_frame: unknown '" + tip_name + "'");
    if (!std::isfinite(goal->tool_speed) || goal->tool_speed <= 0.0)
      return finishPath(r, FollowToolPathResult::INVALID_INPUT, "tool_speed: must be finite and > 0");
    if (goal->plan.points.empty()) return finishPath(r, FollowToolPathResult::INVALID_INPUT, "plan.points: empty");
    for (std::size_t i = 0; i < goal->plan.points.size(); ++i) {
      const std::string bad = checkPose(goal->plan.points[i].pose, "plan.points[" + std::to_string(i) + "].pose");
      if (!bad.empty()) return finishPath(r, FollowToolPathResult::INVALID_INPUT, bad);
    }
    const std::optional<sk::DofVector> x0 = currentJoints();
    if (!x0) return finishPath(r, FollowToolPathResult::NOT_READY, "no recent joint_states");
    Eigen::Isometry3d mount_from_plan;
    std::string why;
    if (!lookup(opt.mount_frame, goal->plan.header.frame_id, goal->plan.header.stamp, &mount_from_plan, &why))
      return finishPath(r, FollowToolPathResult::INVALID_INPUT,
                        "plan.header.frame_id: no transform from '" + goal->plan.header.frame_id + "': " + why);
    std::vector<sk::Pose> tips;
    for (const auto& p : goal->plan.points) tips.push_back(mount_from_plan * fromMsg(p.pose));
    const IkSolverPlugin& hybrid = *solvers.at("hybrid");
    const ToolPathPlan plan = planToolPath(
        model, tips, tip, *x0, opt.tool_path.step, opt.tool_path.max_joint_step,
        [&](const sk::Pose& target, const sk::DofVector& seed, sk::DofVector* solution, std::string* reason) {
          IkRequest request;
          request.seed = seed;
          request.target = target;
          const IkReply reply = hybrid.solve(request);
          *solution = reply.solution;
          *reason = std::string(msgStatusName(reply.status)) + (reply.message.empty() ? "" : ": " + reply.message);
          return reply.success();
        });
    r.max_joint_step = plan.max_joint_step;
    if (plan.error_code != 0) {
      r.failed_point = plan.failed_point;
      return finishPath(r, plan.error_code, plan.message);
    }
    // Segments: seed -> point 0, then point to point (one segment for the whole path unless stopping).
    std::vector<std::pair<int, int>> segments{{0, plan.point_config[0]}};
    if (goal->stop_at_points) {
      for (std::size_t k = 1; k < plan.point_config.size(); ++k)
        segments.push_back({plan.point_config[k - 1], plan.point_config[k]});
    } else if (plan.point_config.size() > 1) {
      segments.push_back({plan.point_config[0], plan.point_config.back()});
    }
    fb.phase = "moving";
    for (std::size_t s = 0; s < segments.size(); ++s) {
      const auto [from, to] = segments[s];
      std::vector<sk::DofVector> path(plan.configurations.begin() + from, plan.configurations.begin() + to + 1);
      std::vector<sk::Pose> desired(plan.desired.begin() + from, plan.desired.begin() + to + 1);
      smp::JointTrajectory trajectory;
      try {
        trajectory = smp::parameterize(model, path, mp.timing);
        if (s > 0) retime(&trajectory, desired, goal->tool_speed);
      } catch (const std::exception& e) {
        return finishPath(r, FollowToolPathResult::INVALID_INPUT, std::string("trajectory: ") + e.what());
      }
      if (s > 0)
        r.max_deviation =
            std::max(r.max_deviation, pathDeviation(model, trajectory, tip, desired, opt.tool_path.samples_per_piece));
      const int target_point = static_cast<int>(std::find(plan.point_config.begin(), plan.point_config.end(), to) -
                                                plan.point_config.begin());
      fb.point = static_cast<uint32_t>(target_point);
      fb.waiting = false;
      fb.max_deviation = r.max_deviation;
      const DriveOutcome out = drive(*path_server, trajectory, [&](double) { path_server->publishFeedback(fb); });
      if (out.code != MoveToolResult::SUCCESS) return finishPath(r, out.code, out.message);
      r.points_reached = static_cast<uint32_t>(target_point + 1);
      if (goal->stop_at_points && s + 1 < segments.size()) {
        fb.phase = "waiting";
        fb.waiting = true;
        path_server->publishFeedback(fb);
        std::unique_lock<std::mutex> lock(continue_mutex);
        continue_requested = false;
        while (!continue_requested && ros::ok()) {
          if (path_server->isPreemptRequested()) {
            lock.unlock();
            return finishPath(r, FollowToolPathResult::PREEMPTED,
                              "preempted while waiting at point " + std::to_string(target_point));
          }
          continue_cv.wait_for(lock, std::chrono::milliseconds(100));
        }
        fb.phase = "moving";
      }
    }
    fb.phase = "done";
    fb.waiting = false;
    path_server->publishFeedback(fb);
    finishPath(r, FollowToolPathResult::SUCCESS, "");
  }

  /// Stretches a trajectory uniformly so that the tip moves no faster than @p speed between waypoints.
  static void retime(smp::JointTrajectory* t, const std::vector<sk::Pose>& desired, double speed) {
    double factor = 1.0;
    for (std::size_t i = 1; i < t->times.size() && i < desired.size(); ++i) {
      const double d = (desired[i].translation() - desired[i - 1].translation()).norm();
      const double dt = t->times[i] - t->times[i - 1];
      if (dt > 0.0) factor = std::max(factor, d / dt / speed);
    }
    if (factor <= 1.0) return;
    for (double& time : t->times) time *= factor;
    for (sk::DofVector& v : t->velocities) v /= factor;
  }

  // ------------------------------------------------------------------ diagnostics
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& st) {
    double age = -1.0;
    {
      std::lock_guard<std::mutex> lock(js_mutex);
      if (joints) age = (ros::WallTime::now() - joints_received).toSec();
    }
    std::size_t cells = 0;
    {
      std::lock_guard<std::mutex> lock(world_mutex);
      cells = world->occupiedCount();
    }
    std::lock_guard<std::mutex> lock(diag_mutex);
    if (age < 0.0) st.summary(diagnostic_updater::DiagnosticStatusWrapper::WARN, "no joint_states");
    else if (age > opt.joint_state_timeout)
      st.summary(diagnostic_updater::DiagnosticStatusWrapper::WARN, "joint_states stale");
    else st.summary(diagnostic_updater::DiagnosticStatusWrapper::OK, moving ? "moving" : "ready");
    st.add("joint_state_age_s", age);
    st.add("occupied_cells", cells);
    st.add("moving", moving ? "true" : "false");
    st.add("last_motion", last_motion);
    st.add("last_motion_status", last_motion_status);
    st.add("last_planning_time_s", last_planning_time);
  }
};

ArmMotionServer::ArmMotionServer(const ros::NodeHandle& nh, const ros::NodeHandle& pnh)
    : impl_(std::make_unique<Impl>(nh, pnh)) {}
ArmMotionServer::~ArmMotionServer() = default;
bool ArmMotionServer::start(std::string* error) { return impl_->start(error); }

}  // namespace snake_ik
