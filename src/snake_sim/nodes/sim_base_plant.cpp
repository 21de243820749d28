// sim_base_plant: the two RMD-L wheel drive emulators (in process, on the base's own bus, no brake controller) and
// the differential-drive plant that turns their TRUE shaft rotation into the true base pose in odom.  Ground truth
// goes only to sim/ topics and sim/ tf frames.
#include <snake_can/can_error.h>
#include <snake_kinematics/arm_model.h>
#include <snake_sim/can/emulator_options.h>
#include <snake_sim/can/motor_emulator.h>
#include <snake_sim/plant/base_plant.h>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "join_bus.h"
#include "path_param.h"
#include "plant_loop.h"

namespace {

namespace sp = snake_sim::plant;

Eigen::Isometry3d toIsometry(const sp::Pose2D& p) {
  // base_link lies on the floor (config/base.yaml).
  return Eigen::Isometry3d(Eigen::Translation3d(p.x, p.y, 0.0) * Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()));
}

/// "x y yaw_deg" (m, m, deg) -> pose; throws naming the parameter.
sp::Pose2D parseStartPose(const std::string& text) {
  std::istringstream in(text);
  sp::Pose2D p;
  double yaw_deg = 0.0;
  std::string rest;
  if (!(in >> p.x >> p.y >> yaw_deg) || (in >> rest) || !std::isfinite(p.x) || !std::isfinite(p.y) ||
      !std::isfinite(yaw_deg) || std::abs(p.x) > 100.0 || std::abs(p.y) > 100.0 || std::abs(yaw_deg) > 360.0)
    throw std::invalid_argument("~start_pose: '" + text + "' is not \"x y yaw_deg\" (m, m, deg; |x|, |y| <= 100)");
  p.yaw = std::remainder(yaw_deg * M_PI / 180.0, 2.0 * M_PI);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_base_plant");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  const std::string bus_uri = pnh.param<std::string>("bus_uri", "sim:///tmp/snake_base_can.sock");
  const double frame_loss = pnh.param("frame_loss", -1.0);
  const std::string prefix = pnh.param<std::string>("frame_prefix", "sim/");
  const std::string odom_frame = pnh.param<std::string>("odom_frame", "odom");
  const std::string base_frame = pnh.param<std::string>("base_frame", "base_link");
  // The true arm hangs off the true base: with ~arm_config the node publishes the static <prefix>base_link ->
  // <prefix>arm_mount of that arm.yaml (the mount the URDF's base_link -> arm_mount is generated from).
  const std::string arm_config = pnh.param<std::string>("arm_config", "");
  const std::string mount_frame = pnh.param<std::string>("mount_frame", prefix + "arm_mount");
  // The TRUE start pose of the base in odom (tests and benches displace the robot from the scene's nominal start);
  // the base driver's odometry still starts at the origin: nothing in the product is told.
  const std::string start_pose_text = pnh.param<std::string>("start_pose", "0 0 0");

  sp::BasePlantOptions plant_options;
  snake_sim::can::EmulatorOptions motor_options;
  snake_kinematics::Pose mount = snake_kinematics::Pose::Identity();
  int realtime_priority = 0;
  sp::Pose2D start_pose;
  try {
    start_pose = parseStartPose(start_pose_text);
    const std::string plant_config = snake_sim::requiredPathParam(pnh, "plant_config", "config/sim_base_plant.yaml");
    const std::string motors_config = snake_sim::requiredPathParam(pnh, "motors_config", "config/sim_motors.yaml");
    realtime_priority = sp::realtimePriorityParam(pnh);
    if (!arm_config.empty()) mount = snake_kinematics::loadArmModel(arm_config).mount;
    plant_options = sp::loadBasePlantOptions(plant_config);
    // The wheel drives take the motor model of sim_motors.yaml, with the base's ids, speed and acceleration.
    motor_options = sp::wheelDriveEmulatorOptions(plant_options, snake_sim::can::loadEmulatorOptions(motors_config));
    motor_options.bus_uri = bus_uri;
    if (frame_loss >= 0.0) motor_options.faults.frame_loss_rate = frame_loss;
    motor_options.validate();
  } catch (const std::exception& e) {
    ROS_FATAL("sim_base_plant: %s", e.what());
    return 1;
  }

  // The bus server may start after us: join it once it exists.
  std::unique_ptr<snake_sim::can::MotorEmulator> motors;
  try {
    motors = sp::joinBus(motor_options, "sim_base_plant");
  } catch (const std::exception& e) {
    ROS_FATAL("sim_base_plant: %s", e.what());
    return 1;
  }
  if (!motors) return 0;
  const bool realtime = sp::startEmulators(*motors, realtime_priority, "sim_base_plant");
  ROS_INFO(
      "sim_base_plant: wheel drives %d (left, mirrored) and %d (right) on %s; plant at %.0f Hz, slip %s, "
      "truth under %s",
      plant_options.left_motor_id, plant_options.right_motor_id, motor_options.bus_uri.c_str(), plant_options.rate,
      plant_options.slip.enabled ? "on" : "off", prefix.c_str());

  sp::BasePlant plant(plant_options);
  plant.setPose(start_pose);
  if (start_pose.x != 0.0 || start_pose.y != 0.0 || start_pose.yaw != 0.0)
    ROS_INFO("sim_base_plant: true start pose (%.3f m, %.3f m, %.2f deg) in %s", start_pose.x, start_pose.y,
             start_pose.yaw * 180.0 / M_PI, odom_frame.c_str());
  ros::Publisher pose_pub = nh.advertise<geometry_msgs::PoseStamped>("sim/base_pose", 10);
  tf2_ros::TransformBroadcaster tf;
  const std::string child_frame = prefix + base_frame;
  tf2_ros::StaticTransformBroadcaster static_tf;
  if (!arm_config.empty()) {
    geometry_msgs::TransformStamped m = tf2::eigenToTransform(mount);
    m.header.stamp = ros::Time::now();
    m.header.frame_id = child_frame;
    m.child_frame_id = mount_frame;
    static_tf.sendTransform(m);
  }

  double left_angle = motors->motor(plant_options.left_motor_id).true_angle;
  double right_angle = motors->motor(plant_options.right_motor_id).true_angle;
  ros::WallTime last = ros::WallTime::now();
  return sp::runPlantLoop(*motors, realtime, plant_options.rate, motor_options.bus_uri, "sim_base_plant", [&] {
    // The mean true shaft speed over the step (true angle difference / dt), so the wheels roll exactly as far as
    // the motors turned, whatever the loop's jitter.
    const double left_now = motors->motor(plant_options.left_motor_id).true_angle;
    const double right_now = motors->motor(plant_options.right_motor_id).true_angle;
    const ros::WallTime now = ros::WallTime::now();
    const double dt = (now - last).toSec();
    last = now;
    const double left_speed = dt > 0.0 ? (left_now - left_angle) / dt : 0.0;
    const double right_speed = dt > 0.0 ? (right_now - right_angle) / dt : 0.0;
    left_angle = left_now;
    right_angle = right_now;
    const sp::BaseState* st = nullptr;
    try {
      st = &plant.update(left_speed, right_speed, dt);
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(2.0, "sim_base_plant: %s", e.what());
      return;
    }

    const ros::Time stamp = ros::Time::now();
    const Eigen::Isometry3d base = toIsometry(st->pose);
    geometry_msgs::PoseStamped pose;
    pose.header.stamp = stamp;
    pose.header.frame_id = odom_frame;
    pose.pose = tf2::toMsg(base);
    pose_pub.publish(pose);

    geometry_msgs::TransformStamped t = tf2::eigenToTransform(base);
    t.header = pose.header;
    t.child_frame_id = child_frame;
    tf.sendTransform(t);
  });
}
