/**
 * @file emulator_options.h
 * @brief Typed options of the motor emulators (sim_motors), loadable from config/sim_motors.yaml.
 *
 * The YAML keys carry their unit (`_deg_s`, `_a`, `_s`, ...); angles are converted to radians on load, so the
 * struct is SI. Every key is optional (absent: the struct's default); unknown keys, wrong types and out-of-range
 * values fail with a snake_common::OptionsError naming the file and the dotted key path, e.g.
 * "sim_motors.yaml: sim_motors.motor.max_current_a: must be in (0, 33] A".
 */
#pragma once

#include <snake_sim/can/motor_model.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace snake_sim {
namespace can {

/** @brief Faults active from the start (the same ones MotorEmulator's fault API sets at run time). */
struct FaultOptions {
  double frame_loss_rate = 0.0;              ///< probability that a request, or a reply, is lost (0..1)
  std::vector<int> silent_motors;            ///< motors that never answer
  std::vector<int> over_temperature_motors;  ///< motors reading above their over-temperature threshold
  std::vector<int> encoder_error_motors;     ///< motors with a failed encoder
  double bus_off_at = -1.0;                  ///< s after start when the bus goes bus-off (< 0: never)
  double bus_off_duration = 0.1;             ///< s until the bus restarts
};

/** @brief Options of one emulator process (or in-process instance). */
struct EmulatorOptions {
  std::string bus_uri = "sim:///tmp/snake_can.sock";  ///< where to join the bus
  std::vector<int> motor_ids;                           ///< RMD ids emulated (default 1..25)
  bool brake_controller = true;                         ///< also emulate the brake controller (0x120/0x121)
  double reply_latency_min = 100e-6;                    ///< s, firmware reply latency, uniformly jittered
  double reply_latency_max = 300e-6;                    ///< s
  uint64_t seed = 1;                                    ///< random generator seed (latency jitter, frame loss)
  MotorParams motor;                                    ///< parameters of every motor ...
  std::map<int, MotorParams> overrides;                 ///< ... unless overridden for an id
  BrakeParams brakes;
  FaultOptions faults;

  EmulatorOptions();
  /** @brief The parameters of motor @p id. */
  const MotorParams& paramsFor(int id) const;
  /** @brief Throws snake_common::OptionsError (no file) naming the bad key ("sim_motors.faults.frame_loss_rate"). */
  void validate() const;
};

/**
 * @brief Loads and validates options from a YAML file (root key `sim_motors`, nothing else beside it).
 * @throws snake_common::OptionsError naming the file and the bad key (kind kFile when it cannot be read or parsed)
 */
EmulatorOptions loadEmulatorOptions(const std::string& path);
/** @brief Same, from YAML text (for tests); @p origin names it in errors. */
EmulatorOptions parseEmulatorOptions(const std::string& yaml_text, const std::string& origin = "<string>");

}  // namespace can
}  // namespace snake_sim
