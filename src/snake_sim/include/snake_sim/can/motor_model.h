/**
 * @file motor_model.h
 * @brief Physics and firmware state of one emulated RMD-L motor and of the power-off brakes; no I/O.
 *
 * Everything here advances on explicit time steps, so tests can run minutes of motor time in microseconds;
 * the MotorEmulator drives it from the wall clock.
 *
 * Firmware states (RMD-L V1.61 semantics as the emulator interprets them):
 *  - power-up: idle, output enabled, no command, zero torque (the power-off brake holds the axis);
 *  - 0xA4 / 0xA8 / 0xA2: trapezoidal position move (speed limit = min(command, max_speed), constant
 *    acceleration) or speed ramp, accepted in any state unless a protection error is latched;
 *    0xA8 moves relative to the current position; a speed limit of 0 holds the motor where it is;
 *  - 0x81 stop: decelerates and holds, keeping the command; 0x88 run resumes it (or holds if none);
 *  - 0x80 off: output off, command cleared; the motor coasts to rest;
 *  - protection (over-temperature, encoder fault): output off, motion commands ignored, the error bit latched
 *    until 0x9B succeeds, which it does only once the condition is gone (as the real firmware).
 * Current: load + inertia * acceleration + viscous * speed while the output drives, clamped to max_current;
 * against an engaged brake the motor cannot move and the position loop saturates: stall_gain * error.
 * Temperature: first-order thermal model dT/dt = (T_ambient + R_th * R * iq^2 - T) / tau.
 */
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace snake_sim {
namespace can {

/** @brief Parameters of one motor (SI units: rad, rad/s, A, degC, ohm, s). */
struct MotorParams {
  double max_speed = 12.566;              ///< rad/s (720 dps): firmware speed cap
  double acceleration = 34.9;             ///< rad/s^2 (2000 dps^2): profile acceleration
  double max_current = 20.0;              ///< A: current limit (the codec range is +/-33 A)
  double load_current = 0.3;              ///< A: holding current against the cable tension (brake released)
  double viscous_current = 0.02;          ///< A per rad/s
  double inertia_current = 0.005;         ///< A per rad/s^2
  double stall_gain = 60.0;               ///< A per rad of position error while blocked by the brake
  double winding_resistance = 0.6;        ///< ohm
  double thermal_resistance = 2.0;        ///< degC per W, winding to ambient
  double thermal_time_constant = 300.0;   ///< s
  double ambient_temperature = 25.0;      ///< degC
  double over_temperature = 80.0;         ///< degC: protection threshold
  double supply_voltage = 24.0;           ///< V
  double low_voltage = 18.0;              ///< V: low-voltage protection threshold
  double initial_angle = 0.0;             ///< rad: multi-turn angle at power-up
  uint16_t encoder_offset = 0;            ///< encoder zero stored in ROM (0..16383)
  /**
   * @brief Throws snake_common::OptionsError (kOutOfRange, no file) naming the bad field by its sim_motors.yaml key.
   * @param path dotted path of the map the parameters come from, e.g. "sim_motors.motor" ("...max_current_a")
   */
  void validate(const std::string& path) const;
};

/** @brief What the firmware is doing. */
enum class MotorMode { kIdle, kPosition, kSpeed, kStopped, kOff };

/** @brief One motor. */
class MotorModel {
 public:
  explicit MotorModel(const MotorParams& params);

  /**
   * @brief Advances the physics by @p dt seconds (internally in steps of at most 0.5 ms).
   * @param brake_holding the power-off brake is engaged: the shaft cannot turn
   */
  void advance(double dt, bool brake_holding);

  /** @brief 0xA4; false (ignored) while a protection error is latched. */
  bool commandPosition(double target_rad, double max_speed_rad_s);
  /** @brief 0xA8: target = current position + @p delta_rad. */
  bool commandIncrement(double delta_rad, double max_speed_rad_s);
  /** @brief 0xA2. */
  bool commandSpeed(double speed_rad_s);
  /** @brief 0x81. */
  void stop();
  /** @brief 0x88. */
  void run();
  /** @brief 0x80. */
  void off();
  /** @brief 0x9B: clears latched errors whose condition is gone; returns the error state after clearing. */
  uint8_t clearErrors();
  /** @brief 0x19: stores the current encoder reading as zero (takes effect at powerCycle()); returns it. */
  uint16_t writeZeroToRom();
  /** @brief Power cycle: firmware restarts idle, the multi-turn angle restarts from the single-turn encoder. */
  void powerCycle();

  /** @brief Multi-turn angle relative to the power-up zero (rad), as 0x92 reports it. */
  double angle() const;
  /** @brief The true shaft angle (rad), unaffected by encoder faults (ground truth for the world simulation). */
  double trueAngle() const { return position_; }
  double speed() const { return speed_; }          ///< rad/s
  double current() const { return current_; }      ///< A
  double temperature() const;                      ///< degC
  double voltage() const { return params_.supply_voltage; }  ///< V
  uint16_t encoder() const;                        ///< 0..16383, as 0x9C reports it
  uint8_t errorState() const;                      ///< rmd::ErrorBits
  MotorMode mode() const { return mode_; }
  double target() const { return target_ - zero_; }  ///< rad, multi-turn position target (kPosition / kStopped)

  /** @brief Fault injection: temperature reads at least over_temperature + 5 degC while on. */
  void setOverTemperatureFault(bool on);
  /** @brief Fault injection: the encoder reading freezes and the encoder error bit is set while on. */
  void setEncoderFault(bool on);
  /** @brief Fault injection: the supply voltage (V), e.g. below low_voltage. */
  void setSupplyVoltage(double v) { params_.supply_voltage = v; }
  /** @brief External load (e.g. from the world simulation): the holding current (A). */
  void setLoadCurrent(double a) { params_.load_current = a; }
  const MotorParams& params() const { return params_; }

 private:
  void step(double dt, bool brake_holding);
  void protect();
  uint16_t rawEncoder() const;

  MotorParams params_;
  MotorMode mode_ = MotorMode::kIdle;
  MotorMode resume_mode_ = MotorMode::kIdle;  // what 0x88 resumes after 0x81
  double position_;                            // true shaft angle, rad
  double zero_ = 0.0;                          // multi-turn zero, rad
  double speed_ = 0.0;
  double current_ = 0.0;
  double temperature_;
  double target_ = 0.0;
  double speed_limit_ = 0.0;
  double speed_command_ = 0.0;
  double resume_target_ = 0.0;
  double resume_speed_ = 0.0;
  uint16_t rom_offset_;
  uint16_t offset_;
  bool over_temperature_fault_ = false;
  bool encoder_fault_ = false;
  std::optional<double> frozen_angle_;
  uint16_t frozen_encoder_ = 0;
  uint8_t latched_ = 0;
};

/** @brief Engage/release timing of the brakes. */
struct BrakeParams {
  double engage_time = 0.02;   ///< s from command to holding
  double release_time = 0.03;  ///< s from command to free
  /** @brief As MotorParams::validate(). @param path dotted path of the map, e.g. "sim_motors.brakes" */
  void validate(const std::string& path = "sim_motors.brakes") const;
};

/** @brief The 25 power-off brakes of the brake controller (all engaged at power-up). */
class BrakeBank {
 public:
  explicit BrakeBank(const BrakeParams& params);
  /** @brief Commands brake @p index (0..24) at time @p now (s). */
  void command(int index, bool engage, double now);
  /** @brief True if brake @p index holds at time @p now. */
  bool holding(int index, double now) const;
  /** @brief The next time after @p now at which some brake changes state (nullopt if none pending). */
  std::optional<double> nextChange(double now) const;
  /** @brief Mask of holding brakes at @p now (bit i = brake i). */
  uint32_t holdingMask(double now) const;
  /** @brief True if any brake is between command and completion at @p now. */
  bool inTransition(double now) const;
  /** @brief Fault injection: supply lost, every brake drops in at once and stays in (true), or restored. */
  void setSupplyFault(bool on, double now);
  bool supplyFault() const { return supply_fault_; }

 private:
  struct Brake {
    bool target = true;
    bool was_holding = true;
    double change_at = 0.0;
  };
  BrakeParams params_;
  Brake brakes_[25];
  bool supply_fault_ = false;
};

}  // namespace can
}  // namespace snake_sim
