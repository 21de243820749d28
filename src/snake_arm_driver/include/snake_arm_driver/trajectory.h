/**
 * @file trajectory.h
 * @brief Joint trajectories for the driver: validation against the arm's limits and piecewise cubic interpolation.
 *
 * Degrees of freedom in the driver's order: index 0 = feed_joint (m), 1..16 = snake_joint_1..16 (rad).
 */
#pragma once

#include <snake_kinematics/arm_model.h>

#include <string>
#include <vector>

namespace snake_arm_driver {

using snake_kinematics::DofVector;
constexpr int kDof = snake_kinematics::kNumDof;

/** @brief One waypoint as a client sends it (names order of the goal). */
struct RawPoint {
  double time_from_start = 0.0;    ///< s
  std::vector<double> positions;   ///< one per goal joint
  std::vector<double> velocities;  ///< empty, or one per goal joint
};

/** @brief Why a trajectory was refused (maps onto FollowJointTrajectory error codes). */
enum class TrajectoryError { kNone, kInvalidJoints, kInvalidGoal };

/** @brief A validated trajectory in DofVector order, starting at the arm's current position at t = 0. */
class Trajectory {
 public:
  /**
   * @brief Validates and builds a trajectory.
   *
   * Joints the goal does not name keep their start value. A first point later than t = 0 is preceded by the start
   * position at t = 0. Missing velocities are estimated so that the path cannot overshoot a waypoint (zero at both
   * ends and where the waypoints turn, monotone cubic slopes inside). The interpolated path, not only the
   * waypoints, must stay inside the limits: with given velocities a piece that swings past a limit is refused.
   * @param model joint and feed limits
   * @param names joint names of the goal (any order, a subset of the arm model's jointNames(), no repeats)
   * @param points waypoints, strictly increasing times
   * @param start the current position
   * @param[out] error kInvalidJoints / kInvalidGoal on refusal
   * @param[out] message why, naming the joint or point
   * @return true when valid
   */
  bool build(const snake_kinematics::ArmModel& model, const std::vector<std::string>& names,
             const std::vector<RawPoint>& points, const DofVector& start, TrajectoryError* error, std::string* message);

  /**
   * @brief Position and velocity at time @p t (clamped to [0, duration()]).
   * @param t s from the start  @param[out] velocity if not null
   */
  DofVector sample(double t, DofVector* velocity = nullptr) const;
  /** @brief Time of the last point, s. */
  double duration() const { return times_.empty() ? 0.0 : times_.back(); }
  /** @brief The final position. */
  const DofVector& goal() const { return positions_.back(); }
  /** @brief Which DOFs the goal named (only those are checked against tolerances). */
  const std::vector<bool>& named() const { return named_; }
  bool empty() const { return times_.empty(); }
  /** @brief Times of the points (the first is 0), s. */
  const std::vector<double>& times() const { return times_; }

 private:
  void estimateVelocities();
  /** @brief "" if every interpolated piece stays inside [lower, upper], else why not (joint, value, time). */
  std::string checkPathLimits(const DofVector& lower, const DofVector& upper,
                              const std::vector<std::string>& names) const;

  std::vector<double> times_;
  std::vector<DofVector> positions_;
  std::vector<DofVector> velocities_;
  std::vector<bool> named_;
};

}  // namespace snake_arm_driver
