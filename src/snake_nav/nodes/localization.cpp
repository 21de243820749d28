// localization: Monte-Carlo localisation of the base on a map (MRPT, snake_nav::Localizer).  Loads the map
// (~map: map_server YAML + PGM) and serves it latched on `map`; from `scan` and the wheel odometry (tf odom ->
// base_link at the scan's stamp) it publishes tf map -> odom (REP-105, post-dated by transform_tolerance_s) and the
// base's pose with covariance on `localization/pose`.  `initialpose` (rviz's 2D Pose Estimate) restarts the filter
// there.  Localisation quality on /diagnostics: particle spread, scan fitness, particles, effective sample size.
#include <memory>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "ros_glue.h"
#include "snake_nav/options.h"

namespace {

int run() {
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  const std::string config = snake_nav_nodes::requiredPath(pnh, "config", "config/localization.yaml");
  const std::string map_path = snake_nav_nodes::requiredPath(pnh, "map", "config/maps/plant_room.yaml");
  const snake_nav::LocalizationOptions options = snake_nav::loadLocalizationOptions(config);
  const snake_nav::GridMap map = snake_nav::loadMapFile(map_path);
  snake_nav::Localizer localizer(map, options);
  if (pnh.param("use_initial_pose", true)) {
    localizer.setPose({options.initial_x, options.initial_y, options.initial_yaw}, options.initial_std_xy,
                      options.initial_std_yaw);
  }

  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  tf2_ros::TransformBroadcaster broadcaster;
  ros::Publisher map_pub = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  ros::Publisher pose_pub = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("localization/pose", 5);
  {
    auto msg = boost::make_shared<nav_msgs::OccupancyGrid>();
    snake_nav_nodes::toMsg(map, options.frames.map, ros::Time::now(), msg.get());
    map_pub.publish(msg);
  }

  std::string problem;
  bool have_mount = false;
  snake_nav::Pose2 base_T_laser;
  ros::Time last_scan;
  std::uint64_t scans = 0, tf_failures = 0, initial_poses = 0;
  double ms_per_update = 0.0;

  ros::Subscriber scan_sub =
      nh.subscribe<sensor_msgs::LaserScan>("scan", 5, [&](const sensor_msgs::LaserScan::ConstPtr& msg) {
        snake_nav::Pose2 odom_T_base;
        std::string error;
        if (!snake_nav_nodes::lookupScanPoses(buffer, options.frames.odom, options.frames.base, *msg, &have_mount,
                                              &base_T_laser, &odom_T_base, &error)) {
          ++tf_failures;
          problem = error;
          ROS_WARN_THROTTLE(5.0, "%s: scan skipped: %s", "localization", error.c_str());
          return;
        }
        ++scans;
        last_scan = ros::Time::now();
        const ros::WallTime t0 = ros::WallTime::now();
        try {
          if (localizer.update(odom_T_base, snake_nav_nodes::toScan(*msg, base_T_laser)))
            ms_per_update = 1e3 * (ros::WallTime::now() - t0).toSec();
        } catch (const std::exception& e) {
          problem = std::string("scan refused: ") + e.what();
          ROS_WARN_THROTTLE(5.0, "localization: %s", problem.c_str());
          return;
        }
        problem.clear();
        const snake_nav::Localization& e = localizer.estimate();
        if (!e.initialised) return;
        geometry_msgs::TransformStamped t;
        t.header.stamp = msg->header.stamp + ros::Duration(options.transform_tolerance);
        t.header.frame_id = options.frames.map;
        t.child_frame_id = options.frames.odom;
        t.transform = snake_nav_nodes::toTransform(e.map_T_odom);
        broadcaster.sendTransform(t);
        geometry_msgs::PoseWithCovarianceStamped pose;
        pose.header.stamp = msg->header.stamp;
        pose.header.frame_id = options.frames.map;
        const geometry_msgs::Transform p = snake_nav_nodes::toTransform(e.pose);
        pose.pose.pose.position.x = p.translation.x;
        pose.pose.pose.position.y = p.translation.y;
        pose.pose.pose.orientation = p.rotation;
        // 6x6 (x y z roll pitch yaw): the planar 3x3 at rows/columns 0, 1, 5.
        const int idx[3] = {0, 1, 5};
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            pose.pose.covariance[static_cast<std::size_t>(6 * idx[r] + idx[c])] =
                e.covariance[static_cast<std::size_t>(3 * r + c)];
        pose_pub.publish(pose);
      });

  ros::Subscriber init_sub = nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
      "initialpose", 2, [&](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
        if (!msg->header.frame_id.empty() && msg->header.frame_id != options.frames.map) {
          ROS_ERROR("localization: initialpose in frame '%s' refused (expected '%s')", msg->header.frame_id.c_str(),
                    options.frames.map.c_str());
          return;
        }
        const auto& c = msg->pose.covariance;
        const double std_xy = std::sqrt(std::max({c[0], c[7], 1e-6}));
        const double std_yaw = std::sqrt(std::max(c[35], 1e-6));
        const snake_nav::Pose2 p{msg->pose.pose.position.x, msg->pose.pose.position.y,
                                 tf2::getYaw(msg->pose.pose.orientation)};
        localizer.setPose(p, std_xy, std_yaw);
        ++initial_poses;
        ROS_INFO("localization: initial pose (%.3f, %.3f, %.1f deg), std %.3f m %.1f deg", p.x, p.y,
                 p.yaw * 180.0 / M_PI, std_xy, std_yaw * 180.0 / M_PI);
      });

  diagnostic_updater::Updater updater;
  updater.setHardwareID("localization");
  updater.add("localization", [&](diagnostic_updater::DiagnosticStatusWrapper& status) {
    const snake_nav::Localization& e = localizer.estimate();
    const double since_scan = last_scan.isZero() ? -1.0 : (ros::Time::now() - last_scan).toSec();
    if (!e.initialised) {
      status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no initial pose (publish initialpose)");
    } else if (since_scan < 0.0 || since_scan > 1.0) {
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "no scan for over 1 s: not localising");
    } else if (!problem.empty()) {
      status.summary(diagnostic_msgs::DiagnosticStatus::WARN, problem);
    } else if (e.updates > 0 && (e.std_xy > options.warn_std_xy || e.std_yaw > options.warn_std_yaw)) {
      status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "particle spread above the quality limits");
    } else if (e.updates > 0 && e.fitness < options.warn_fitness) {
      status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "the scan fits the map poorly");
    } else {
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, e.updates > 0 ? "localised" : "waiting for a scan");
    }
    status.add("x_m", e.pose.x);
    status.add("y_m", e.pose.y);
    status.add("yaw_deg", e.pose.yaw * 180.0 / M_PI);
    status.add("std_xy_m", e.std_xy);
    status.add("std_yaw_deg", e.std_yaw * 180.0 / M_PI);
    status.add("fitness", e.fitness);
    status.add("ess", e.ess);
    status.add("particles", e.particles);
    status.add("updates", e.updates);
    status.add("scans", scans);
    status.add("tf_failures", tf_failures);
    status.add("initial_poses", initial_poses);
    status.add("ms_per_update", ms_per_update);
  });
  ros::Timer diag_timer = nh.createTimer(ros::Duration(1.0), [&](const ros::TimerEvent&) { updater.update(); });
  ROS_INFO("localization: map %s (%dx%d at %.3f m), %d..%d particles", map_path.c_str(), map.width, map.height,
           map.resolution, options.min_particles, options.max_particles);
  ros::spin();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "localization");
  try {
    return run();
  } catch (const std::exception& e) {
    ROS_FATAL("localization: %s", e.what());
    return 1;
  }
}
