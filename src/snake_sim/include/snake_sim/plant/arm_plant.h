/**
 * @file arm_plant.h
 * @brief The simulated snake arm: true joint angles and true tip poses from the true motor shaft angles.
 *
 * The plant is the physical arm behind the emulated motors (SPEC sections 4 and 6).  From the 24 true cable-motor
 * angles it finds the joint angles the NOMINAL cable map gives (snake_kinematics::CableDrive), then adds the error
 * sources a real cable arm has, each switchable in PlantOptions:
 *  1. backlash: a play operator of width dead_band per joint (the joint stops dead_band / 2 short of the cable
 *     position, on the side it came from, and lags behind every reversal);
 *  2. joint zero offsets (seeded, fixed for the plant's life);
 *  3. cable elasticity: dq = (J^T diag(k) J)^-1 tau, tau the gravity torque of the links and the payload distal
 *     to each joint, evaluated on the deflected pose (fixed-point iteration);
 *  4. link length errors: the poses are FK of a PERTURBED copy of the arm model (a_(i-1) and the tool length).
 * The feed is the feed motor angle times metres_per_motor_rev / 2 pi.  With every source off the true tool pose is
 * exactly the nominal FK of the nominal cable inverse.
 *
 * Motor vector layout: index 3 * segment + cable (= motor id - 1) for the 24 cable motors, index 24 the feed motor
 * (id 25).  All poses are in arm_mount.  Not thread-safe; one instance per simulated arm.
 */
#pragma once

#include <snake_kinematics/arm_model.h>
#include <snake_kinematics/cable_drive.h>
#include <snake_kinematics/kinematics.h>
#include <snake_sim/plant/plant_options.h>

#include <array>

namespace snake_sim {
namespace plant {

/// Number of motors the plant reads: 24 cable motors and the feed motor.
constexpr int kNumMotors = snake_kinematics::kNumCables + 1;
/// Index of the feed motor (id 25) in a MotorVector.
constexpr int kFeedMotorIndex = snake_kinematics::kNumCables;
/// True motor shaft angles, rad; index = motor id - 1.
using MotorVector = std::array<double, kNumMotors>;

/** @brief The true state of the arm after one update(). */
struct PlantState {
  double time = 0.0;                   ///< s, sum of the dt given to update()
  snake_kinematics::DofVector dof;     ///< true feed (m, index 0) and joints (rad, 1..16)
  snake_kinematics::DofVector dof_velocity;  ///< finite difference over the last dt (0 when dt = 0)
  snake_kinematics::JointVector cable_joints;  ///< joints of the nominal cable inverse (before the errors)
  snake_kinematics::JointVector sag;           ///< rad, elastic deflection included in dof
  snake_kinematics::LinkFrames frames;         ///< true snake_link_0..16 and tool0 in arm_mount
  snake_kinematics::Pose tool0;                ///< true tool0 in arm_mount
  snake_kinematics::Pose probe;                ///< true probe frame in arm_mount
  snake_kinematics::Pose camera_link;          ///< true camera_link in arm_mount
  snake_kinematics::Pose camera_optical;       ///< true camera_depth_optical_frame in arm_mount
  bool cable_converged = true;                 ///< the cable inverse converged
  double cable_residual = 0.0;                 ///< m, RMS cable-length residual of the inverse
};

/** @brief The arm plant. */
class ArmPlant {
 public:
  /**
   * @brief Draws the seeded errors and builds the perturbed model.
   * @param model the nominal arm (config/arm.yaml)
   * @param options validated here (snake_common::OptionsError)
   */
  ArmPlant(const snake_kinematics::ArmModel& model, const PlantOptions& options);

  /**
   * @brief Advances the plant to new true motor angles.
   * @param motor_angles true shaft angles, rad (index = id - 1)
   * @param dt s since the previous update (>= 0; used for the velocities and the time stamp)
   * @return the new state (also state())
   * @throws std::invalid_argument for a non-finite angle or a negative / non-finite dt
   */
  const PlantState& update(const MotorVector& motor_angles, double dt);

  /** @brief The state of the last update() (the straight arm at feed 0 before the first). */
  const PlantState& state() const { return state_; }

  /**
   * @brief Motor angles that put the NOMINAL arm at @p x (nominal cable map, nominal feed ratio), as the arm
   *        driver commands them.
   */
  MotorVector motorAnglesFor(const snake_kinematics::DofVector& x) const;

  /** @brief The drawn joint zero offsets, rad (zero when disabled). */
  const snake_kinematics::JointVector& zeroOffsets() const { return zero_offsets_; }
  /** @brief The model whose FK gives the true poses (link length errors applied). */
  const snake_kinematics::ArmModel& trueModel() const { return true_model_; }
  /** @brief The nominal model. */
  const snake_kinematics::ArmModel& nominalModel() const { return nominal_; }
  /** @brief The options in use. */
  const PlantOptions& options() const { return options_; }

  /**
   * @brief Joint stiffness matrix K = J^T diag(k) J at cable joints @p q, N m / rad (16 x 16).
   */
  Eigen::Matrix<double, snake_kinematics::kNumJoints, snake_kinematics::kNumJoints> jointStiffness(
      const snake_kinematics::JointVector& q) const;

  /**
   * @brief Gravity torque about every joint axis of the links and payload distal to it, N m, at pose @p x of the
   *        true model.
   */
  snake_kinematics::JointVector gravityTorque(const snake_kinematics::DofVector& x) const;

 private:
  void computePoses();

  snake_kinematics::ArmModel nominal_;
  snake_kinematics::ArmModel true_model_;
  PlantOptions options_;
  snake_kinematics::CableDrive drive_;
  snake_kinematics::JointVector zero_offsets_ = snake_kinematics::JointVector::Zero();
  snake_kinematics::CableVector cable_stiffness_;  ///< N/m per cable
  snake_kinematics::JointVector backlash_out_ = snake_kinematics::JointVector::Zero();
  bool started_ = false;
  PlantState state_;
};

}  // namespace plant
}  // namespace snake_sim
