/**
 * @file transmission.h
 * @brief Joint space <-> motor space of the arm: the 24 cable motors through the cable-drive map of
 *        snake_kinematics, and the feed motor through its rack.
 */
#pragma once

#include <snake_arm_driver/options.h>
#include <snake_kinematics/arm_model.h>

#include <Eigen/Core>

#include <memory>

namespace snake_kinematics {
class CableDrive;
}

namespace snake_arm_driver {

using snake_kinematics::DofVector;

/// Motor angles, rad of the motor shaft: [0..23] cable motors (3 * segment + cable), [24] the feed motor.
using MotorVector = Eigen::Matrix<double, kMotors, 1>;

/** @brief Maps configurations to motor angles and back; angles are relative to the zero pose (all joints 0). */
class Transmission {
 public:
  virtual ~Transmission() = default;
  /** @brief Motor angles that put the arm at @p x (feed m, joints rad). */
  virtual MotorVector toMotors(const DofVector& x) const = 0;
  /**
   * @brief The configuration that motor angles @p m put the arm in.
   * @param seed a nearby configuration (the previous answer) for the iterative inverse
   */
  virtual DofVector toJoints(const MotorVector& m, const DofVector& seed) const = 0;
};

/** @brief The real arm's transmission (SPEC section 6). */
class CableTransmission : public Transmission {
 public:
  /**
   * @param model arm model (cable-drive parameters)
   * @param feed_metres_per_rad feed travel per motor radian
   */
  CableTransmission(const snake_kinematics::ArmModel& model, double feed_metres_per_rad);
  ~CableTransmission() override;
  MotorVector toMotors(const DofVector& x) const override;
  DofVector toJoints(const MotorVector& m, const DofVector& seed) const override;

 private:
  std::unique_ptr<const snake_kinematics::CableDrive> drive_;
  double feed_metres_per_rad_;
};

}  // namespace snake_arm_driver
