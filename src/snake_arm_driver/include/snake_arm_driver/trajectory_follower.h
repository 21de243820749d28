/**
 * @file trajectory_follower.h
 * @brief Following one checked trajectory: where the arm should be at time t, and whether it still keeps to the
 *        path and reaches the goal within the tolerances.
 */
#pragma once

#include <snake_arm_driver/trajectory.h>

#include <string>
#include <vector>

namespace snake_arm_driver {

/** @brief Outcome of a trajectory (FollowJointTrajectory result codes). */
enum class TrajectoryOutcome {
  kRunning,
  kSucceeded,
  kInvalidGoal,
  kInvalidJoints,
  kPathTolerance,
  kGoalTolerance,
  kAborted,
  kPreempted
};

/** @brief Tolerances of a trajectory goal, per DOF; <= 0 means the driver's default. */
struct Tolerances {
  DofVector path = DofVector::Zero();
  DofVector goal = DofVector::Zero();
  double goal_time = -1.0;  ///< s after the last point; < 0 means the default
};

/** @brief One trajectory being followed (tolerances resolved: every one > 0, goal_time >= 0). */
class TrajectoryFollower {
 public:
  /** @brief Where the arm should be at one instant, and the verdict. */
  struct Step {
    DofVector desired = DofVector::Zero();
    DofVector velocity = DofVector::Zero();
    TrajectoryOutcome outcome = TrajectoryOutcome::kRunning;
    std::string message;  ///< why it ended (empty while running)
  };

  TrajectoryFollower() = default;
  /**
   * @param trajectory a built trajectory
   * @param tolerances resolved tolerances
   * @param dof_names names of the DOFs (for the messages), in DofVector order
   */
  TrajectoryFollower(Trajectory trajectory, const Tolerances& tolerances, std::vector<std::string> dof_names)
      : trajectory_(std::move(trajectory)), tolerances_(tolerances), names_(std::move(dof_names)) {}

  /**
   * @brief The step at @p t s from the start with the arm at @p actual: the named DOFs must stay within the path
   *        tolerance until the end; then succeeded once all are within the goal tolerance, or kGoalTolerance after
   *        goal_time more.
   */
  Step step(double t, const DofVector& actual) const;

 private:
  Trajectory trajectory_;
  Tolerances tolerances_;
  std::vector<std::string> names_;
};

}  // namespace snake_arm_driver
