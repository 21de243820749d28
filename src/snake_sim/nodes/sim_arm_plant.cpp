// sim_arm_plant: the RMD-L motor emulators (in process, replacing the sim_motors program) and the arm plant that
// turns their TRUE shaft angles into the true arm.  Ground truth goes only to sim/ topics and sim/ tf frames.
#include <snake_can/can_error.h>
#include <snake_common/joint_state.h>
#include <snake_kinematics/arm_model.h>
#include <snake_sim/can/emulator_options.h>
#include <snake_sim/can/motor_emulator.h>
#include <snake_sim/plant/arm_plant.h>
#include <snake_sim/plant/limit_monitor.h>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/UInt64.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "join_bus.h"
#include "path_param.h"
#include "plant_loop.h"

namespace {

namespace sk = snake_kinematics;
namespace sp = snake_sim::plant;

geometry_msgs::TransformStamped stamped(const sk::Pose& pose, const std::string& parent, const std::string& child,
                                        const ros::Time& stamp) {
  geometry_msgs::TransformStamped t = tf2::eigenToTransform(pose);
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_arm_plant");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  const std::string bus_uri = pnh.param<std::string>("bus_uri", "");
  const double frame_loss = pnh.param("frame_loss", -1.0);
  const std::string prefix = pnh.param<std::string>("frame_prefix", "sim/");
  const std::string mount_frame = pnh.param<std::string>("mount_frame", "arm_mount");

  sk::ArmModel model;
  sp::PlantOptions plant_options;
  snake_sim::can::EmulatorOptions motor_options;
  int realtime_priority = 0;
  try {
    const std::string arm_config = snake_sim::requiredPathParam(pnh, "arm_config", "config/arm.yaml");
    const std::string plant_config = snake_sim::requiredPathParam(pnh, "plant_config", "config/sim_arm_plant.yaml");
    const std::string motors_config = snake_sim::requiredPathParam(pnh, "motors_config", "config/sim_motors.yaml");
    realtime_priority = sp::realtimePriorityParam(pnh);
    model = sk::loadArmModel(arm_config);
    plant_options = sp::loadPlantOptions(plant_config);
    motor_options = snake_sim::can::loadEmulatorOptions(motors_config);
    if (!bus_uri.empty()) motor_options.bus_uri = bus_uri;
    if (frame_loss >= 0.0) motor_options.faults.frame_loss_rate = frame_loss;
    motor_options.validate();
    for (int id = 1; id <= sp::kNumMotors; ++id) {
      if (std::find(motor_options.motor_ids.begin(), motor_options.motor_ids.end(), id) ==
          motor_options.motor_ids.end())
        throw std::invalid_argument(motors_config + ": sim_motors.motor_ids must include motor " + std::to_string(id) +
                                    " (the plant reads ids 1..25)");
    }
  } catch (const std::exception& e) {
    ROS_FATAL("sim_arm_plant: %s", e.what());
    return 1;
  }

  // The bus server may start after us: join it once it exists.
  std::unique_ptr<snake_sim::can::MotorEmulator> motors;
  try {
    motors = sp::joinBus(motor_options, "sim_arm_plant");
  } catch (const std::exception& e) {
    ROS_FATAL("sim_arm_plant: %s", e.what());
    return 1;
  }
  if (!motors) return 0;
  const bool realtime = sp::startEmulators(*motors, realtime_priority, "sim_arm_plant");
  ROS_INFO("sim_arm_plant: %zu motors%s on %s; plant at %.0f Hz, truth under %s", motor_options.motor_ids.size(),
           motor_options.brake_controller ? " + brakes" : "", motor_options.bus_uri.c_str(), plant_options.rate,
           prefix.c_str());

  sp::ArmPlant plant(model, plant_options);
  ros::Publisher joints_pub = nh.advertise<sensor_msgs::JointState>("sim/joint_states", 10);
  ros::Publisher tool_pub = nh.advertise<geometry_msgs::PoseStamped>("sim/tool_pose", 10);
  ros::Publisher probe_pub = nh.advertise<geometry_msgs::PoseStamped>("sim/probe_pose", 10);
  tf2_ros::TransformBroadcaster tf;
  // The true arm against its limits: a count on a latched topic (tests wait on it) and a status on /diagnostics.
  sp::TrueLimitMonitor limits(model, plant_options.limit_monitor.joint_tolerance,
                              plant_options.limit_monitor.feed_tolerance);
  ros::Publisher limits_pub = nh.advertise<std_msgs::UInt64>("sim/limit_violations", 1, true);
  std_msgs::UInt64 violations;
  limits_pub.publish(violations);

  sensor_msgs::JointState js = snake_common::makeJointState(model.jointNames(), std::vector<double>(sk::kNumDof),
                                                            std::vector<double>(sk::kNumDof));
  std::vector<std::string> link_frames;
  for (int i = 0; i <= sk::kNumJoints; ++i) link_frames.push_back(prefix + "snake_link_" + std::to_string(i));
  std::vector<geometry_msgs::TransformStamped> transforms;

  ros::WallTime last = ros::WallTime::now();
  return sp::runPlantLoop(*motors, realtime, plant_options.rate, motor_options.bus_uri, "sim_arm_plant", [&] {
    sp::MotorVector angles;
    for (int id = 1; id <= sp::kNumMotors; ++id) angles[id - 1] = motors->motor(id).true_angle;
    const ros::WallTime now = ros::WallTime::now();
    const double dt = (now - last).toSec();
    last = now;
    const sp::PlantState* st = nullptr;
    try {
      st = &plant.update(angles, dt);
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(2.0, "sim_arm_plant: %s", e.what());
      return;
    }
    if (limits.observe(*st)) {
      if (limits.violations() == 1)
        ROS_ERROR("sim_arm_plant: the TRUE arm left its limits: %s", limits.describe(limits.first()).c_str());
      else ROS_ERROR_THROTTLE(1.0, "sim_arm_plant: the TRUE arm is past its limits (%lu states; worst: %s)",
                              static_cast<unsigned long>(limits.violations()), limits.describe(limits.worst()).c_str());
      violations.data = limits.violations();
      limits_pub.publish(violations);
    }
    if (!st->cable_converged)
      ROS_WARN_THROTTLE(5.0, "sim_arm_plant: the cable inverse did not converge (residual %.3g m)", st->cable_residual);

    const ros::Time stamp = ros::Time::now();
    js.header.stamp = stamp;
    for (int i = 0; i < sk::kNumDof; ++i) {
      js.position[i] = st->dof[i];
      js.velocity[i] = st->dof_velocity[i];
    }
    joints_pub.publish(js);
    geometry_msgs::PoseStamped pose;
    pose.header.stamp = stamp;
    pose.header.frame_id = mount_frame;
    pose.pose = tf2::toMsg(st->tool0);
    tool_pub.publish(pose);
    pose.pose = tf2::toMsg(st->probe);
    probe_pub.publish(pose);

    transforms.clear();
    for (int i = 0; i <= sk::kNumJoints; ++i)
      transforms.push_back(stamped(st->frames[i], mount_frame, link_frames[i], stamp));
    transforms.push_back(stamped(st->tool0, mount_frame, prefix + model.tip_frame, stamp));
    transforms.push_back(stamped(st->probe, mount_frame, prefix + "probe", stamp));
    transforms.push_back(stamped(st->camera_link, mount_frame, prefix + "camera_link", stamp));
    transforms.push_back(stamped(st->camera_optical, mount_frame, prefix + "camera_depth_optical_frame", stamp));
    tf.sendTransform(transforms);
  }, [&](std::vector<diagnostic_msgs::DiagnosticStatus>* statuses) {
    diagnostic_updater::DiagnosticStatusWrapper st;
    st.name = "sim_arm_plant: true joint limits";
    st.hardware_id = motor_options.bus_uri;
    const double allowance_deg = limits.jointTolerance() * 180.0 / M_PI;
    if (limits.violations() == 0)
      st.summary(diagnostic_msgs::DiagnosticStatus::OK, "the true arm is inside its limits");
    else st.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "the true arm left its limits: " +
                                                                  limits.describe(limits.first()));
    st.add("states past a limit", limits.violations());
    st.add("states observed", limits.observed());
    st.add("worst", limits.describe(limits.worst()));
    st.add("joint allowance [deg]", allowance_deg);
    st.add("feed allowance [m]", limits.feedTolerance());
    double extreme = 0.0;
    for (int j = 1; j < sk::kNumDof; ++j) extreme = std::max(extreme, std::abs(limits.extremes()[j]));
    st.add("largest |true joint| [deg]", extreme * 180.0 / M_PI);
    statuses->push_back(st);
  });
}
