// collision_monitor: the arm's links (Ø90 mm cylinders) against the scene; publishes a DiagnosticStatus on
// sim/collisions (read by tests only). With ~arm_frames_prefix (sim.launch: "sim/") the cylinders run through the
// simulated TRUE arm's frames from tf (<prefix>snake_link_0 .. 16, <prefix>tool0: the plant's sag, cable stretch
// and backlash included), so safety is judged on the truth; without it (a world without the plant) through FK of
// joint_states, the mount from arm.yaml and the base pose from tf.
#include <array>
#include <mutex>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "snake_world/collision.h"
#include "snake_world/conversions.h"
#include "snake_world/scene.h"

namespace {

int run() {
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::string scene_path, arm_path;
  if (!pnh.getParam("scene", scene_path)) throw snake_world::ConfigError("~scene", "missing (path of a scene YAML)");
  if (!pnh.getParam("arm_yaml", arm_path)) throw snake_world::ConfigError("~arm_yaml", "missing (config/arm.yaml)");
  const snake_world::Scene scene = snake_world::loadScene(scene_path);
  const snake_kinematics::ArmModel model = snake_kinematics::loadArmModel(arm_path);
  const std::string fixed_frame = pnh.param<std::string>("fixed_frame", scene.frame);
  const std::string base_frame = pnh.param<std::string>("base_frame", "base_link");
  const std::string frames_prefix = pnh.param<std::string>("arm_frames_prefix", "");
  const double rate = pnh.param("rate", 20.0);
  if (!(rate > 0.0 && rate <= 1000.0)) throw snake_world::ConfigError("~rate", "must be in (0, 1000] Hz");
  if (fixed_frame != scene.frame) {
    throw snake_world::ConfigError("~fixed_frame", "must equal the scene's frame '" + scene.frame + "'");
  }
  const snake_world::CollisionWorld world(scene);

  std::mutex mutex;
  snake_kinematics::DofVector x = snake_kinematics::DofVector::Zero();
  std::array<bool, snake_kinematics::kNumDof> seen{};
  bool fresh = false;
  ros::Subscriber sub =
      nh.subscribe<sensor_msgs::JointState>("joint_states", 10, [&](const sensor_msgs::JointState::ConstPtr& msg) {
        std::lock_guard<std::mutex> lock(mutex);
        snake_world::updateFromJointState(*msg, model, &x, &seen);
        fresh = true;
      });
  ros::Publisher pub = nh.advertise<diagnostic_msgs::DiagnosticStatus>("sim/collisions", 10);
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);

  ros::Rate loop(rate);
  std::vector<std::string> true_frames;
  if (!frames_prefix.empty()) {
    for (int i = 0; i <= snake_kinematics::kNumJoints; ++i) {
      true_frames.push_back(frames_prefix + "snake_link_" + std::to_string(i));
    }
    true_frames.push_back(frames_prefix + "tool0");
    sub.shutdown();
  }
  ros::Time last_stamp;
  while (ros::ok() && !true_frames.empty()) {
    ros::spinOnce();
    std::vector<Eigen::Vector3d> origins;
    ros::Time stamp;
    try {
      // One common time for every frame: the plant publishes them together.
      std::string error;
      if (!buffer.canTransform(fixed_frame, true_frames.back(), ros::Time(0), ros::Duration(0.1), &error)) {
        throw tf2::TransformException(error);
      }
      stamp = buffer.lookupTransform(fixed_frame, true_frames.back(), ros::Time(0)).header.stamp;
      for (const std::string& f : true_frames) {
        const geometry_msgs::TransformStamped t = buffer.lookupTransform(fixed_frame, f, stamp);
        origins.emplace_back(t.transform.translation.x, t.transform.translation.y, t.transform.translation.z);
      }
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(5.0, "collision_monitor: no true arm frames %s* in %s: %s", frames_prefix.c_str(),
                        fixed_frame.c_str(), e.what());
      loop.sleep();
      continue;
    }
    if (stamp == last_stamp) {  // nothing new from the plant since the last check
      loop.sleep();
      continue;
    }
    last_stamp = stamp;
    const snake_world::CollisionReport report =
        world.check(snake_world::cylindersThroughOrigins(origins, 0.5 * model.link_diameter));
    pub.publish(snake_world::toDiagnosticStatus(report, "sim/collisions"));
    if (report.in_collision) ROS_WARN_THROTTLE(2.0, "collision_monitor: %s", report.contacts.front().object.c_str());
    loop.sleep();
  }
  while (ros::ok()) {
    ros::spinOnce();
    snake_kinematics::DofVector q;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const bool complete = std::all_of(seen.begin(), seen.end(), [](bool b) { return b; });
      if (!fresh || !complete) {
        if (fresh) ROS_WARN_THROTTLE(10.0, "collision_monitor: joint_states lacks some of the 17 arm joints");
        loop.sleep();
        continue;
      }
      q = x;
      fresh = false;
    }
    geometry_msgs::TransformStamped base;
    try {
      base = buffer.lookupTransform(fixed_frame, base_frame, ros::Time(0), ros::Duration(0.1));
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(5.0, "collision_monitor: no pose %s -> %s: %s", fixed_frame.c_str(), base_frame.c_str(),
                        e.what());
      loop.sleep();
      continue;
    }
    const snake_world::CollisionReport report =
        world.check(snake_world::armCylinders(model, snake_world::fromMsg(base.transform), q));
    pub.publish(snake_world::toDiagnosticStatus(report, "sim/collisions"));
    if (report.in_collision) ROS_WARN_THROTTLE(2.0, "collision_monitor: %s", report.contacts.front().object.c_str());
    loop.sleep();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "collision_monitor");
  try {
    return run();
  } catch (const std::exception& e) {
    ROS_FATAL("collision_monitor: %s", e.what());
    return 1;
  }
}
