#include "snake_ik/conversions.h"

#include <cmath>

#include <snake_msgs/IkStatus.h>

namespace snake_ik {

uint8_t toMsgStatus(snake_kinematics::IkStatus status) {
  using snake_kinematics::IkStatus;
  switch (status) {
    case IkStatus::kSuccess:
      return snake_msgs::IkStatus::SUCCESS;
    case IkStatus::kMaxIterations:
      return snake_msgs::IkStatus::MAX_ITERATIONS;
    case IkStatus::kTimeout:
      return snake_msgs::IkStatus::TIMEOUT;
    case IkStatus::kNoProgress:
      return snake_msgs::IkStatus::NO_PROGRESS;
    case IkStatus::kInvalidInput:
      return snake_msgs::IkStatus::INVALID_INPUT;
  }
  return snake_msgs::IkStatus::INVALID_INPUT;
}

uint8_t toMsgStatus(snake_kinematics::FtlStatus status) {
  using snake_kinematics::FtlStatus;
  switch (status) {
    case FtlStatus::kSuccess:
      return snake_msgs::IkStatus::SUCCESS;
    case FtlStatus::kMaxIterations:
      return snake_msgs::IkStatus::MAX_ITERATIONS;
    case FtlStatus::kFeedLimit:
    case FtlStatus::kSpineEnd:
      return snake_msgs::IkStatus::UNREACHABLE;
    case FtlStatus::kInvalidInput:
      return snake_msgs::IkStatus::INVALID_INPUT;
  }
  return snake_msgs::IkStatus::INVALID_INPUT;
}

const char* msgStatusName(uint8_t status) {
  switch (status) {
    case snake_msgs::IkStatus::SUCCESS:
      return "SUCCESS";
    case snake_msgs::IkStatus::MAX_ITERATIONS:
      return "MAX_ITERATIONS";
    case snake_msgs::IkStatus::TIMEOUT:
      return "TIMEOUT";
    case snake_msgs::IkStatus::NO_PROGRESS:
      return "NO_PROGRESS";
    case snake_msgs::IkStatus::UNREACHABLE:
      return "UNREACHABLE";
    case snake_msgs::IkStatus::INVALID_INPUT:
      return "INVALID_INPUT";
    default:
      return "UNKNOWN";
  }
}

snake_kinematics::Pose fromMsg(const geometry_msgs::Pose& msg) {
  Eigen::Quaterniond q(msg.orientation.w, msg.orientation.x, msg.orientation.y, msg.orientation.z);
  snake_kinematics::Pose p = snake_kinematics::Pose::Identity();
  const double n = q.norm();
  // A zero or NaN quaternion stays NaN so that the solvers answer INVALID_INPUT instead of guessing a rotation.
  p.linear() = n > 0.0 ? Eigen::Matrix3d(Eigen::Quaterniond(q.coeffs() / n)) : Eigen::Matrix3d::Constant(NAN);
  p.translation() << msg.position.x, msg.position.y, msg.position.z;
  return p;
}

geometry_msgs::Pose toMsg(const snake_kinematics::Pose& pose) {
  const Eigen::Quaterniond q(pose.linear());
  geometry_msgs::Pose msg;
  msg.position.x = pose.translation().x();
  msg.position.y = pose.translation().y();
  msg.position.z = pose.translation().z();
  msg.orientation.w = q.w();
  msg.orientation.x = q.x();
  msg.orientation.y = q.y();
  msg.orientation.z = q.z();
  return msg;
}

snake_kinematics::DofVector fromJointState(const sensor_msgs::JointState& msg,
                                           const snake_kinematics::ArmModel& model) {
  using snake_kinematics::kNumDof;
  if (msg.position.size() != msg.name.size()) {
    throw JointStateError("JointState has " + std::to_string(msg.name.size()) + " names but " +
                          std::to_string(msg.position.size()) + " positions");
  }
  snake_kinematics::DofVector x;
  for (int i = 0; i < kNumDof; ++i) {
    const std::string& name = i == 0 ? model.feed.joint : model.dh[i - 1].joint;
    int found = -1;
    for (std::size_t k = 0; k < msg.name.size(); ++k) {
      if (msg.name[k] != name) continue;
      if (found >= 0) throw JointStateError("JointState names " + name + " twice");
      found = static_cast<int>(k);
    }
    if (found < 0) throw JointStateError("JointState lacks " + name);
    if (!std::isfinite(msg.position[found])) throw JointStateError("JointState position of " + name + " is not finite");
    x[i] = msg.position[found];
  }
  return x;
}

sensor_msgs::JointState toJointState(const snake_kinematics::DofVector& x, const snake_kinematics::ArmModel& model) {
  sensor_msgs::JointState msg;
  for (int i = 0; i < snake_kinematics::kNumDof; ++i) {
    msg.name.push_back(i == 0 ? model.feed.joint : model.dh[i - 1].joint);
    msg.position.push_back(x[i]);
  }
  return msg;
}

}  // namespace snake_ik
