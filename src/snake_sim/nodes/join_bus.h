/**
 * @file join_bus.h
 * @brief Start-up shared by the plant nodes: host the motor emulators on a bus that may not exist yet.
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

}  // namespace plant
}  // namespace snake_sim
