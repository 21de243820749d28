#include <snake_sim/plant/arm_plant.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <random>
#include <stdexcept>

namespace snake_sim {
namespace plant {

namespace sk = snake_kinematics;

namespace {
constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
constexpr double kHalfPi = 0.5 * 3.14159265358979323846;
}  // namespace

ArmPlant::ArmPlant(const sk::ArmModel& model, const PlantOptions& options)
    : nominal_(model), true_model_(model), options_(options), drive_(model) {
  options_.validate();
  // Every random value is drawn whatever is enabled, so switching one source off leaves the others unchanged.
  std::mt19937_64 rng(options_.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  sk::JointVector offsets;
  for (int i = 0; i < sk::kNumJoints; ++i) offsets[i] = unit(rng) * options_.zero_offsets.std_dev;
  std::array<double, sk::kNumJoints + 1> length_errors{};
  for (double& e : length_errors) e = unit(rng) * options_.link_lengths.std_dev;

  if (options_.zero_offsets.enabled) zero_offsets_ = offsets;
  if (options_.link_lengths.enabled) {
    for (int i = 0; i < sk::kNumJoints; ++i) true_model_.dh[i].a += length_errors[i];
    const Eigen::Vector3d t = true_model_.tool.translation();
    if (t.norm() > 0.0) true_model_.tool.translation() = t + length_errors[sk::kNumJoints] * t.normalized();
  }
  // A cable is as long as its lead from the drum plus its run along the arm to its end disc.
  const sk::CableVector run = drive_.cableLengths(sk::JointVector::Zero());
  for (int c = 0; c < sk::kNumCables; ++c)
    cable_stiffness_[c] = options_.elasticity.cable_axial_stiffness / (options_.elasticity.cable_lead_length + run[c]);

  state_.dof.setZero();
  state_.dof_velocity.setZero();
  state_.cable_joints.setZero();
  state_.sag.setZero();
  computePoses();
}

Eigen::Matrix<double, sk::kNumJoints, sk::kNumJoints> ArmPlant::jointStiffness(const sk::JointVector& q) const {
  const sk::CableJacobian j = drive_.lengthJacobian(q);
  return j.transpose() * cable_stiffness_.asDiagonal() * j;
}

sk::JointVector ArmPlant::gravityTorque(const sk::DofVector& x) const {
  sk::LinkFrames f;
  sk::linkFrames(true_model_, x, &f);
  const Eigen::Vector3d g(0.0, 0.0, -options_.elasticity.gravity);
  // Sum of the distal forces and of their moments about the mount origin, accumulated from the tip; the moment
  // about joint i's origin p_i is then M - p_i x F.
  const Eigen::Vector3d payload_force = options_.elasticity.payload_mass * g;
  const Eigen::Vector3d payload_at =
      f[sk::kToolFrameIndex] * Eigen::Vector3d(options_.elasticity.payload_com[0], options_.elasticity.payload_com[1],
                                               options_.elasticity.payload_com[2]);
  Eigen::Vector3d force = payload_force;
  Eigen::Vector3d moment = payload_at.cross(payload_force);
  const Eigen::Vector3d link_force = options_.elasticity.link_mass * g;
  sk::JointVector tau;
  for (int i = sk::kNumJoints; i >= 1; --i) {
    // Link i runs from joint i to joint i + 1 (or to tool0) along x_i; its centre of mass is half way.
    const Eigen::Vector3d half_link = i < sk::kNumJoints ? Eigen::Vector3d(0.5 * true_model_.dh[i].a, 0.0, 0.0)
                                                         : Eigen::Vector3d(0.5 * true_model_.tool.translation());
    const Eigen::Vector3d com = f[i] * half_link;
    force += link_force;
    moment += com.cross(link_force);
    const Eigen::Vector3d p = f[i].translation();
    tau[i - 1] = f[i].linear().col(2).dot(moment - p.cross(force));
  }
  return tau;
}

const PlantState& ArmPlant::update(const MotorVector& motor_angles, double dt) {
  if (!std::isfinite(dt) || dt < 0.0) throw std::invalid_argument("ArmPlant::update: dt must be finite and >= 0");
  for (double m : motor_angles)
    if (!std::isfinite(m)) throw std::invalid_argument("ArmPlant::update: motor angles must be finite");
  sk::CableVector cable;
  for (int i = 0; i < sk::kNumCables; ++i) cable[i] = motor_angles[i];
  sk::CableInverseInfo info;
  const sk::JointVector seed = started_ ? state_.cable_joints : sk::JointVector::Zero();
  const sk::JointVector qc = drive_.motorAnglesToJoints(cable, seed, &info);
  const double feed = motor_angles[kFeedMotorIndex] * options_.feed_metres_per_motor_rev / kTwoPi;

  sk::JointVector q = qc;
  if (options_.backlash.enabled) {
    // Play operator: the output moves only once the input has crossed the dead band from its side.
    const double half = 0.5 * options_.backlash.dead_band;
    if (!started_) backlash_out_ = qc;
    for (int j = 0; j < sk::kNumJoints; ++j) {
      if (qc[j] - backlash_out_[j] > half) backlash_out_[j] = qc[j] - half;
      else if (qc[j] - backlash_out_[j] < -half) backlash_out_[j] = qc[j] + half;
    }
    q = backlash_out_;
  }
  q += zero_offsets_;

  sk::JointVector sag = sk::JointVector::Zero();
  if (options_.elasticity.enabled) {
    const Eigen::LDLT<Eigen::Matrix<double, sk::kNumJoints, sk::kNumJoints>> stiffness(jointStiffness(qc));
    for (int it = 0; it < options_.elasticity.iterations; ++it)
      sag = stiffness.solve(gravityTorque(sk::makeDof(feed, q + sag)));
  }

  const sk::DofVector previous = state_.dof;
  state_.dof = sk::makeDof(feed, q + sag);
  state_.dof_velocity = (started_ && dt > 0.0) ? sk::DofVector((state_.dof - previous) / dt) : sk::DofVector::Zero();
  state_.time += dt;
  state_.cable_joints = qc;
  state_.sag = sag;
  state_.cable_converged = info.converged;
  state_.cable_residual = info.residual_rms;
  started_ = true;
  computePoses();
  return state_;
}

MotorVector ArmPlant::motorAnglesFor(const sk::DofVector& x) const {
  const sk::CableVector cable = drive_.jointsToMotorAngles(sk::jointsOf(x));
  MotorVector m{};
  for (int i = 0; i < sk::kNumCables; ++i) m[i] = cable[i];
  m[kFeedMotorIndex] = x[sk::kFeedIndex] * kTwoPi / options_.feed_metres_per_motor_rev;
  return m;
}

void ArmPlant::computePoses() {
  sk::linkFrames(true_model_, state_.dof, &state_.frames);
  state_.tool0 = state_.frames[sk::kToolFrameIndex];
  state_.probe = state_.tool0 * true_model_.end_effector.probe;
  state_.camera_link = state_.tool0 * true_model_.end_effector.camera;
  sk::Pose optical = sk::Pose::Identity();
  optical.linear() = sk::rpyToRotation(-kHalfPi, 0.0, -kHalfPi);  // REP-103 body -> optical, as in the URDF
  state_.camera_optical = state_.camera_link * optical;
}

}  // namespace plant
}  // namespace snake_sim
