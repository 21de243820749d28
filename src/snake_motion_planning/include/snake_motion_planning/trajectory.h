/**
 * @file trajectory.h
 * @brief Time parameterisation of a path of configurations (feed + 16 joints) into a joint trajectory that keeps the
 *        joint position limits, the joint speed cap of arm.yaml and the motor speed limit of every cable motor
 *        through the cable map (coupled cables: a joint's motion moves every downstream motor) and of the feed motor
 *        (issue 13, item 5).
 *
 * The trajectory is piecewise cubic Hermite between the waypoints, the interpolation snake_arm_driver uses for a
 * FollowJointTrajectory goal with velocities: slopes are zero at both ends and where a coordinate turns, the smaller
 * neighbouring secant inside (monotone: no overshoot, so waypoints within the limits keep the path within them).
 * Each piece's duration starts from the largest motor / joint / feed speed its secant needs; the pieces are then
 * stretched until the Hermite velocity sampled inside every piece keeps the limits.
 */
#ifndef SNAKE_MOTION_PLANNING_TRAJECTORY_H
#define SNAKE_MOTION_PLANNING_TRAJECTORY_H

#include <string>
#include <vector>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/cable_drive.h"

namespace snake_motion_planning {

/// @brief Parameters of the time parameterisation.
struct TimingOptions {
  double speed_scale = 1.0;                  ///< fraction of every speed limit used, (0, 1]
  double motor_speed_fraction = 0.85;        ///< of the motor limit, (0, 1] (the driver refuses above 0.9)
  double feed_metres_per_motor_rev = 0.020;  ///< feed travel per feed-motor revolution (arm_driver.yaml), > 0
  bool use_joint_velocity_cap = true;        ///< also keep arm.yaml's max_joint_velocity per joint
  int samples_per_piece = 8;                 ///< velocity samples inside every piece for the check, >= 1
  int max_iterations = 30;                   ///< stretching passes, >= 1
  double min_piece_duration = 1e-3;          ///< s, shortest piece, > 0

  /// @brief Throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

/// @brief A time-parameterised joint trajectory in DofVector order (feed, snake_joint_1..16).
struct JointTrajectory {
  std::vector<std::string> joint_names;                 ///< ArmModel::jointNames()
  std::vector<double> times;                            ///< s from the start, strictly increasing, times[0] = 0
  std::vector<snake_kinematics::DofVector> positions;   ///< one per time
  std::vector<snake_kinematics::DofVector> velocities;  ///< one per time

  /// @brief Duration, s.
  double duration() const { return times.empty() ? 0.0 : times.back(); }
  /**
   * @brief Cubic Hermite sample at @p t (clamped to the duration).
   * @param t s  @param[out] velocity if not null
   */
  snake_kinematics::DofVector sample(double t, snake_kinematics::DofVector* velocity = nullptr) const;
};

/// @brief Largest use of every limit over a trajectory (1 = at the limit).
struct TrajectoryLimits {
  double motor_speed_ratio = 0.0;   ///< max |motor speed| / (speed_scale * fraction * limit), cable and feed motors
  double joint_speed_ratio = 0.0;   ///< max |joint speed| / (speed_scale * max_joint_velocity)
  double position_violation = 0.0;  ///< largest excursion beyond a position limit (rad or m); 0 when inside
  int samples = 0;                  ///< samples checked
  int worst_motor = -1;             ///< 0..23 cable motors, 24 the feed motor
  double worst_time = 0.0;          ///< s, where the motor ratio peaked
};

/**
 * @brief Motor speeds (rad/s; 24 cable motors then the feed motor) of configuration @p q moving at @p qdot:
 *        the cable map's dL/dq times the motor angle per metre of each segment, and the feed motor.
 */
Eigen::Matrix<double, snake_kinematics::kNumCables + 1, 1> motorSpeeds(const snake_kinematics::CableDrive& drive,
                                                                       const snake_kinematics::DofVector& q,
                                                                       const snake_kinematics::DofVector& qdot,
                                                                       double feed_metres_per_motor_rev);

/**
 * @brief Time-parameterises @p path (at least one configuration; repeated neighbours are dropped).
 * @throws std::invalid_argument for invalid options, a non-finite configuration or one outside the limits
 */
JointTrajectory parameterize(const snake_kinematics::ArmModel& model,
                             const std::vector<snake_kinematics::DofVector>& path,
                             const TimingOptions& options = TimingOptions());

/**
 * @brief Checks a trajectory on every waypoint and @p samples_per_piece samples inside each piece.
 * @param options speed_scale, motor_speed_fraction, feed_metres_per_motor_rev, use_joint_velocity_cap are used
 */
TrajectoryLimits checkTrajectory(const snake_kinematics::ArmModel& model, const JointTrajectory& trajectory,
                                 const TimingOptions& options, int samples_per_piece);

}  // namespace snake_motion_planning

#endif  // SNAKE_MOTION_PLANNING_TRAJECTORY_H
