// sim_lidar: the base's 2-D lidar.  Ray-casts the scene from the TRUE base pose (sim/base_pose, the base plant's
// truth; a simulator node may read sim/) times the lidar's mounting pose, and publishes what a lidar driver would:
// sensor_msgs/LaserScan on `scan` in frame `laser`, stamped with the true pose's stamp, at the configured rate.
// Fault injection for the navigation tests: ~fail (std_srvs/SetBool; or the ~fail parameter at start) stops the
// scans as a lost lidar does, and false brings them back.  With ~obstacle_scene (a scene YAML: the same room plus the
// obstacles that are to appear) ~obstacle (std_srvs/SetBool) switches the ray casting to that scene and back: an
// obstacle placed at run time, e.g. on a path the navigator has already planned.  Health on /diagnostics: scan rate,
// dropouts, the fault.
#include <cstdint>
#include <memory>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_srvs/SetBool.h>

#include "snake_world/conversions.h"
#include "snake_world/lidar.h"
#include "snake_world/scene.h"

namespace {

std::string requiredPath(const ros::NodeHandle& pnh, const std::string& name, const std::string& example) {
  std::string path;
  if (!pnh.getParam(name, path) || path.empty()) {
    throw snake_world::ConfigError("~" + name, "missing: the path of a YAML file such as " + example);
  }
  return path;
}

int run() {
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  const snake_world::Scene scene = snake_world::loadScene(requiredPath(pnh, "scene", "config/scenes/plant_room.yaml"));
  const snake_world::LidarOptions options =
      snake_world::loadLidarOptions(requiredPath(pnh, "config", "config/sim_lidar.yaml"));
  const std::string pose_topic = pnh.param<std::string>("pose_topic", "sim/base_pose");
  bool failed = pnh.param("fail", false);

  snake_world::RayCastLidar lidar(scene, options);
  // The scene with the obstacles that appear on ~obstacle true (optional).
  const std::string obstacle_scene = pnh.param<std::string>("obstacle_scene", "");
  std::unique_ptr<snake_world::RayCastLidar> obstacle_lidar;
  if (!obstacle_scene.empty()) {
    const snake_world::Scene extra = snake_world::loadScene(obstacle_scene);
    if (extra.frame != scene.frame) {
      throw snake_world::ConfigError("~obstacle_scene",
                                     "frame '" + extra.frame + "' is not the scene's '" + scene.frame + "'");
    }
    obstacle_lidar = std::make_unique<snake_world::RayCastLidar>(extra, options);
  }
  bool obstacle = false;
  ROS_INFO("sim_lidar: scene '%s' (%zu triangles), %d beams over %.1f..%.1f deg at %.1f Hz, frame %s, truth from %s",
           scene.name.c_str(), lidar.triangleCount(), lidar.beamCount(), options.angle_min * 180.0 / M_PI,
           options.angle_max * 180.0 / M_PI, options.rate, options.frame.c_str(), pose_topic.c_str());

  ros::Publisher scan_pub = nh.advertise<sensor_msgs::LaserScan>("scan", 5);

  // The latest true base pose; a scan is taken only from a pose newer than the last scan's.
  geometry_msgs::PoseStamped truth;
  bool have_truth = false;
  ros::Time last_stamp;
  ros::Subscriber pose_sub =
      nh.subscribe<geometry_msgs::PoseStamped>(pose_topic, 5, [&](const geometry_msgs::PoseStamped::ConstPtr& msg) {
        truth = *msg;
        have_truth = true;
      });
  ros::ServiceServer fail_srv = pnh.advertiseService<std_srvs::SetBool::Request, std_srvs::SetBool::Response>(
      "fail", [&](std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
        failed = req.data;
        res.success = true;
        res.message = failed ? "lidar loss injected: no scans until ~fail false" : "lidar restored";
        ROS_WARN("sim_lidar: %s", res.message.c_str());
        return true;
      });

  ros::ServiceServer obstacle_srv = pnh.advertiseService<std_srvs::SetBool::Request, std_srvs::SetBool::Response>(
      "obstacle", [&](std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
        if (!obstacle_lidar) {
          res.success = false;
          res.message = "no ~obstacle_scene given: nothing to place";
          return true;
        }
        obstacle = req.data;
        res.success = true;
        res.message = obstacle ? "obstacles of " + obstacle_scene + " placed" : "obstacles removed";
        ROS_WARN("sim_lidar: %s", res.message.c_str());
        return true;
      });

  // Health: scan rate against the configured one, the last revolution's returns and losses, the injected fault.
  diagnostic_updater::Updater updater;
  updater.setHardwareID("sim_lidar/" + scene.name);
  double min_rate = 0.8 * options.rate, max_rate = 1.2 * options.rate;
  diagnostic_updater::FrequencyStatus frequency(diagnostic_updater::FrequencyStatusParam(&min_rate, &max_rate, 0.1, 10),
                                                "scans");
  updater.add(frequency);
  snake_world::LidarScan scan;
  std::uint64_t published = 0, returns_total = 0, dropouts_total = 0;
  std::string waiting;
  updater.add("lidar", [&](diagnostic_updater::DiagnosticStatusWrapper& status) {
    if (failed) {
      status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "fault injected: lidar loss (not publishing)");
    } else if (!waiting.empty()) {
      status.summary(diagnostic_msgs::DiagnosticStatus::WARN, waiting);
    } else {
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, "publishing");
    }
    status.add("fault_injected", failed ? "true" : "false");
    status.add("obstacle_scene", obstacle ? obstacle_scene : std::string("-"));
    status.add("scans_published", published);
    status.add("beams", lidar.beamCount());
    status.add("ms_per_scan", 1e3 * scan.seconds);
    status.add("returns", scan.returns);
    status.add("no_returns", scan.no_returns);
    status.add("too_close", scan.too_close);
    status.add("dropouts", scan.dropouts);
    status.add("grazing", scan.grazing);
    // Of the returns the lidar could have measured (random dropouts / (dropouts + finite ranges)), since start.
    const std::uint64_t measurable = returns_total + dropouts_total;
    status.add("dropout_fraction", measurable > 0 ? static_cast<double>(dropouts_total) / measurable : 0.0);
  });

  ros::Rate loop(options.rate);
  while (ros::ok()) {
    ros::spinOnce();
    updater.update();
    if (failed) {
      loop.sleep();
      continue;
    }
    if (!have_truth || truth.header.stamp <= last_stamp) {
      waiting =
          have_truth ? "no new true base pose on " + pose_topic : "waiting for the true base pose on " + pose_topic;
      ROS_WARN_THROTTLE(5.0, "sim_lidar: %s", waiting.c_str());
      loop.sleep();
      continue;
    }
    if (truth.header.frame_id != scene.frame) {
      waiting = "true base pose in frame '" + truth.header.frame_id + "', not the scene's '" + scene.frame + "'";
      ROS_ERROR_THROTTLE(5.0, "sim_lidar: %s", waiting.c_str());
      loop.sleep();
      continue;
    }
    waiting.clear();
    last_stamp = truth.header.stamp;
    (obstacle ? *obstacle_lidar : lidar).scan(snake_world::fromMsg(truth.pose), &scan);
    auto msg = boost::make_shared<sensor_msgs::LaserScan>();
    snake_world::toMsg(scan, options, options.frame, last_stamp, msg.get());
    scan_pub.publish(msg);
    ++published;
    returns_total += scan.returns;
    dropouts_total += scan.dropouts;
    frequency.tick();
    if (!loop.sleep()) {
      ROS_WARN_THROTTLE(10.0, "sim_lidar: below %.1f Hz (last scan %.2f ms)", options.rate, 1e3 * scan.seconds);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_lidar");
  try {
    return run();
  } catch (const std::exception& e) {
    ROS_FATAL("sim_lidar: %s", e.what());
    return 1;
  }
}
