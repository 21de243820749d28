/**
 * @file arm_motion_server.h
 * @brief The arm motion server (issue 13) behind the thin node `arm_motion`: the IK service, spines, the world model
 *        from perception, tool moves and tool paths through the arm driver.  Interfaces (private namespace):
 *  - `~solve_ik` snake_msgs/SolveIk: plugins by name (default `default_solver`), target in any tf frame, tool0 or
 *    probe, seed from the latest `joint_states` when empty; INVALID_INPUT naming the field; UNREACHABLE with the
 *    distance beyond the arm's reach.
 *  - `~spine` / `~planned_spine` snake_msgs/Spine, `~markers` visualization_msgs/MarkerArray (spines: committed
 *    solid, virtual thin; planned tip path), `~occupied_cell_markers` (cube list) and `~occupied_cells` PointCloud2.
 *  - World model (OctoMap, snake_motion_planning::WorldModel) from `camera/depth/points` through tf with the arm's
 *    links filtered out: `~capture_world` (std_srvs/Trigger: inserts the next camera cloud), `~insert_cloud`
 *    (snake_msgs/InsertCloud), `~clear_world` (std_srvs/Trigger), `~save_world` / `~load_world`
 *    (snake_msgs/WorldModelFile, .bt).
 *  - `~move_tool` snake_msgs/MoveTool (free | keep_spine | insertion | retrace) and `~follow_tool_path`
 *    snake_msgs/FollowToolPath (+ `~continue_tool_path` std_srvs/Trigger), sent to the driver's
 *    FollowJointTrajectory; a preemption calls the driver's `~halt` at once.
 *  - `/diagnostics`: joint state age, world model, last motion.
 * Product node: it never reads sim/ topics.
 */
#ifndef SNAKE_IK_ARM_MOTION_SERVER_H
#define SNAKE_IK_ARM_MOTION_SERVER_H

#include <memory>
#include <string>

#include <ros/node_handle.h>

namespace snake_ik {

/// @brief The server; everything is set up by start().
class ArmMotionServer {
 public:
  /// @param nh public handle (topics, driver)  @param pnh private handle (services, actions, parameters)
  ArmMotionServer(const ros::NodeHandle& nh, const ros::NodeHandle& pnh);
  ~ArmMotionServer();
  ArmMotionServer(const ArmMotionServer&) = delete;
  ArmMotionServer& operator=(const ArmMotionServer&) = delete;

  /**
   * @brief Reads ~config (config/arm_motion.yaml), ~arm_config, ~motion_planning_config, loads the plugins and
   *        advertises everything.
   * @param[out] error why it could not start (naming the file / key)
   */
  bool start(std::string* error);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace snake_ik

#endif  // SNAKE_IK_ARM_MOTION_SERVER_H
