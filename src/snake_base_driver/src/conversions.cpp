#include "snake_base_driver/conversions.h"

#include <cmath>
#include <sstream>

namespace snake_base_driver {
namespace {

geometry_msgs::Quaternion yawQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

// Variance of the components a planar base does not move in: known to be zero, but not exactly (floor tilt).
constexpr double kPlanarVariance = 1e-6;

}  // namespace

nav_msgs::Odometry toOdometry(const Snapshot& s, const BaseDriverOptions& o, const ros::Time& stamp) {
  nav_msgs::Odometry m;
  m.header.stamp = stamp;
  m.header.frame_id = o.odom_frame;
  m.child_frame_id = o.base_frame;
  m.pose.pose.position.x = s.pose.x;
  m.pose.pose.position.y = s.pose.y;
  m.pose.pose.orientation = yawQuaternion(s.pose.yaw);
  // Row-major 6x6 over (x, y, z, roll, pitch, yaw).
  const int idx[3] = {0, 1, 5};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.pose.covariance[6 * idx[r] + idx[c]] = s.pose_covariance(r, c);
  for (int k : {2, 3, 4}) m.pose.covariance[6 * k + k] = kPlanarVariance;
  m.twist.twist.linear.x = s.measured.v;
  m.twist.twist.angular.z = s.measured.omega;
  m.twist.covariance[0] = o.linear_velocity_std * o.linear_velocity_std;
  m.twist.covariance[6 * 5 + 5] = o.angular_velocity_std * o.angular_velocity_std;
  for (int k : {1, 2, 3, 4}) m.twist.covariance[6 * k + k] = kPlanarVariance;
  return m;
}

geometry_msgs::TransformStamped toTransform(const Snapshot& s, const BaseDriverOptions& o, const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = o.odom_frame;
  t.child_frame_id = o.base_frame;
  t.transform.translation.x = s.pose.x;
  t.transform.translation.y = s.pose.y;
  t.transform.rotation = yawQuaternion(s.pose.yaw);
  return t;
}

sensor_msgs::JointState toJointState(const Snapshot& s, const BaseDriverOptions& o, const ros::Time& stamp) {
  sensor_msgs::JointState j;
  j.header.stamp = stamp;
  j.name = {o.left_joint, o.right_joint};
  j.position = {s.wheel_angle[kLeft], s.wheel_angle[kRight]};
  j.velocity = {s.wheel_speed[kLeft], s.wheel_speed[kRight]};
  return j;
}

bool checkTwist(const geometry_msgs::Twist& t, std::string* problem, std::string* ignored) {
  const std::pair<const char*, double> fields[6] = {{"linear.x", t.linear.x},   {"linear.y", t.linear.y},
                                                    {"linear.z", t.linear.z},   {"angular.x", t.angular.x},
                                                    {"angular.y", t.angular.y}, {"angular.z", t.angular.z}};
  std::ostringstream bad, extra;
  for (const auto& f : fields) {
    if (!std::isfinite(f.second)) {
      if (bad.str().empty()) bad << f.first << " = " << f.second;
    } else if (f.second != 0.0 && std::string(f.first) != "linear.x" && std::string(f.first) != "angular.z") {
      extra << (extra.str().empty() ? "" : ", ") << f.first << " = " << f.second;
    }
  }
  *problem = bad.str();
  *ignored = extra.str();
  return problem->empty();
}

}  // namespace snake_base_driver
