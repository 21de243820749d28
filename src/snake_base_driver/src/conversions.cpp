#include "snake_base_driver/conversions.h"

#include <snake_common/joint_state.h>
#include <tf2_eigen/tf2_eigen.h>

#include <cmath>
#include <sstream>

namespace snake_base_driver {
namespace {

// Variance of the components a planar base does not move in: known to be zero, but not exactly (floor tilt).
constexpr double kPlanarVariance = 1e-6;

}  // namespace

Eigen::Isometry3d toIsometry(const Pose2D& p) {
  return Eigen::Translation3d(p.x, p.y, 0.0) * Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ());
}

ros::Time toRosTime(Snapshot::Clock::time_point t, Snapshot::Clock::time_point steady_now, const ros::Time& ros_now) {
  return ros_now - ros::Duration(std::chrono::duration<double>(steady_now - t).count());
}

nav_msgs::Odometry toOdometry(const Snapshot& s, const BaseDriverOptions& o, const ros::Time& stamp) {
  nav_msgs::Odometry m;
  m.header.stamp = stamp;
  m.header.frame_id = o.odom_frame;
  m.child_frame_id = o.base_frame;
  m.pose.pose = tf2::toMsg(toIsometry(s.pose));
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
  geometry_msgs::TransformStamped t = tf2::eigenToTransform(toIsometry(s.pose));
  t.header.stamp = stamp;
  t.header.frame_id = o.odom_frame;
  t.child_frame_id = o.base_frame;
  return t;
}

sensor_msgs::JointState toJointState(const Snapshot& s, const BaseDriverOptions& o, const ros::Time& stamp) {
  sensor_msgs::JointState j =
      snake_common::makeJointState({o.left_joint, o.right_joint}, {s.wheel_angle[kLeft], s.wheel_angle[kRight]},
                                   {s.wheel_speed[kLeft], s.wheel_speed[kRight]});
  j.header.stamp = stamp;
  return j;
}

snake_common::Status checkTwist(const geometry_msgs::Twist& t, std::string* ignored) {
  const std::pair<const char*, double> fields[6] = {{"linear.x", t.linear.x},   {"linear.y", t.linear.y},
                                                    {"linear.z", t.linear.z},   {"angular.x", t.angular.x},
                                                    {"angular.y", t.angular.y}, {"angular.z", t.angular.z}};
  snake_common::Status status;
  std::ostringstream extra;
  for (const auto& f : fields) {
    const bool followed = std::string(f.first) == "linear.x" || std::string(f.first) == "angular.z";
    if (!std::isfinite(f.second)) {
      if (status.isOk()) {
        std::ostringstream why;
        why << f.second << ", not a finite number";
        status = snake_common::Status::error(snake_common::FaultCode::kInvalidArgument, why.str(), f.first);
      }
    } else if (f.second != 0.0 && !followed) {
      extra << (extra.str().empty() ? "" : ", ") << f.first << " = " << f.second;
    }
  }
  *ignored = extra.str();
  return status;
}

}  // namespace snake_base_driver
