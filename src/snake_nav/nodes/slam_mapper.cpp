// slam_mapper: builds the occupancy grid of the floor from `scan` and the wheel odometry (tf odom -> base_link at
// the scan's stamp) with MRPT's ICP-SLAM (snake_nav::Mapper), while the base is driven.  Publishes the map latched
// on `map` (nav_msgs/OccupancyGrid, frame map) every publish_period_s, the mapper's map -> odom on tf, and saves the
// map in map_server's YAML + PGM format on ~save_map (std_srvs/Trigger) and on shutdown (~map_file).
#include <memory>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "ros_glue.h"
#include "snake_nav/options.h"

namespace {

int run() {
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  const snake_nav::MappingOptions options =
      snake_nav::loadMappingOptions(snake_nav_nodes::requiredPath(pnh, "config", "config/mapping.yaml"));
  const std::string map_file = pnh.param<std::string>("map_file", "");
  const bool save_on_shutdown = pnh.param("save_on_shutdown", true);
  snake_nav::Mapper mapper(options);

  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  tf2_ros::TransformBroadcaster broadcaster;
  ros::Publisher map_pub = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  std::string problem = "waiting for scans";
  bool have_mount = false;
  snake_nav::Pose2 base_T_laser;
  ros::Time last_publish;
  std::uint64_t tf_failures = 0;

  auto publishMap = [&](const ros::Time& stamp) {
    if (mapper.scans() == 0) return;
    auto msg = boost::make_shared<nav_msgs::OccupancyGrid>();
    snake_nav_nodes::toMsg(mapper.map(), options.frames.map, stamp, msg.get());
    map_pub.publish(msg);
    last_publish = ros::Time::now();
  };

  ros::Subscriber scan_sub =
      nh.subscribe<sensor_msgs::LaserScan>("scan", 5, [&](const sensor_msgs::LaserScan::ConstPtr& msg) {
        snake_nav::Pose2 odom_T_base;
        std::string error;
        if (!snake_nav_nodes::lookupScanPoses(buffer, options.frames.odom, options.frames.base, *msg, &have_mount,
                                              &base_T_laser, &odom_T_base, &error)) {
          ++tf_failures;
          problem = error;
          ROS_WARN_THROTTLE(5.0, "%s: scan skipped: %s", "slam_mapper", error.c_str());
          return;
        }
        const snake_nav::Pose2& odom = odom_T_base;
        try {
          mapper.addScan(odom, snake_nav_nodes::toScan(*msg, base_T_laser));
        } catch (const std::exception& e) {
          problem = std::string("scan refused: ") + e.what();
          ROS_WARN_THROTTLE(5.0, "slam_mapper: %s", problem.c_str());
          return;
        }
        problem.clear();
        geometry_msgs::TransformStamped t;
        t.header.stamp = msg->header.stamp;
        t.header.frame_id = options.frames.map;
        t.child_frame_id = options.frames.odom;
        t.transform = snake_nav_nodes::toTransform(snake_nav::compose(mapper.pose(), snake_nav::inverse(odom)));
        broadcaster.sendTransform(t);
        if ((ros::Time::now() - last_publish).toSec() >= options.publish_period) publishMap(msg->header.stamp);
      });

  auto save = [&](std::string* message) {
    if (map_file.empty()) {
      *message = "~map_file not set: nothing saved";
      return false;
    }
    if (mapper.scans() == 0) {
      *message = "no scan yet: nothing saved";
      return false;
    }
    try {
      const std::string pgm = snake_nav::saveMapFile(mapper.map(), map_file);
      *message = "saved " + map_file + " and " + pgm + " (" + std::to_string(mapper.keyframes()) + " keyframes)";
      return true;
    } catch (const std::exception& e) {
      *message = e.what();
      return false;
    }
  };
  ros::ServiceServer save_srv = pnh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "save_map", [&](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        res.success = save(&res.message);
        if (res.success) {
          ROS_INFO("slam_mapper: %s", res.message.c_str());
        } else {
          ROS_ERROR("slam_mapper: %s", res.message.c_str());
        }
        return true;
      });

  diagnostic_updater::Updater updater;
  updater.setHardwareID("slam_mapper");
  updater.add("mapping", [&](diagnostic_updater::DiagnosticStatusWrapper& status) {
    status.summary(problem.empty() ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::WARN,
                   problem.empty() ? "mapping" : problem);
    const snake_nav::Pose2 p = mapper.pose();
    status.add("scans", mapper.scans());
    status.add("keyframes", mapper.keyframes());
    status.add("tf_failures", tf_failures);
    status.add("x_m", p.x);
    status.add("y_m", p.y);
    status.add("yaw_deg", p.yaw * 180.0 / M_PI);
  });
  ros::Timer diag_timer = nh.createTimer(ros::Duration(1.0), [&](const ros::TimerEvent&) { updater.update(); });
  ROS_INFO("slam_mapper: ICP-SLAM at %.3f m per cell, map file '%s'", options.resolution, map_file.c_str());
  ros::spin();
  if (save_on_shutdown && mapper.scans() > 0) {
    std::string message;
    const bool ok = save(&message);
    std::fprintf(ok ? stdout : stderr, "slam_mapper: on shutdown: %s\n", message.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "slam_mapper");
  try {
    return run();
  } catch (const std::exception& e) {
    ROS_FATAL("slam_mapper: %s", e.what());
    return 1;
  }
}
