/**
 * @file plant_loop.h
 * @brief The main loop shared by the plant nodes: a fixed-rate step (truth from the motor emulators), ROS
 *        callbacks, and once a second the real-time statuses on /diagnostics: "<node>: motor emulators" (how late
 *        the emulators' replies were, realtime_window.h) and "<node>: plant loop" (the step's cycle figures).
 */
#pragma once

#include <ros/ros.h>
#include <snake_common/control_loop.h>
#include <snake_sim/can/motor_emulator.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "realtime_diagnostics.h"

namespace snake_sim {
namespace plant {

/**
 * @brief Runs @p step at @p rate_hz (normal scheduling: the emulators have their own thread) until ROS shuts down
 *        or the emulators' loop fails, with ros::spinOnce() after each step and the diagnostics once a second
 *        (@p add_statuses, when given, appends the node's own statuses to them).
 * @param realtime whether the emulators' thread runs under SCHED_FIFO (startEmulators())
 * @param hardware_id the bus URI, for the statuses
 * @return the node's exit status: 0 after a shutdown, 1 when the emulators stopped
 */
inline int runPlantLoop(
    can::MotorEmulator& motors, bool realtime, double rate_hz, const std::string& hardware_id, const std::string& node,
    const std::function<void()>& step,
    const std::function<void(std::vector<diagnostic_msgs::DiagnosticStatus>*)>& add_statuses = {}) {
  snake_common::FixedRateLoop loop(rate_hz, 0);
  nodes::RealtimeDiagnostics diagnostics;
  auto next_report = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  std::uint64_t overruns = 0;
  int status = 0;
  loop.run([&] {
    const std::string failure = motors.failure();
    if (!failure.empty()) {
      ROS_FATAL("%s: the motor emulators stopped: %s", node.c_str(), failure.c_str());
      status = 1;
      return false;
    }
    step();
    ros::spinOnce();
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_report) {
      next_report = now + std::chrono::seconds(1);
      const can::RealtimeWindow w = motors.takeRealtimeWindow();
      const can::EmulatorStats s = motors.stats();
      auto emulators = nodes::realtimeStatus("motor emulators", hardware_id, w, s.realtime, can::kLateReplyThreshold,
                                             "replies sent", realtime);
      emulators.add("requests", s.requests);
      emulators.add("replies", s.replies);
      emulators.add("replies per bus write", s.records ? double(s.replies) / s.records : 0.0);
      emulators.add("batched (sim bus)", s.batched);
      emulators.add("rejected", s.rejected);
      emulators.add("lost (fault injection)", s.lost);
      emulators.add("unanswered (silent, bus-off)", s.unanswered);
      emulators.add("write errors", s.write_errors);
      const snake_common::CycleStatistics c = loop.statistics();
      loop.resetStatistics();
      overruns += c.overruns;
      diagnostic_updater::DiagnosticStatusWrapper plant;
      plant.name = nodes::statusName("plant loop");
      plant.hardware_id = hardware_id;
      if (c.overruns > 0)
        plant.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                      std::to_string(c.overruns) +
                          " cycles more than a period late in the last second: the truth "
                          "(sim/ topics and tf) comes late");
      else plant.summary(diagnostic_msgs::DiagnosticStatus::OK, "on time");
      plant.add("rate [Hz]", rate_hz);
      plant.add("cycles (window)", c.cycles);
      plant.add("overruns (window)", c.overruns);
      plant.add("overruns (since start)", overruns);
      plant.add("lateness max (window) [ms]", c.lateness.max() * 1e3);
      plant.add("lateness histogram (window)", c.lateness.toString());
      plant.add("step time max (window) [ms]", c.busy.max() * 1e3);
      std::vector<diagnostic_msgs::DiagnosticStatus> statuses{emulators, plant};
      if (add_statuses) add_statuses(&statuses);
      diagnostics.publish(statuses);
    }
    return ros::ok();
  });
  motors.stop();
  return status;
}

}  // namespace plant
}  // namespace snake_sim
