#include "snake_ik/conversions.h"

#include <cmath>
#include <vector>

#include <snake_msgs/IkStatus.h>
#include <tf2_eigen/tf2_eigen.h>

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
  Eigen::Quaterniond q;
  tf2::fromMsg(msg.orientation, q);
  Eigen::Vector3d t;
  tf2::fromMsg(msg.position, t);
  snake_kinematics::Pose p = snake_kinematics::Pose::Identity();
  const double n = q.norm();
  // A zero or NaN quaternion stays NaN so that the solvers answer INVALID_INPUT instead of guessing a rotation.
  p.linear() = n > 0.0 ? Eigen::Matrix3d(Eigen::Quaterniond(q.coeffs() / n)) : Eigen::Matrix3d::Constant(NAN);
  p.translation() = t;
  return p;
}

geometry_msgs::Pose toMsg(const snake_kinematics::Pose& pose) { return tf2::toMsg(pose); }

snake_kinematics::DofVector fromJointState(const sensor_msgs::JointState& msg,
                                           const snake_kinematics::ArmModel& model) {
  snake_kinematics::DofVector x;
  snake_common::positionsByName(msg, model.jointNames(), x.data());
  return x;
}

sensor_msgs::JointState toJointState(const snake_kinematics::DofVector& x, const snake_kinematics::ArmModel& model) {
  return snake_common::makeJointState(model.jointNames(), std::vector<double>(x.data(), x.data() + x.size()));
}

}  // namespace snake_ik
