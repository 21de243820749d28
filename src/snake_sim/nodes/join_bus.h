/**
 * @file join_bus.h
 * @brief Start-up shared by the plant nodes: host the motor emulators on a bus that may not exist yet, and run
 *        their loop under SCHED_FIFO (`~realtime_priority`) so that CPU load does not make a live motor look dead.
 */
#pragma once

#include <ros/ros.h>
#include <snake_can/can_error.h>
#include <snake_sim/can/motor_emulator.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace snake_sim {
namespace plant {

/**
 * @brief Builds the emulators, retrying while the bus server is not there yet (it may start after the node).
 * @param options validated emulator options
 * @param node node name for the log lines
 * @return the emulators, or nullptr when ROS shut down first
 * @throws std::exception for any failure other than a missing bus (the caller reports it and exits)
 */
inline std::unique_ptr<can::MotorEmulator> joinBus(const can::EmulatorOptions& options, const std::string& node) {
  while (ros::ok()) {
    try {
      return std::make_unique<can::MotorEmulator>(options);
    } catch (const snake_can::CanError& e) {
      ROS_WARN_THROTTLE(5.0, "%s: waiting for the bus %s: %s", node.c_str(), options.bus_uri.c_str(), e.what());
      ros::WallDuration(0.2).sleep();
    }
  }
  return nullptr;
}

/**
 * @brief Reads `~realtime_priority`: the SCHED_FIFO priority of the emulators' thread, 0 = normal scheduling.
 * @throws std::invalid_argument naming the parameter when it is not an integer in 0..99
 */
inline int realtimePriorityParam(const ros::NodeHandle& pnh) {
  int priority = 0;
  if (pnh.hasParam("realtime_priority") && !pnh.getParam("realtime_priority", priority))
    throw std::invalid_argument("~realtime_priority must be an integer in [0, 99] (0 = normal scheduling)");
  if (priority < 0 || priority > 99)
    throw std::invalid_argument("~realtime_priority must be in [0, 99] (0 = normal scheduling), not " +
                                std::to_string(priority));
  return priority;
}

/**
 * @brief Starts the emulators' loop in its own thread at @p realtime_priority (SCHED_FIFO; the node's other
 *        threads, with the plant maths and ROS, keep normal scheduling). Where the system refuses it the loop runs
 *        with normal scheduling and a warning says why that matters.
 * @return true when the loop runs under SCHED_FIFO
 */
inline bool startEmulators(can::MotorEmulator& motors, int realtime_priority, const std::string& node) {
  if (motors.start(realtime_priority)) {
    if (realtime_priority > 0)
      ROS_INFO("%s: motor emulators under SCHED_FIFO priority %d", node.c_str(), realtime_priority);
    return realtime_priority > 0;
  }
  ROS_WARN(
      "%s: SCHED_FIFO priority %d not permitted (needs CAP_SYS_NICE or an rtprio limit), the motor emulators "
      "run with normal scheduling: under CPU load their replies can come late enough for the driver to fault "
      "a live motor as not answering (see '%s: motor emulators' on /diagnostics)",
      node.c_str(), realtime_priority, node.c_str());
  return false;
}

}  // namespace plant
}  // namespace snake_sim
