#include "snake_arm_driver/transmission.h"

#include <snake_kinematics/cable_drive.h>

namespace snake_arm_driver {

CableTransmission::CableTransmission(const snake_kinematics::ArmModel& model, double feed_metres_per_rad)
    : drive_(std::make_unique<snake_kinematics::CableDrive>(model)), feed_metres_per_rad_(feed_metres_per_rad) {}

CableTransmission::~CableTransmission() = default;

MotorVector CableTransmission::toMotors(const DofVector& x) const {
  MotorVector m;
  const snake_kinematics::JointVector q = x.tail<snake_kinematics::kNumJoints>();
  m.head<kCableMotors>() = drive_->jointsToMotorAngles(q);
  m[kCableMotors] = x[0] / feed_metres_per_rad_;
  return m;
}

DofVector CableTransmission::toJoints(const MotorVector& m, const DofVector& seed) const {
  DofVector x;
  x[0] = m[kCableMotors] * feed_metres_per_rad_;
  snake_kinematics::CableInverseInfo info;
  x.tail<snake_kinematics::kNumJoints>() =
      drive_->motorAnglesToJoints(m.head<kCableMotors>(), seed.tail<snake_kinematics::kNumJoints>(), &info);
  if (!info.converged || !x.allFinite())
    throw snake_kinematics::CableDriveError("the inverse cable map did not converge (residual " +
                                            std::to_string(info.residual_rms) + " m)");
  return x;
}

}  // namespace snake_arm_driver
