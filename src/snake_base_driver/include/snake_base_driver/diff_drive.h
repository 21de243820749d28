/**
 * @file diff_drive.h
 * @brief Differential-drive kinematics, velocity/acceleration limiting and wheel odometry with covariance.
 *
 * Conventions (REP-103/105): x forward, y left, yaw counter-clockwise; wheel angles positive when the wheel rolls
 * forwards.  v = r (w_r + w_l) / 2, omega = r (w_r - w_l) / b (r wheel radius, b wheel separation).
 */
#pragma once

#include <snake_base_driver/options.h>

#include <Eigen/Core>

namespace snake_base_driver {

/** @brief A planar body twist: forward speed (m/s) and yaw rate (rad/s). */
struct Twist2D {
  double v = 0.0;
  double omega = 0.0;
};

/** @brief Wheel speeds (rad/s), positive rolling forwards. */
struct WheelSpeeds {
  double left = 0.0;
  double right = 0.0;
};

/** @brief Planar pose in the odometry frame. */
struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;  ///< wrapped to (-pi, pi]
};

/** @brief Inverse and forward kinematics of the differential drive. */
class DiffDriveKinematics {
 public:
  /** @param wheel_radius m  @param wheel_separation m */
  DiffDriveKinematics(double wheel_radius, double wheel_separation) : r_(wheel_radius), b_(wheel_separation) {}
  /** @brief Wheel speeds of a twist (inverse kinematics). */
  WheelSpeeds toWheels(const Twist2D& t) const {
    return {(t.v - 0.5 * b_ * t.omega) / r_, (t.v + 0.5 * b_ * t.omega) / r_};
  }
  /** @brief Twist of wheel speeds (forward kinematics). */
  Twist2D toTwist(const WheelSpeeds& w) const { return {0.5 * r_ * (w.right + w.left), r_ * (w.right - w.left) / b_}; }
  double wheelRadius() const { return r_; }
  double wheelSeparation() const { return b_; }

 private:
  double r_, b_;
};

/**
 * @brief Clamps a twist to the velocity limits, then scales it down (keeping its curvature) until neither wheel
 *        exceeds its top speed.
 */
Twist2D limitTwist(const Twist2D& t, const BaseDriverOptions& o);

/**
 * @brief Acceleration limiting: moves @p current towards @p target by at most the acceleration limits times
 *        @p dt, both components reaching the target at the same time (the path keeps its curvature).
 */
Twist2D rampTwist(const Twist2D& current, const Twist2D& target, double dt, const BaseDriverOptions& o);

/**
 * @brief Dead-reckoning from the wheel rotation (encoders, not commands), with its covariance.
 *
 * Each update integrates the travel of both wheels exactly as an arc (the SE(2) exponential of a constant twist)
 * and propagates the pose covariance P <- F P F^T + G Q G^T with Q = diag(k^2 |d_l|, k^2 |d_r|) (k =
 * wheel_travel_std: random slip, uncorrelated between updates).
 */
class WheelOdometry {
 public:
  explicit WheelOdometry(const BaseDriverOptions& o)
      : r_(o.wheel_radius), b_(o.wheel_separation), k2_(o.wheel_travel_std * o.wheel_travel_std) {}
  /**
   * @brief Adds the wheel rotation since the last update.
   * @param d_left left wheel angle change, rad (positive rolling forwards)  @param d_right right, rad
   */
  void update(double d_left, double d_right);
  /** @brief Puts the base back at the origin with zero covariance. */
  void reset();
  const Pose2D& pose() const { return pose_; }
  /** @brief Covariance of (x, y, yaw). */
  const Eigen::Matrix3d& covariance() const { return cov_; }
  /** @brief Path length travelled by the base centre, m. */
  double distance() const { return distance_; }

 private:
  double r_, b_, k2_;
  Pose2D pose_;
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Zero();
  double distance_ = 0.0;
};

/** @brief Wraps an angle to (-pi, pi]. */
double wrapAngle(double a);

}  // namespace snake_base_driver
