#include "snake_base_driver/diff_drive.h"

#include <algorithm>
#include <cmath>

namespace snake_base_driver {

double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

Twist2D limitTwist(const Twist2D& t, const BaseDriverOptions& o) {
  Twist2D out{std::clamp(t.v, -o.max_linear_velocity, o.max_linear_velocity),
              std::clamp(t.omega, -o.max_angular_velocity, o.max_angular_velocity)};
  const WheelSpeeds w = DiffDriveKinematics(o.wheel_radius, o.wheel_separation).toWheels(out);
  const double fastest = std::max(std::fabs(w.left), std::fabs(w.right));
  if (fastest > o.maxWheelSpeed()) {
    const double s = o.maxWheelSpeed() / fastest;
    out.v *= s;
    out.omega *= s;
  }
  return out;
}

Twist2D rampTwist(const Twist2D& current, const Twist2D& target, double dt, const BaseDriverOptions& o) {
  const double dv = target.v - current.v;
  const double dw = target.omega - current.omega;
  // The fraction of the remaining change this step may make, the tighter of the two limits.
  const double need =
      std::max(std::fabs(dv) / (o.max_linear_acceleration * dt), std::fabs(dw) / (o.max_angular_acceleration * dt));
  if (need <= 1.0) return target;
  return {current.v + dv / need, current.omega + dw / need};
}

void WheelOdometry::update(double d_left, double d_right) {
  const double dl = r_ * d_left;
  const double dr = r_ * d_right;
  const double ds = 0.5 * (dl + dr);
  const double dth = (dr - dl) / b_;
  const double th = pose_.yaw;
  // Exact arc; the mid-point heading (its limit for a straight step) stands in for the chord direction.
  double fx, fy;  // displacement in the start frame
  if (std::fabs(dth) < 1e-9) {
    fx = ds;
    fy = 0.5 * ds * dth;
  } else {
    const double rho = ds / dth;
    fx = rho * std::sin(dth);
    fy = rho * (1.0 - std::cos(dth));
  }
  const double c = std::cos(th), s = std::sin(th);
  // Covariance with the mid-point heading model (first order, what the exact step reduces to for small dth).
  const double thm = th + 0.5 * dth;
  const double cm = std::cos(thm), sm = std::sin(thm);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -ds * sm;
  F(1, 2) = ds * cm;
  Eigen::Matrix<double, 3, 2> G;  // d(pose) / d(dl, dr)
  G(0, 0) = 0.5 * cm + ds * sm / (2.0 * b_);
  G(0, 1) = 0.5 * cm - ds * sm / (2.0 * b_);
  G(1, 0) = 0.5 * sm - ds * cm / (2.0 * b_);
  G(1, 1) = 0.5 * sm + ds * cm / (2.0 * b_);
  G(2, 0) = -1.0 / b_;
  G(2, 1) = 1.0 / b_;
  Eigen::Matrix2d Q = Eigen::Matrix2d::Zero();
  Q(0, 0) = k2_ * std::fabs(dl);
  Q(1, 1) = k2_ * std::fabs(dr);
  cov_ = F * cov_ * F.transpose() + G * Q * G.transpose();
  pose_.x += c * fx - s * fy;
  pose_.y += s * fx + c * fy;
  pose_.yaw = wrapAngle(th + dth);
  distance_ += std::fabs(ds);
}

void WheelOdometry::reset() {
  pose_ = Pose2D();
  cov_.setZero();
  distance_ = 0.0;
}

}  // namespace snake_base_driver
