// inspection_executive: serves snake_msgs/Inspect (action ~inspect) with runMission() of snake_inspection's core over
// the robot's own actions: move_base (move_base_msgs/MoveBase), the capture node's ~capture_scene (CaptureScene) and
// its latched ~scan_plan, arm_motion's ~move_tool (MoveTool: INSERTION to the first standoff, KEEP_SPINE for the
// standoffs, approaches and scan steps, RETRACE to back out) and ut_imaging's ~acquire (AcquireFrame, store on).
// Then the inspection folder: the run's MFMC file (copied from ut_imaging's storage), model/ (the capture: views,
// poses, merged cloud, part, surface), scan_plan.yaml, the mission log,
// timing.yaml, analysis.yaml, and the analysis (defects.json, report.html, figures), and a latched ~defect_voxels
// (PointCloud2 in the specimen frame: voxels above half the detection level, field intensity = dB). The poses
// ut_imaging stored (in output.ut_reference_frame) go to the specimen frame through tf, written to the folder as
// reference_to_specimen.yaml for inspection_offline.
//
// Parameters: ~config (config/inspection_mission.yaml), ~analysis_config (config/inspection_analysis.yaml), and
// ~output_dir, ~ut_storage_directory overriding the file's output.directory, output.ut_storage_directory.
// The visual servo plugs in at ServoPort below (the line start's correction at the standoff); until it is there the
// mission runs open loop on the arm's model (Inspect.visual_servo is refused rather than ignored).
#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/simple_action_server.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <snake_msgs/AcquireFrame.h>
#include <snake_msgs/CaptureSceneAction.h>
#include <snake_msgs/InspectAction.h>
#include <snake_msgs/MoveToolAction.h>
#include <snake_msgs/ScanPlan.h>
#include <std_srvs/Trigger.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Vector3.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <yaml-cpp/yaml.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "snake_inspection/analysis.h"
#include "snake_inspection/mission.h"

namespace fs = std::filesystem;
namespace si = snake_inspection;

namespace {

extern "C" char** environ;

/** rosbag record of the mission's topics into one file while it lives (SIGINT on stop: the bag is closed cleanly). */
class BagRecorder {
 public:
  /** @return "" when recording, else why not */
  std::string start(const std::string& file, const std::vector<std::string>& topics) {
    if (topics.empty()) return "";
    std::vector<std::string> args = {"rosbag", "record", "-q", "--lz4", "-O", file, "__name:=inspection_bag_recorder"};
    args.insert(args.end(), topics.begin(), topics.end());
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(&a[0]);
    argv.push_back(nullptr);
    const int e = posix_spawnp(&pid_, "rosbag", nullptr, nullptr, argv.data(), environ);
    if (e != 0) {
      pid_ = -1;
      return std::string("cannot start rosbag record: ") + std::strerror(e);
    }
    return "";
  }
  /** Stops the recorder and waits up to @p timeout s for it to close the bag. @return "" or what went wrong */
  std::string stop(double timeout) {
    if (pid_ <= 0) return "";
    ::kill(pid_, SIGINT);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > until) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        pid_ = -1;
        return "rosbag record did not stop within " + std::to_string(timeout) + " s (killed; the bag may be *.active)";
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    pid_ = -1;
    return "";
  }
  ~BagRecorder() { stop(5.0); }

 private:
  pid_t pid_ = -1;
};

geometry_msgs::Pose toMsg(const si::ToolPose& p) {
  geometry_msgs::Pose m;
  m.position.x = p.position[0];
  m.position.y = p.position[1];
  m.position.z = p.position[2];
  m.orientation.x = p.orientation[0];
  m.orientation.y = p.orientation[1];
  m.orientation.z = p.orientation[2];
  m.orientation.w = p.orientation[3];
  return m;
}

si::ToolPose fromMsg(const geometry_msgs::Pose& m) {
  si::ToolPose p;
  p.position = {m.position.x, m.position.y, m.position.z};
  p.orientation = {m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w};
  return p;
}

std::string utcStamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y%m%dT%H%M%SZ", &tm);
  return b;
}

/** The visual servo's place: its correction of a line's start, measured at the standoff (none yet: open loop). */
class ServoPort : public si::ServoCorrection {};

class ExecutiveNode : public si::MissionPorts {
 public:
  ExecutiveNode(ros::NodeHandle nh, ros::NodeHandle pnh)
      : nh_(nh),
        pnh_(pnh),
        tf_(ros::Duration(60.0)),
        listener_(tf_),
        server_(
            pnh, "inspect", [this](const snake_msgs::InspectGoalConstPtr& g) { execute(g); }, false) {}
  // A mission still running at shutdown sees !ros::ok() as a cancel; its thread is joined here, before the members it
  // uses are destroyed (otherwise: a lock of a destroyed mutex, and the node aborts).
  ~ExecutiveNode() override { server_.shutdown(); }

  bool start(std::string* error) {
    std::string config, analysis_config;
    pnh_.param<std::string>("config", config, "");
    pnh_.param<std::string>("analysis_config", analysis_config, "");
    try {
      if (config.empty()) throw std::runtime_error("~config: not set (config/inspection_mission.yaml)");
      if (analysis_config.empty())
        throw std::runtime_error("~analysis_config: not set (config/inspection_analysis.yaml)");
      o_ = si::loadExecutiveNodeOptions(config);
      analysis_ = si::loadAnalysisFile(analysis_config);
      pnh_.getParam("output_dir", o_.output_directory);
      pnh_.getParam("ut_storage_directory", o_.ut_storage_directory);
      o_.validate();
    } catch (const std::exception& e) {
      *error = e.what();
      return false;
    }
    move_base_ = std::make_unique<actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>>(
        nh_, o_.move_base_action, false);
    capture_ =
        std::make_unique<actionlib::SimpleActionClient<snake_msgs::CaptureSceneAction>>(nh_, o_.capture_action, false);
    move_tool_ =
        std::make_unique<actionlib::SimpleActionClient<snake_msgs::MoveToolAction>>(nh_, o_.move_tool_action, false);
    acquire_ = nh_.serviceClient<snake_msgs::AcquireFrame>(o_.acquire_service);
    arm_recover_ = nh_.serviceClient<std_srvs::Trigger>(o_.arm_recover_service);
    plan_sub_ = nh_.subscribe(o_.scan_plan_topic, 1, &ExecutiveNode::onPlan, this);
    joints_sub_ = nh_.subscribe("joint_states", 1, &ExecutiveNode::onJoints, this);
    voxels_pub_ = pnh_.advertise<sensor_msgs::PointCloud2>("defect_voxels", 1, true);
    diagnostics_.setHardwareID("inspection_executive");
    diagnostics_.add("mission", this, &ExecutiveNode::diagnose);
    diag_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { diagnostics_.update(); });
    server_.start();
    ROS_INFO("inspection_executive: serving %s, output %s", pnh_.resolveName("inspect").c_str(),
             o_.output_directory.c_str());
    return true;
  }

  // ---- MissionPorts ----
  si::StepResult navigate() override {
    move_base_msgs::MoveBaseGoal g;
    g.target_pose.header.frame_id = o_.nav_frame;
    g.target_pose.header.stamp = ros::Time::now();
    g.target_pose.pose.position.x = o_.nav_x;
    g.target_pose.pose.position.y = o_.nav_y;
    g.target_pose.pose.orientation.z = std::sin(0.5 * o_.nav_yaw);
    g.target_pose.pose.orientation.w = std::cos(0.5 * o_.nav_yaw);
    return runAction(*move_base_, g, "move_base");
  }

  si::StepResult capture() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      have_plan_ = false;  // the plan of this capture, not a latched older one
    }
    const si::StepResult r = runAction(*capture_, snake_msgs::CaptureSceneGoal(), "capture");
    const snake_msgs::CaptureSceneResultConstPtr res = capture_->getResult();
    std::lock_guard<std::mutex> lock(mutex_);
    capture_dir_ = r.ok && res && !res->file.empty() ? fs::path(res->file).parent_path().string() : "";
    return r;
  }

  si::StepResult plan(std::vector<si::MissionPoint>* points) override {
    const ros::Time until = ros::Time::now() + ros::Duration(o_.plan_timeout);
    snake_msgs::ScanPlan plan;
    while (ros::ok() && !cancelled()) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (have_plan_) {
          plan = plan_;
          break;
        }
      }
      if (ros::Time::now() > until) return {false, "no scan plan on " + plan_sub_.getTopic() + " within the timeout"};
      ros::Duration(0.05).sleep();
    }
    if (plan.points.empty()) return {false, "the scan plan has no point"};
    plan_frame_ = plan.header.frame_id;
    plan_msg_ = plan;
    // The goal's region of interest: the plan's points inside its outline (x-y of its frame), indices kept.
    geometry_msgs::TransformStamped to_roi;
    if (!roi_.empty()) {
      try {
        to_roi = tf_.lookupTransform(roi_frame_, plan_frame_, ros::Time(0), ros::Duration(2.0));
      } catch (const tf2::TransformException& e) {
        return {false, "roi.header.frame_id: no transform " + plan_frame_ + " -> " + roi_frame_ + ": " + e.what()};
      }
    }
    const auto& r = to_roi.transform.rotation;
    const auto& t = to_roi.transform.translation;
    const tf2::Quaternion q(r.x, r.y, r.z, r.w);
    for (std::size_t k = 0; k < plan.points.size(); ++k) {
      const snake_msgs::ScanPoint& sp = plan.points[k];
      if (!roi_.empty()) {
        const tf2::Vector3 in_roi =
            tf2::quatRotate(q, tf2::Vector3(sp.pose.position.x, sp.pose.position.y, sp.pose.position.z)) +
            tf2::Vector3(t.x, t.y, t.z);
        if (!si::insideOutline(roi_, in_roi.x(), in_roi.y())) continue;
      }
      si::MissionPoint p;
      p.index = static_cast<std::uint32_t>(k);
      p.line = sp.line;
      p.pose = fromMsg(sp.pose);
      points->push_back(p);
    }
    if (points->empty())
      return {false, "no point of the scan plan (" + std::to_string(plan.points.size()) +
                         ") lies inside the goal's roi (x-y of " + roi_frame_ + ")"};
    if (!roi_.empty())
      ROS_INFO("inspection_executive: %zu of %zu plan points inside the goal's roi", points->size(),
               plan.points.size());
    return {true, ""};
  }

  si::StepResult insert(const si::ToolPose& first_standoff) override {
    if (o_.deploy_distance <= 0.0)
      return moveTool(first_standoff, snake_msgs::MoveToolGoal::INSERTION, o_.insertion_speed_scale);
    // Deploy on the feed axis short of the first standoff (si::deployPose); the lines are reached from there.
    si::ToolPose mount, tip;
    std::string why;
    if (!lookupPose(plan_frame_, o_.mount_frame, &mount, &why) || !lookupPose("tool0", o_.tip_frame, &tip, &why))
      return {false, "the deployment pose needs " + why};
    const si::ToolPose deploy = si::deployPose(mount, tip, first_standoff, o_.deploy_distance);
    ROS_INFO(
        "inspection_executive: inserting to the deployment pose (%.3f %.3f %.3f) in %s, %.3f m before the first "
        "standoff along %s's x axis",
        deploy.position[0], deploy.position[1], deploy.position[2], plan_frame_.c_str(), o_.deploy_distance,
        o_.mount_frame.c_str());
    return moveTool(deploy, snake_msgs::MoveToolGoal::INSERTION, o_.insertion_speed_scale);
  }

  si::StepResult moveProbe(const si::ToolPose& target, si::Motion kind) override {
    const double speed = kind == si::Motion::kScanStep   ? o_.scan_speed_scale
                         : kind == si::Motion::kApproach ? o_.approach_speed_scale
                                                         : o_.free_speed_scale;
    return moveTool(target, snake_msgs::MoveToolGoal::KEEP_SPINE, speed);
  }

  si::AcquireResult acquire(std::uint32_t index) override {
    snake_msgs::AcquireFrame srv;
    srv.request.scan_point_index = index;
    srv.request.store = true;
    if (!acquire_.call(srv)) return {si::AcquireStatus::kFailed, "service " + acquire_.getService() + " not there"};
    if (!srv.response.success) {
      const bool dropped = srv.response.message.find("not connected") != std::string::npos;
      return {dropped ? si::AcquireStatus::kDisconnected : si::AcquireStatus::kFailed, srv.response.message};
    }
    return {srv.response.info.coupled ? si::AcquireStatus::kCoupled : si::AcquireStatus::kUncoupled,
            srv.response.message};
  }

  bool waitInstrument(double timeout) override {
    // ut_imaging reconnects by itself (and reopens a released session at the next acquire): wait, then try again.
    ros::Duration(timeout).sleep();
    return true;
  }

  si::StepResult recoverArm() override {
    std_srvs::Trigger srv;
    if (!arm_recover_.waitForExistence(ros::Duration(5.0)) || !arm_recover_.call(srv))
      return {false, "service " + arm_recover_.getService() + " not there"};
    if (!srv.response.success) return {false, srv.response.message};
    ROS_WARN("inspection_executive: the arm recovered after a driver fault (%s); off the surface and on again",
             srv.response.message.c_str());
    const std::string why = waitReady();
    if (!why.empty()) return {false, why};
    return {true, srv.response.message};
  }

  si::StepResult retreat() override {
    return moveTool(si::ToolPose(), snake_msgs::MoveToolGoal::RETRACE, o_.insertion_speed_scale);
  }

  void halt() override {
    move_tool_->cancelAllGoals();
    move_base_->cancelAllGoals();
    capture_->cancelAllGoals();
  }

  bool cancelled() override { return !ros::ok() || server_.isPreemptRequested(); }

  void feedback(const si::MissionFeedback& f) override {
    snake_msgs::InspectFeedback fb;
    fb.stage = f.stage;
    fb.point = f.point;
    fb.points_total = f.points_total;
    fb.progress = f.progress;
    fb.tip_error = f.tip_error;
    server_.publishFeedback(fb);
    std::lock_guard<std::mutex> lock(mutex_);
    last_feedback_ = f;
  }

 private:
  template <class Client, class Goal>
  si::StepResult runAction(Client& client, const Goal& goal, const std::string& name) {
    if (!client.waitForServer(ros::Duration(5.0))) return {false, name + ": action server not there"};
    client.sendGoal(goal);
    const ros::Time until = ros::Time::now() + ros::Duration(o_.action_timeout);
    while (!client.waitForResult(ros::Duration(0.05))) {
      if (cancelled()) {
        client.cancelGoal();
        client.waitForResult(ros::Duration(5.0));
        return {false, name + ": cancelled"};
      }
      if (ros::Time::now() > until) {
        client.cancelGoal();
        return {false, name + ": no result within " + std::to_string(o_.action_timeout) + " s"};
      }
    }
    const actionlib::SimpleClientGoalState s = client.getState();
    if (s != actionlib::SimpleClientGoalState::SUCCEEDED)
      return {false, name + ": " + s.toString() + " " + s.getText()};
    return {true, ""};
  }

  /** @p child's pose in @p parent from tf (the latest). @return false, and @p why names the missing transform */
  bool lookupPose(const std::string& parent, const std::string& child, si::ToolPose* pose, std::string* why) {
    try {
      const geometry_msgs::TransformStamped t = tf_.lookupTransform(parent, child, ros::Time(0), ros::Duration(2.0));
      pose->position = {t.transform.translation.x, t.transform.translation.y, t.transform.translation.z};
      pose->orientation = {t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
                           t.transform.rotation.w};
      return true;
    } catch (const tf2::TransformException& e) {
      *why = "the transform " + parent + " <- " + child + ": " + e.what();
      return false;
    }
  }

  si::StepResult moveTool(const si::ToolPose& target, std::uint8_t mode, double speed) {
    snake_msgs::MoveToolGoal g;
    g.target.header.frame_id = plan_frame_;
    g.target.header.stamp = ros::Time(0);
    g.target.pose = toMsg(target);
    g.tip_frame = o_.tip_frame;
    g.mode = mode;
    g.speed_scale = speed;
    si::StepResult r = runAction(*move_tool_, g, "move_tool");
    const snake_msgs::MoveToolResultConstPtr res = move_tool_->getResult();
    r.arm_fault = !r.ok && res && res->error_code == snake_msgs::MoveToolResult::DRIVER_FAULT;
    if (r.ok) {
      if (res && res->error_code != snake_msgs::MoveToolResult::SUCCESS) r = {false, "move_tool: " + res->message};
    } else {
      // A refusal comes back aborted: out of reach, no path or in collision means the arm did not move.
      if (res && (res->error_code == snake_msgs::MoveToolResult::UNREACHABLE ||
                  res->error_code == snake_msgs::MoveToolResult::NO_PATH ||
                  res->error_code == snake_msgs::MoveToolResult::COLLISION)) {
        std::ostringstream m;
        m << "move_tool refused: " << res->message;
        if (res->error_code == snake_msgs::MoveToolResult::UNREACHABLE)
          m << " (the best configuration found is " << 1e3 * res->position_error << " mm / "
            << res->orientation_error * 180.0 / M_PI << " deg off the target)";
        r = {false, m.str(), true};
      }
    }
    return r;
  }

  void onJoints(const sensor_msgs::JointState::ConstPtr&) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_joints_ = ros::WallTime::now();
  }

  /** Waits for joint_states (the driver enabled and publishing) up to motion.ready_timeout. @return "" or why not */
  std::string waitReady() {
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(o_.ready_timeout);
    while (ros::ok() && !cancelled()) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!last_joints_.isZero() && (ros::WallTime::now() - last_joints_).toSec() < 0.5) return "";
      }
      if (ros::WallTime::now() > until)
        return "the arm is not ready: no joint_states on " + joints_sub_.getTopic() + " within " +
               std::to_string(o_.ready_timeout) + " s (driver not enabled?)";
      ros::WallDuration(0.05).sleep();
    }
    return "cancelled while waiting for the arm";
  }

  void onPlan(const snake_msgs::ScanPlan::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    plan_ = *m;
    have_plan_ = true;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& st) {
    std::lock_guard<std::mutex> lock(mutex_);
    st.summary(diagnostic_msgs::DiagnosticStatus::OK, running_ ? "inspecting" : "idle");
    st.add("stage", last_feedback_.stage);
    st.add("point", last_feedback_.point);
    st.add("points", last_feedback_.points_total);
    st.add("last result", last_result_);
  }

  /** The newest *.mfmc file in ut_imaging's storage written since @p since (empty when none). */
  std::string runFile(fs::file_time_type since) const {
    std::string best;
    fs::file_time_type best_t = since;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(o_.ut_storage_directory, ec))
      if (e.is_regular_file() && e.path().extension() == ".mfmc" && e.last_write_time() >= best_t) {
        best = e.path().string();
        best_t = e.last_write_time();
      }
    return best;
  }

  /** The scan plan the mission ran (the capture node's, as received): frame, spacing, step, every point's pose. */
  void writePlan(const fs::path& path) const {
    YAML::Emitter y;
    y << YAML::BeginMap << YAML::Key << "frame" << YAML::Value << plan_msg_.header.frame_id << YAML::Key << "roi_id"
      << YAML::Value << plan_msg_.roi_id << YAML::Key << "line_spacing_m" << YAML::Value << plan_msg_.line_spacing
      << YAML::Key << "step_m" << YAML::Value << plan_msg_.step << YAML::Key << "points" << YAML::Value
      << YAML::BeginSeq;
    for (const snake_msgs::ScanPoint& p : plan_msg_.points) {
      const geometry_msgs::Point& x = p.pose.position;
      const geometry_msgs::Quaternion& q = p.pose.orientation;
      y << YAML::Flow << YAML::BeginMap << YAML::Key << "line" << YAML::Value << p.line << YAML::Key << "index"
        << YAML::Value << p.index << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginSeq << x.x
        << x.y << x.z << YAML::EndSeq << YAML::Key << "orientation_xyzw" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << q.x << q.y << q.z << q.w << YAML::EndSeq << YAML::Key << "curvature" << YAML::Value << p.curvature
        << YAML::EndMap;
    }
    y << YAML::EndSeq << YAML::EndMap;
    std::ofstream out(path);
    out << y.c_str() << "\n";
    if (!out) throw std::runtime_error("cannot write " + path.string());
  }

  void publishVoxels(const si::AnalysisResult& a) {
    sensor_msgs::PointCloud2 cloud;
    cloud.header.frame_id = analysis_.frame_id;
    cloud.header.stamp = ros::Time::now();
    sensor_msgs::PointCloud2Modifier mod(cloud);
    mod.setPointCloud2Fields(4, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z",
                             1, sensor_msgs::PointField::FLOAT32, "intensity", 1, sensor_msgs::PointField::FLOAT32);
    const si::VolumeGrid& g = a.volume.grid;
    const double low = 0.5 * a.detection.detection_level;
    std::vector<std::size_t> keep;
    for (std::size_t i = 0; i < a.volume.value.size(); ++i)
      if (a.volume.hits[i] > 0 && a.volume.value[i] >= low) keep.push_back(i);
    mod.resize(keep.size());
    sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z"), in(cloud, "intensity");
    for (std::size_t i : keep) {
      const int ix = static_cast<int>(i % g.nx), iy = static_cast<int>((i / g.nx) % g.ny),
                iz = static_cast<int>(i / (static_cast<std::size_t>(g.nx) * g.ny));
      const si::Vec3 c = g.shape.toSpecimen(g.centre(ix, iy, iz));
      *x = static_cast<float>(c[0]);
      *y = static_cast<float>(c[1]);
      *z = static_cast<float>(c[2]);
      *in = static_cast<float>(si::toDb(a.volume.value[i], a.detection.reference_amplitude));
      ++x, ++y, ++z, ++in;
    }
    voxels_pub_.publish(cloud);
  }

  /** @brief The goal's region of interest into roi_ / roi_frame_; "" or the refusal naming the field. */
  std::string readRegion(const snake_msgs::InspectGoal& goal) {
    roi_.clear();
    if (goal.line_spacing != 0.0)
      return "line_spacing: must be 0 (the scan plan's spacing comes from the array's coverage, vision config "
             "scan_plan)";
    if (goal.step != 0.0) return "step: must be 0 (the scan plan's step is the vision config's scan_plan.step)";
    if (goal.roi.polygon.points.empty()) return "";
    std::vector<std::array<double, 2>> corners;
    for (const auto& c : goal.roi.polygon.points) corners.push_back({{c.x, c.y}});
    try {
      si::insideOutline(corners, 0.0, 0.0);
    } catch (const std::invalid_argument& e) {
      return std::string("roi.polygon: ") + e.what();
    }
    roi_frame_ = goal.roi.header.frame_id.empty() ? std::string("specimen") : goal.roi.header.frame_id;
    roi_ = corners;
    return "";
  }

  void execute(const snake_msgs::InspectGoalConstPtr& goal) {
    snake_msgs::InspectResult res;
    if (goal->visual_servo) {
      res.message = "visual_servo: the servo correction is not connected yet (ServoPort); send visual_servo false";
      server_.setAborted(res, res.message);
      return;
    }
    const std::string refused = readRegion(*goal);
    if (!refused.empty()) {
      res.message = refused;
      ROS_ERROR("inspection_executive: %s", refused.c_str());
      server_.setAborted(res, res.message);
      return;
    }
    const std::string not_ready = waitReady();
    if (!not_ready.empty()) {
      res.message = not_ready;
      ROS_ERROR("inspection_executive: %s", not_ready.c_str());
      if (server_.isPreemptRequested()) {
        server_.setPreempted(res, res.message);
      } else {
        server_.setAborted(res, res.message);
      }
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running_ = true;
    }
    const fs::path folder = fs::path(o_.output_directory) / ("inspection_" + utcStamp());
    std::error_code ec;
    fs::create_directories(folder, ec);
    fs::create_directories(o_.ut_storage_directory, ec);
    const fs::file_time_type since = fs::file_time_type::clock::now() - std::chrono::seconds(1);
    ServoPort servo;
    BagRecorder bag;
    const std::string bag_problem = bag.start((folder / "run.bag").string(), o_.bag_topics);
    if (!bag_problem.empty()) ROS_ERROR("inspection_executive: %s", bag_problem.c_str());
    si::MissionReport r = si::runMission(*this, o_.executive, &servo);
    const std::string bag_stop = bag.stop(10.0);
    if (!bag_stop.empty()) ROS_ERROR("inspection_executive: %s", bag_stop.c_str());
    for (const std::string& p : {bag_problem, bag_stop})
      if (!p.empty()) r.message += "; " + p;
    try {
      si::writeMissionLog(folder.string(), r, plan_frame_);
      writePlan(folder / "scan_plan.yaml");
    } catch (const std::exception& e) {
      ROS_ERROR("inspection_executive: %s", e.what());
    }
    std::string model;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      model = capture_dir_;
    }
    if (!model.empty()) {  // the capture's views, poses, merged cloud, part and surface
      fs::copy(model, folder / "model", fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
      if (ec) ROS_ERROR("inspection_executive: cannot copy the model %s: %s", model.c_str(), ec.message().c_str());
    }
    res.success = r.success;
    res.message = r.message;
    res.points_planned = static_cast<std::uint32_t>(r.points.size());
    res.points_acquired = r.acquired;
    res.points_uncoupled = r.uncoupled;
    // The run's MFMC file into the folder, then the analysis from the folder (what inspection_offline reads).
    const std::string run = runFile(since);
    if (!run.empty()) {
      const fs::path copy = folder / fs::path(run).filename();
      fs::copy_file(run, copy, fs::copy_options::overwrite_existing, ec);
      if (!ec) res.output_file = copy.string();
    }
    std::ofstream(folder / "analysis.yaml") << si::analysisYaml(analysis_);
    if (!res.output_file.empty()) {
      try {
        std::vector<si::FrameImage> frames = si::readStoredImages(res.output_file);
        if (o_.ut_reference_frame != analysis_.frame_id) {  // the stored poses into the specimen frame
          const geometry_msgs::TransformStamped t =
              tf_.lookupTransform(analysis_.frame_id, o_.ut_reference_frame, ros::Time(0), ros::Duration(1.0));
          const geometry_msgs::Quaternion& q = t.transform.rotation;
          si::RigidTransform rt;
          rt.rotation = {
              1 - 2 * (q.y * q.y + q.z * q.z), 2 * (q.x * q.y - q.z * q.w),     2 * (q.x * q.z + q.y * q.w),
              2 * (q.x * q.y + q.z * q.w),     1 - 2 * (q.x * q.x + q.z * q.z), 2 * (q.y * q.z - q.x * q.w),
              2 * (q.x * q.z - q.y * q.w),     2 * (q.y * q.z + q.x * q.w),     1 - 2 * (q.x * q.x + q.y * q.y)};
          rt.translation = {t.transform.translation.x, t.transform.translation.y, t.transform.translation.z};
          si::writeReferenceToSpecimen(folder.string(), rt);
          si::transformPoses(&frames, rt);
        }
        const si::AnalysisResult a = si::analyse(frames, analysis_);
        si::ReportContext ctx;
        ctx.source = fs::path(res.output_file).filename().string();
        ctx.mission_timing = r.timing;
        res.report_file = si::writeResults(folder.string(), a, analysis_, ctx);
        publishVoxels(a);
      } catch (const std::exception& e) {
        res.message += "; analysis: " + std::string(e.what());
      }
    } else {
      res.message += "; no run file of ut_imaging in " + o_.ut_storage_directory;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running_ = false;
      last_result_ = res.message;
    }
    ROS_INFO("inspection_executive: %s (%u of %u points, %u uncoupled); folder %s", res.message.c_str(),
             res.points_acquired, res.points_planned, res.points_uncoupled, folder.c_str());
    if (r.preempted) {
      server_.setPreempted(res, res.message);
    } else if (r.success) {
      server_.setSucceeded(res, res.message);
    } else {
      server_.setAborted(res, res.message);
    }
  }

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener listener_;
  actionlib::SimpleActionServer<snake_msgs::InspectAction> server_;
  si::ExecutiveNodeOptions o_;
  si::AnalysisOptions analysis_;
  std::unique_ptr<actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>> move_base_;
  std::unique_ptr<actionlib::SimpleActionClient<snake_msgs::CaptureSceneAction>> capture_;
  std::unique_ptr<actionlib::SimpleActionClient<snake_msgs::MoveToolAction>> move_tool_;
  ros::ServiceClient acquire_;
  ros::ServiceClient arm_recover_;
  ros::Subscriber plan_sub_;
  ros::Publisher voxels_pub_;
  diagnostic_updater::Updater diagnostics_;
  ros::Timer diag_timer_;
  std::mutex mutex_;
  snake_msgs::ScanPlan plan_, plan_msg_;
  std::vector<std::array<double, 2>> roi_;  // the goal's region of interest (x-y of roi_frame_); empty: the plan's
  std::string roi_frame_;
  ros::Subscriber joints_sub_;
  ros::WallTime last_joints_;  // last joint_states received (wall clock: the driver's rate, not sim time)
  std::string capture_dir_;    // folder the last capture was written to (model, surface), "" when none
  bool have_plan_ = false, running_ = false;
  std::string plan_frame_ = "specimen", last_result_;
  si::MissionFeedback last_feedback_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "inspection_executive");
  ExecutiveNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  std::string error;
  if (!node.start(&error)) {
    ROS_FATAL("inspection_executive: %s", error.c_str());
    return 1;
  }
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ros::waitForShutdown();
  return 0;
}
