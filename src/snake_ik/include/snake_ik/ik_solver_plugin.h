/**
 * @file ik_solver_plugin.h
 * @brief pluginlib base class of the snake-arm IK solvers, with the request and the typed reply they share.
 *
 * Plugins (ik_plugins.xml): "snake_ik/pseudo_inverse", "snake_ik/ftl", "snake_ik/hybrid".  Load them with
 *   pluginlib::ClassLoader<snake_ik::IkSolverPlugin> loader("snake_ik", "snake_ik::IkSolverPlugin");
 *   auto solver = loader.createUniqueInstance("snake_ik/hybrid");
 *   solver->initialize(arm_yaml_path, ros::NodeHandle("~solver"));
 *
 * Frames and units: targets are tool0 poses in arm_mount (snake_kinematics::forwardKinematics()); configurations
 * are snake_kinematics::DofVector (feed in m first, then snake_joint_1..16 in rad).  Conversions from the ROS
 * messages (SolveIk.srv) are in conversions.h.
 *
 * Contracts of solve():
 *  - pseudo_inverse: any tool0 pose; solves from the seed.
 *  - hybrid: any tool0 pose; joints 1..m stay on the spine (request.spine, or the seed's own shape when null:
 *    snake_kinematics::spineFromConfiguration()), the part sliding along it as one virtual joint.
 *  - ftl: the target must be a pose the tip reaches by advancing (or retracting) along the spine: the plugin finds
 *    the spine point closest to the target position, feeds the whole arm along the spine (Algorithm 3) until the
 *    tip is there, and reports SUCCESS only if the reached pose is within both tolerances.  A target farther from
 *    the spine than position_tolerance, beyond the feed travel or the spine's ends, or whose orientation advancing
 *    does not give, is UNREACHABLE.
 *  - Every reply's solution lies within the joint and feed limits; its errors are measured by forward kinematics.
 */
#ifndef SNAKE_IK_IK_SOLVER_PLUGIN_H
#define SNAKE_IK_IK_SOLVER_PLUGIN_H

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include <ros/node_handle.h>
#include <snake_msgs/IkStatus.h>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/bspline.h"

namespace snake_ik {

/// @brief One IK query (the solver-independent part of snake_msgs/SolveIk, already in arm_mount).
struct IkRequest {
  snake_kinematics::Pose target = snake_kinematics::Pose::Identity();      ///< tool0 pose in arm_mount
  snake_kinematics::DofVector seed = snake_kinematics::DofVector::Zero();  ///< start configuration (within limits)
  double position_tolerance = 0.0;                                         ///< m; 0 = default 0.05 mm
  double orientation_tolerance = 0.0;                                      ///< rad; 0 = default 0.05 deg
  double timeout = 0.0;  ///< s; 0 = no limit besides the iteration budget
  /// Spine in arm_mount for ftl / hybrid; null = the seed's own shape.  Ignored by pseudo_inverse.
  std::shared_ptr<const snake_kinematics::CubicBSpline> spine;
  /// hybrid: joints 1..k kept on the spine for this request and never released (even, 2 ... 14); 0 = the plugin's
  /// spine_joints and release floor.  Ignored by the others.
  int spine_joints = 0;
};

/// @brief The typed reply; status holds a snake_msgs::IkStatus value.
struct IkReply {
  uint8_t status = snake_msgs::IkStatus::INVALID_INPUT;  ///< snake_msgs::IkStatus::SUCCESS ... INVALID_INPUT
  std::string message;                                   ///< human-readable detail (empty on success)
  snake_kinematics::DofVector solution = snake_kinematics::DofVector::Zero();  ///< within the limits
  double position_error = 0.0;                                                 ///< m, |p(solution) - p(target)|
  double orientation_error = 0.0;  ///< rad, rotation angle between the reached and the target orientation
  uint32_t iterations = 0;         ///< solver iterations (FTL: feed updates)
  double solve_time = 0.0;         ///< s, wall clock
  int spine_joints = -1;           ///< hybrid: joints 1..k still on the spine (below spine_joints after a release)

  /// @brief True when status is SUCCESS.
  bool success() const { return status == snake_msgs::IkStatus::SUCCESS; }
};

/// @brief Thrown by initialize() for an unreadable arm model or an invalid parameter; key() names it.
class PluginInitError : public std::runtime_error {
 public:
  /// @param key parameter or file at fault  @param what description
  PluginInitError(const std::string& key, const std::string& what)
      : std::runtime_error("snake_ik: '" + key + "': " + what), key_(key) {}
  /// @brief The parameter (relative to the plugin's namespace) or file at fault.
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

/**
 * @brief Base class of the IK solver plugins.
 *
 * solve() is const and thread-safe after initialize().
 */
class IkSolverPlugin {
 public:
  virtual ~IkSolverPlugin() = default;

  /**
   * @brief Loads the arm model and the plugin's parameters.
   * @param arm_yaml path of the arm geometry (config/arm.yaml)
   * @param params node handle of the plugin's parameter namespace; optional parameters (defaults = thesis values):
   *        all plugins: max_iterations (int); hybrid: spine_joints (int, even), virtual_weight (double);
   *        ftl and hybrid: feed_gain (double, k_b)
   * @throws PluginInitError naming the file or parameter at fault
   */
  virtual void initialize(const std::string& arm_yaml, const ros::NodeHandle& params) = 0;

  /**
   * @brief Solves one request (see the file comment for each plugin's contract).
   * @param request the query
   * @return the typed reply; never throws for bad input (INVALID_INPUT instead)
   */
  virtual IkReply solve(const IkRequest& request) const = 0;

  /// @brief The solver's name as in SolveIk.srv: "pseudo_inverse", "ftl" or "hybrid".
  virtual std::string solverName() const = 0;

 protected:
  IkSolverPlugin() = default;
};

}  // namespace snake_ik

#endif  // SNAKE_IK_IK_SOLVER_PLUGIN_H
