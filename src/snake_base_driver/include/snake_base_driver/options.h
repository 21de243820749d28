/**
 * @file options.h
 * @brief Typed, validated options of the base driver: config/base_driver.yaml (CAN, motors, limits, watchdog,
 *        odometry) and the base geometry of config/base.yaml (the file the URDF generator reads too), loaded
 *        through snake_common's strict reader.
 */
#pragma once

#include <snake_common/options.h>

#include <string>

namespace snake_base_driver {

using snake_common::OptionsError;
using snake_common::OptionsErrorKind;

/** @brief One wheel drive (RMD-L on the base's bus). */
struct WheelMotorOptions {
  int id = 1;             ///< RMD motor id (1..32)
  bool mirrored = false;  ///< a positive motor speed drives this wheel backwards (left motor mounted mirrored)
};

/** @brief Everything the driver core needs; SI units (rad, m, s). */
struct BaseDriverOptions {
  // CAN cycle.
  std::string bus_uri = "sim:///tmp/snake_base_can.sock";
  double cycle_rate = 100.0;            ///< Hz
  double bitrate = 1e6;                 ///< bit/s, for the bus-load estimate
  int realtime_priority = 30;           ///< SCHED_FIFO priority of the control thread (0 = normal scheduling)
  double reply_timeout_fraction = 0.8;  ///< of the cycle period, counted from sending the requests
  double retry_fraction = 0.45;         ///< of the cycle period, counted from sending the requests
  int max_missed_cycles = 3;            ///< consecutive cycles without a reply -> fault
  double max_temperature = 70.0;        ///< degC -> fault
  double warn_temperature = 60.0;       ///< degC -> WARN
  // Motors.
  WheelMotorOptions left{1, true};
  WheelMotorOptions right{2, false};
  double gear_ratio = 10.0;                                          ///< motor revolutions per wheel revolution
  double max_motor_speed = 7200.0 * 3.14159265358979323846 / 180.0;  ///< rad/s, motor shaft
  // Geometry (config/base.yaml).
  double wheel_radius = 0.085;      ///< m
  double wheel_separation = 0.420;  ///< m, between the wheel contact centres
  std::string left_joint = "left_wheel_joint";
  std::string right_joint = "right_wheel_joint";
  std::string base_frame = "base_link";
  std::string odom_frame = "odom";
  // Limits.
  double max_linear_velocity = 1.0;       ///< m/s (config/base.yaml base.limits)
  double max_angular_velocity = 1.0;      ///< rad/s (config/base.yaml base.limits)
  double max_linear_acceleration = 1.0;   ///< m/s^2
  double max_angular_acceleration = 1.5;  ///< rad/s^2
  // Watchdog.
  double cmd_timeout = 0.5;  ///< s without a valid velocity command -> ramp to zero
  // Odometry uncertainty.
  double wheel_travel_std = 0.002;     ///< m per sqrt(m): std of one wheel's travel error grows with sqrt(distance)
  double linear_velocity_std = 0.01;   ///< m/s, twist covariance floor
  double angular_velocity_std = 0.02;  ///< rad/s, twist covariance floor

  /**
   * @brief Checks ranges and consistency.
   * @throws OptionsError (kOutOfRange, no file) naming the key path of the YAML key the value comes from
   *         ("base_driver.cmd_timeout_s", "base.wheels.radius")
   */
  void validate() const;
  /** @brief Largest wheel (not motor) speed, rad/s. */
  double maxWheelSpeed() const { return max_motor_speed / gear_ratio; }
};

/**
 * @brief Loads the `base_driver:` map of @p driver_yaml and the `base:` map of @p base_yaml, and validates them.
 *        Every key of `base_driver:` is required and read; of `base:` the driver reads the frame, the wheels and the
 *        limits and leaves the body dimensions to the URDF generator; any other key is refused in both.
 * @throws OptionsError naming the file and the key path (a validate() error names the file its key comes from)
 */
BaseDriverOptions loadBaseDriverOptions(const std::string& driver_yaml, const std::string& base_yaml);

}  // namespace snake_base_driver
