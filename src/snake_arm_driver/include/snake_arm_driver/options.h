/**
 * @file options.h
 * @brief Typed, validated options of the arm driver (config/arm_driver.yaml).
 */
#pragma once

#include <snake_common/options.h>

#include <array>
#include <string>

namespace snake_arm_driver {

constexpr int kCableMotors = 24;
constexpr int kMotors = kCableMotors + 1;  ///< the 24 cable motors and the feed motor

/** @brief A missing, malformed, out-of-range or unknown option; the message names the file and the key path. */
using OptionsError = snake_common::OptionsError;
using snake_common::expandHome;

/** @brief Everything the driver core needs besides the arm model. */
struct DriverOptions {
  std::string bus_uri = "sim:///tmp/snake_can.sock";
  double cycle_rate = 100.0;            ///< Hz
  double bitrate = 1e6;                 ///< bit/s, for the bus-load estimate
  int realtime_priority = 30;           ///< SCHED_FIFO priority of the control thread (0 = normal scheduling)
  double reply_timeout_fraction = 0.8;  ///< of the cycle period
  double retry_fraction = 0.45;         ///< of the cycle period
  int max_missed_cycles = 3;
  int status1_per_cycle = 5;
  double max_temperature = 70.0;                                   ///< degC
  double warn_temperature = 60.0;                                  ///< degC
  double command_timeout = 0.1;                                    ///< s (five periods of the >= 50 Hz stream)
  double max_motor_speed = 50.0 * 3.14159265358979323846 / 180.0;  ///< rad/s
  double brake_release_delay = 0.10;                               ///< s
  double brake_engage_lead = 0.15;                                 ///< s
  std::string home_file;                                           ///< "~" expanded; empty = do not persist
  std::array<int, kCableMotors> cable_motor_ids{};
  int feed_motor_id = 25;
  double feed_metres_per_rad = 0.02 / (2.0 * 3.14159265358979323846);
  double default_path_tolerance = 2.0 * 3.14159265358979323846 / 180.0;  ///< rad
  double default_goal_tolerance = 0.5 * 3.14159265358979323846 / 180.0;  ///< rad
  double default_goal_time_tolerance = 2.0;                              ///< s

  /** @brief Checks ranges and consistency. @throws OptionsError naming the key */
  void validate() const;
  /** @brief Motor id of motor index @p i (0..23 cable motors, 24 the feed). */
  int motorId(int i) const { return i < kCableMotors ? cable_motor_ids[i] : feed_motor_id; }
};

/**
 * @brief Loads and validates the `driver:` map of a YAML file through snake_common::OptionsReader: every key is
 *        required, and a key the driver does not know (a misspelling) is refused.
 * @throws OptionsError naming the file and the key path
 */
DriverOptions loadDriverOptions(const std::string& path);
/** @brief As loadDriverOptions() for YAML text; @p source names it in errors. */
DriverOptions parseDriverOptions(const std::string& yaml_text, const std::string& source);

/** @brief The node's own private parameters (besides ~driver_config and ~arm_config). */
struct NodeParameters {
  double motor_state_rate = 10.0;  ///< Hz of ~motor_states, in (0, 1000]
  bool auto_init = false;          ///< init at start-up, retrying for 30 s
  /// the first init takes the pose then as the zero pose (an arm known to start at it: the simulator's)
  bool home_at_init = false;
  /** @brief Checks ranges. @throws OptionsError naming the parameter ("~motor_state_rate") */
  void validate() const;
};

}  // namespace snake_arm_driver
