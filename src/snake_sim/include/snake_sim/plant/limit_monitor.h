/**
 * @file limit_monitor.h
 * @brief Watches the TRUE arm (the plant's state) against the joint and feed limits of the nominal arm model.
 *
 * Safety is judged on the simulator's truth: whatever the driver believes, the true joints must stay inside their
 * limits through every fault, recovery and goal. The true arm differs from the commanded one by the plant's error
 * sources (zero offsets, backlash dead band, elastic sag), so a joint commanded exactly to its limit may read a
 * little past it; @p joint_tolerance is that allowance (sim_arm_plant.yaml `limit_monitor`), anything beyond it is a
 * violation. ROS-free; the sim_arm_plant node publishes what it finds (diagnostics, sim/limit_violations).
 */
#pragma once

#include <snake_kinematics/arm_model.h>
#include <snake_sim/plant/arm_plant.h>

#include <cstdint>
#include <string>
#include <vector>

namespace snake_sim {
namespace plant {

/** @brief One degree of freedom found beyond its limit plus tolerance. */
struct LimitExcursion {
  int dof = -1;         ///< DofVector index (0 = feed, i = snake_joint_i); -1 when none
  double value = 0.0;   ///< true position, rad (m for the feed)
  double limit = 0.0;   ///< the limit it passed, rad (m)
  double excess = 0.0;  ///< |value| beyond the limit, rad (m), > 0
  double time = 0.0;    ///< plant time of the state, s
};

/** @brief Counts and describes true states outside the limits. Not thread-safe (one plant loop owns it). */
class TrueLimitMonitor {
 public:
  /**
   * @param model the nominal arm model (its limits and joint names)
   * @param joint_tolerance rad (>= 0, finite) allowed past a joint limit (the plant's error sources)
   * @param feed_tolerance m (>= 0, finite) allowed past a feed limit
   * @throws std::invalid_argument for a negative or non-finite tolerance
   */
  TrueLimitMonitor(const snake_kinematics::ArmModel& model, double joint_tolerance, double feed_tolerance);

  /**
   * @brief Looks at one true state.
   * @return true when some degree of freedom is past its limit plus tolerance (counted in violations())
   */
  bool observe(const PlantState& state);

  /** @brief States observed past a limit, since construction or reset(). */
  std::uint64_t violations() const { return violations_; }
  /** @brief States observed. */
  std::uint64_t observed() const { return observed_; }
  /** @brief The first excursion (dof -1 when none). */
  const LimitExcursion& first() const { return first_; }
  /** @brief The largest excursion (dof -1 when none). */
  const LimitExcursion& worst() const { return worst_; }
  /** @brief Per degree of freedom, the largest |true position| seen, rad (m for the feed, signed by the side). */
  const snake_kinematics::DofVector& extremes() const { return extremes_; }
  /** @brief "snake_joint_16 at 0.8440 rad (48.36 deg), 0.3204 rad past its limit 0.5236 at t = 12.30 s". */
  std::string describe(const LimitExcursion& e) const;
  double jointTolerance() const { return joint_tolerance_; }
  double feedTolerance() const { return feed_tolerance_; }
  void reset();

 private:
  snake_kinematics::DofVector lower_;
  snake_kinematics::DofVector upper_;
  std::vector<std::string> names_;
  double joint_tolerance_;
  double feed_tolerance_;
  std::uint64_t violations_ = 0;
  std::uint64_t observed_ = 0;
  LimitExcursion first_;
  LimitExcursion worst_;
  snake_kinematics::DofVector extremes_ = snake_kinematics::DofVector::Zero();
};

}  // namespace plant
}  // namespace snake_sim
