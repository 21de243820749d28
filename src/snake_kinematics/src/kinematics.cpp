#include "snake_kinematics/kinematics.h"

#include <cmath>

namespace snake_kinematics {
namespace {

inline Pose feedTransform(double feed) {
  Pose t = Pose::Identity();
  t.translation().x() = feed;
  return t;
}

/// Axis-angle vector theta*n of a unit quaternion, accurate for small angles and near pi.
Eigen::Vector3d quaternionLog(Eigen::Quaterniond q) {
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the short way round: theta in [0, pi]
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec() / q.w();
  return q.vec() * (2.0 * std::atan2(s, q.w()) / s);
}

}  // namespace

Pose dhTransform(const DhRow& row, double q) {
  const double theta = q + row.theta_offset;
  return dhTransform(row, std::cos(theta), std::sin(theta));
}

Pose dhTransform(const DhRow& row, double c, double s) {
  const double ca = row.cos_alpha;
  const double sa = row.sin_alpha;
  Pose t;
  t.linear() << c, -s, 0.0, s * ca, c * ca, -sa, s * sa, c * sa, ca;
  t.translation() << row.a, -sa * row.d, ca * row.d;
  return t;
}

DofVector makeDof(double feed, const JointVector& joints) {
  DofVector x;
  x[kFeedIndex] = feed;
  x.tail<kNumJoints>() = joints;
  return x;
}

JointVector jointsOf(const DofVector& x) { return x.tail<kNumJoints>(); }

Pose forwardKinematicsBase(const ArmModel& model, const JointVector& q) {
  Pose t = dhTransform(model.dh[0], q[0]);
  for (int i = 1; i < kNumJoints; ++i) t = composeRigid(t, dhTransform(model.dh[i], q[i]));
  return composeRigid(t, model.tool);
}

Pose forwardKinematics(const ArmModel& model, const DofVector& x) {
  Pose t = forwardKinematicsBase(model, jointsOf(x));
  t.translation().x() += x[kFeedIndex];  // Tx(d) * T: the feed only shifts along the mount's x
  return t;
}

void linkFrames(const ArmModel& model, const DofVector& x, LinkFrames* frames) {
  LinkFrames& f = *frames;
  f[0] = feedTransform(x[kFeedIndex]);
  for (int i = 1; i <= kNumJoints; ++i) f[i] = composeRigid(f[i - 1], dhTransform(model.dh[i - 1], x[i]));
  f[kToolFrameIndex] = composeRigid(f[kNumJoints], model.tool);
}

Jacobian toolJacobian(const ArmModel& model, const DofVector& x, Pose* tool_pose) {
  Jacobian jac;
  // Backward recursion: u = iT_n for i = 16 ... 1, then u = 0T_n.  Paul's differential-operator columns
  // need exactly these frames, so no inverse is ever formed.
  Pose u = model.tool;
  for (int i = kNumJoints; i >= 1; --i) {
    const Eigen::Matrix3d& r = u.linear();
    const Eigen::Vector3d& p = u.translation();
    // (p x c)_z = p_x c_y - p_y c_x for each column c of [n o a].
    jac.block<3, 1>(0, i) = p.x() * r.row(1).transpose() - p.y() * r.row(0).transpose();
    jac.block<3, 1>(3, i) = r.row(2).transpose();
    u = composeRigid(dhTransform(model.dh[i - 1], x[i]), u);
  }
  // Feed: translation along x of the frame before snake_link_0 (same orientation): [n_x o_x a_x].
  jac.block<3, 1>(0, kFeedIndex) = u.linear().row(0).transpose();
  jac.block<3, 1>(3, kFeedIndex).setZero();
  if (tool_pose) {
    *tool_pose = u;
    tool_pose->translation().x() += x[kFeedIndex];
  }
  return jac;
}

Jacobian toBaseFrame(const Jacobian& tool_jacobian, const Pose& tool_pose) {
  Jacobian out;
  out.topRows<3>().noalias() = tool_pose.linear() * tool_jacobian.topRows<3>();
  out.bottomRows<3>().noalias() = tool_pose.linear() * tool_jacobian.bottomRows<3>();
  return out;
}

Twist poseError(const Pose& current, const Pose& target) {
  Twist e;
  const Eigen::Matrix3d rt = current.linear().transpose();
  e.head<3>() = rt * (target.translation() - current.translation());
  e.tail<3>() = quaternionLog(Eigen::Quaterniond(rt * target.linear()));
  return e;
}

double rotationDistance(const Pose& a, const Pose& b) {
  const Eigen::Quaterniond q(a.linear().transpose() * b.linear());
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

}  // namespace snake_kinematics
