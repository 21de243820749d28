// Differential-drive kinematics, velocity and acceleration limits, and the wheel odometry with its covariance.
#include <gtest/gtest.h>
#include <snake_base_driver/diff_drive.h>

#include <Eigen/Dense>
#include <cmath>

namespace {

using namespace snake_base_driver;

BaseDriverOptions options() {
  BaseDriverOptions o;  // the defaults are the shipped values (test_base_driver_options checks the file)
  return o;
}

TEST(DiffDrive, InverseAndForwardKinematicsAgree) {
  const DiffDriveKinematics k(0.085, 0.42);
  const WheelSpeeds w = k.toWheels({0.5, 0.0});
  EXPECT_NEAR(w.left, 0.5 / 0.085, 1e-12);
  EXPECT_NEAR(w.right, 0.5 / 0.085, 1e-12);
  const WheelSpeeds turn = k.toWheels({0.0, 1.0});  // on the spot: the right wheel forwards
  EXPECT_NEAR(turn.right, 0.21 / 0.085, 1e-12);
  EXPECT_NEAR(turn.left, -0.21 / 0.085, 1e-12);
  for (double v : {-0.7, 0.0, 0.3})
    for (double om : {-0.9, 0.0, 0.4}) {
      const Twist2D t = k.toTwist(k.toWheels({v, om}));
      EXPECT_NEAR(t.v, v, 1e-12);
      EXPECT_NEAR(t.omega, om, 1e-12);
    }
}

TEST(DiffDrive, LimitsClampAndKeepTheCurvature) {
  const BaseDriverOptions o = options();
  const Twist2D a = limitTwist({3.0, 0.0}, o);
  EXPECT_DOUBLE_EQ(a.v, 1.0);
  const Twist2D b = limitTwist({-0.2, -5.0}, o);
  EXPECT_DOUBLE_EQ(b.omega, -1.0);
  // 1 m/s and 1 rad/s together would need 14.2 rad/s at the outer wheel (12.57 is the top): scaled as a whole.
  const Twist2D c = limitTwist({1.0, 1.0}, o);
  EXPECT_NEAR(c.v / c.omega, 1.0, 1e-12);
  const WheelSpeeds w = DiffDriveKinematics(o.wheel_radius, o.wheel_separation).toWheels(c);
  EXPECT_NEAR(std::max(std::fabs(w.left), std::fabs(w.right)), o.maxWheelSpeed(), 1e-9);
  const Twist2D d = limitTwist({0.3, 0.2}, o);  // within every limit: unchanged
  EXPECT_DOUBLE_EQ(d.v, 0.3);
  EXPECT_DOUBLE_EQ(d.omega, 0.2);
}

TEST(DiffDrive, RampRespectsTheAccelerationLimits) {
  const BaseDriverOptions o = options();
  const double dt = 0.01;
  Twist2D t;
  int steps = 0;
  while ((t.v != 1.0 || t.omega != 0.5) && steps < 1000) {
    const Twist2D n = rampTwist(t, {1.0, 0.5}, dt, o);
    EXPECT_LE(std::fabs(n.v - t.v), o.max_linear_acceleration * dt + 1e-12);
    EXPECT_LE(std::fabs(n.omega - t.omega), o.max_angular_acceleration * dt + 1e-12);
    // Both components arrive together: the ramp keeps the commanded curvature all the way.
    if (n.omega != 0.0) {
      EXPECT_NEAR(n.v / n.omega, 2.0, 1e-9);
    }
    t = n;
    ++steps;
  }
  EXPECT_EQ(steps, 100);  // 1 m/s at 1 m/s^2 (0.5 rad/s at 1.5 rad/s^2 would take 34 steps)
}

TEST(WheelOdometry, StraightLineAndCircleAreExact) {
  const BaseDriverOptions o = options();
  WheelOdometry odo(o);
  for (int i = 0; i < 100; ++i) odo.update(0.1, 0.1);  // 10 rad of each wheel
  EXPECT_NEAR(odo.pose().x, 10.0 * o.wheel_radius, 1e-12);
  EXPECT_NEAR(odo.pose().y, 0.0, 1e-12);
  EXPECT_NEAR(odo.distance(), 0.85, 1e-12);
  odo.reset();
  // A full circle of radius 1 m in 1000 unequal steps returns to the start.
  const double R = 1.0, b = o.wheel_separation, r = o.wheel_radius;
  const int n = 1000;
  for (int i = 0; i < n; ++i) {
    const double step = 2.0 * M_PI / n * (1.0 + 0.5 * std::sin(i));
    odo.update(step * (R - b / 2) / r, step * (R + b / 2) / r);
  }
  double total = 0.0;
  for (int i = 0; i < n; ++i) total += 2.0 * M_PI / n * (1.0 + 0.5 * std::sin(i));
  // Position on the circle after the total angle, exactly.
  EXPECT_NEAR(odo.pose().x, R * std::sin(total), 1e-9);
  EXPECT_NEAR(odo.pose().y, R * (1.0 - std::cos(total)), 1e-9);
  EXPECT_NEAR(odo.pose().yaw, wrapAngle(total), 1e-9);
}

TEST(WheelOdometry, CovarianceGrowsWithTheDistance) {
  const BaseDriverOptions o = options();
  WheelOdometry odo(o);
  EXPECT_EQ(odo.covariance().norm(), 0.0);
  const double k2 = o.wheel_travel_std * o.wheel_travel_std, b = o.wheel_separation;
  for (int i = 0; i < 200; ++i) odo.update(0.05, 0.05);
  const double d = 200 * 0.05 * o.wheel_radius;
  // Along the path: var(x) = k^2 d / 2; heading: var(yaw) = 2 k^2 d / b^2; across it grows with d^3.
  EXPECT_NEAR(odo.covariance()(0, 0), 0.5 * k2 * d, 1e-9 * k2);
  EXPECT_NEAR(odo.covariance()(2, 2), 2.0 * k2 * d / (b * b), 1e-9 * k2);
  EXPECT_NEAR(odo.covariance()(1, 1), 2.0 * k2 / (b * b) * d * d * d / 3.0, 0.02 * k2 * d * d * d / (b * b));
  // Symmetric positive semi-definite.
  EXPECT_LT((odo.covariance() - odo.covariance().transpose()).norm(), 1e-15);
  EXPECT_GE(odo.covariance().determinant(), -1e-20);
  // Standing still adds nothing.
  const Eigen::Matrix3d before = odo.covariance();
  odo.update(0.0, 0.0);
  EXPECT_LT((odo.covariance() - before).norm(), 1e-18);
}

TEST(WheelOdometry, WrapAngle) {
  EXPECT_NEAR(wrapAngle(3.0 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(0.5), 0.5, 1e-15);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
