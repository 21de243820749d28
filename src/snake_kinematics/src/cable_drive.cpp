#include "snake_kinematics/cable_drive.h"

#include <cmath>

#include <Eigen/Cholesky>

namespace snake_kinematics {
namespace {

constexpr int kMaxNewtonIterations = 50;
constexpr double kStepTolerance = 1e-12;  // rad; Newton squares it, and the round trip needs 1e-9

}  // namespace

CableDrive::CableDrive(const ArmModel& model) : params_(model.cable_drive) {
  const double h = params_.disc_offset;
  double beta = 0.0;  // cumulative twist of F_j against snake_link_0 on the straight arm
  for (int j = 0; j < kNumJoints; ++j) {
    beta += model.dh[j].alpha;
    theta_offset_[j] = model.dh[j].theta_offset;
    for (int c = 0; c < kNumCables; ++c) lever_[j][c] = params_.hole_radius * std::cos(holeAngle(c) - beta);
  }
  for (int c = 0; c < kNumCables; ++c) {
    double rigid = 0.0;
    // Links between consecutive crossed joints j and j+1 (1-based); dh[j].a is that spacing.
    for (int j = 1; j < lastJoint(c); ++j) rigid += model.dh[j].a - 2.0 * h;
    rigid_length_[c] = rigid;
  }
  for (int s = 0; s < kNumSegments; ++s) {
    const double circumference = M_PI * (params_.drum_diameter[s] + params_.cable_diameter);
    const double helix = std::hypot(params_.drum_pitch, circumference);  // cable per drum turn
    motor_per_metre_[s] = 2.0 * M_PI * params_.gear_ratio[s] / helix;
  }
  straight_length_ = cableLengths(JointVector::Zero());
}

double CableDrive::holeAngle(int cable) const {
  const int segment = cable / kCablesPerSegment;
  const int k = cable % kCablesPerSegment;
  return params_.hole_angle_offset + (segment + kNumSegments * k) * params_.hole_spacing;
}

CableVector CableDrive::cableLengths(const JointVector& q) const {
  const double h = params_.disc_offset;
  CableVector out = rigid_length_;
  for (int j = 0; j < kNumJoints; ++j) {
    const double half = 0.5 * (q[j] + theta_offset_[j]);
    const double c = std::cos(half), s = std::sin(half);
    // Cables of segments whose last joint is >= j+1 cross joint j+1: indices from 3 * (j / 2) on.
    for (int cable = kCablesPerSegment * (j / 2); cable < kNumCables; ++cable) {
      out[cable] += 2.0 * (h * c - lever_[j][cable] * s);
    }
  }
  return out;
}

CableVector CableDrive::lengthChanges(const JointVector& q) const { return cableLengths(q) - straight_length_; }

CableJacobian CableDrive::lengthJacobian(const JointVector& q) const {
  const double h = params_.disc_offset;
  CableJacobian jac = CableJacobian::Zero();
  for (int j = 0; j < kNumJoints; ++j) {
    const double half = 0.5 * (q[j] + theta_offset_[j]);
    const double c = std::cos(half), s = std::sin(half);
    for (int cable = kCablesPerSegment * (j / 2); cable < kNumCables; ++cable) {
      jac(cable, j) = -(h * s + lever_[j][cable] * c);
    }
  }
  return jac;
}

CableVector CableDrive::jointsToMotorAngles(const JointVector& q) const {
  CableVector out = lengthChanges(q);
  for (int cable = 0; cable < kNumCables; ++cable) out[cable] *= motor_per_metre_[cable / kCablesPerSegment];
  return out;
}

JointVector CableDrive::motorAnglesToJoints(const CableVector& motor_angles, const JointVector& seed) const {
  CableInverseInfo info;
  const JointVector q = motorAnglesToJoints(motor_angles, seed, &info);
  if (!info.converged) throw CableDriveError("motorAnglesToJoints: Gauss-Newton did not converge");
  return q;
}

JointVector CableDrive::motorAnglesToJoints(const CableVector& motor_angles, const JointVector& seed,
                                            CableInverseInfo* info) const {
  *info = CableInverseInfo();
  if (!motor_angles.allFinite() || !seed.allFinite()) throw CableDriveError("motorAnglesToJoints: non-finite input");
  CableVector wanted = straight_length_;
  for (int cable = 0; cable < kNumCables; ++cable) {
    wanted[cable] += motor_angles[cable] / motor_per_metre_[cable / kCablesPerSegment];
  }
  // Gauss-Newton on the 24 x 16 least-squares problem; J^T J is positive definite (two independent cables per
  // segment at every in-limit configuration), so LDLT is enough.
  JointVector q = seed;
  for (int it = 1; it <= kMaxNewtonIterations; ++it) {
    const CableVector residual = cableLengths(q) - wanted;
    const CableJacobian jac = lengthJacobian(q);
    const JointVector step = (jac.transpose() * jac).ldlt().solve(-jac.transpose() * residual);
    if (!step.allFinite()) break;
    q += step;
    info->iterations = it;
    if (step.cwiseAbs().maxCoeff() < kStepTolerance) {
      info->converged = true;
      break;
    }
  }
  info->residual_rms = std::sqrt((cableLengths(q) - wanted).squaredNorm() / kNumCables);
  return q;
}

}  // namespace snake_kinematics
