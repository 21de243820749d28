#include <snake_sim/can/motor_model.h>

#include <snake_can/rmd.h>
#include <snake_common/options.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace snake_sim {
namespace can {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kMaxStep = 0.0005;  // s: fine enough that a 1 ms move segment is resolved
constexpr double kOverTemperatureMargin = 5.0;

// The fields' names in errors are the YAML keys of sim_motors.yaml (units in the name), under the caller's path.
void require(bool ok, const std::string& path, const char* key, const char* rule) {
  snake_common::require(ok, path + "." + key, rule);
}

}  // namespace

void MotorParams::validate(const std::string& path) const {
  require(max_speed > 0, path, "max_speed_deg_s", "must be > 0");
  require(acceleration > 0, path, "acceleration_deg_s2", "must be > 0");
  require(max_current > 0 && max_current <= snake_can::rmd::kIqMaxAmps, path, "max_current_a", "must be in (0, 33] A");
  require(std::fabs(load_current) <= max_current, path, "load_current_a", "must not exceed max_current_a");
  require(viscous_current >= 0, path, "viscous_current_a_per_deg_s", "must be >= 0");
  require(inertia_current >= 0, path, "inertia_current_a_per_deg_s2", "must be >= 0");
  require(stall_gain >= 0, path, "stall_gain_a_per_deg", "must be >= 0");
  require(winding_resistance > 0, path, "winding_resistance_ohm", "must be > 0");
  require(thermal_resistance > 0, path, "thermal_resistance_c_per_w", "must be > 0");
  require(thermal_time_constant > 0, path, "thermal_time_constant_s", "must be > 0");
  require(ambient_temperature > -40 && ambient_temperature < 100, path, "ambient_temperature_c",
          "must be in (-40, 100)");
  require(over_temperature > ambient_temperature && over_temperature < 122, path, "over_temperature_c",
          "must be above ambient and below 122 degC (int8 reply)");
  require(supply_voltage > 0 && supply_voltage < 6553, path, "supply_voltage_v", "must be in (0, 6553) V");
  require(low_voltage >= 0 && low_voltage < supply_voltage, path, "low_voltage_v", "must be below supply_voltage_v");
  require(std::isfinite(initial_angle), path, "initial_angle_deg", "must be finite");
  require(encoder_offset <= snake_can::rmd::kEncoderMax, path, "encoder_offset", "must be 0..16383");
}

void BrakeParams::validate(const std::string& path) const {
  require(engage_time >= 0 && engage_time < 10, path, "engage_time_s", "must be in [0, 10) s");
  require(release_time >= 0 && release_time < 10, path, "release_time_s", "must be in [0, 10) s");
}

MotorModel::MotorModel(const MotorParams& params)
    : params_(params),
      position_(params.initial_angle),
      temperature_(params.ambient_temperature),
      rom_offset_(params.encoder_offset),
      offset_(params.encoder_offset) {}

void MotorModel::advance(double dt, bool brake_holding) {
  while (dt > 0) {
    const double h = std::min(dt, kMaxStep);
    step(h, brake_holding);
    dt -= h;
  }
  protect();
}

void MotorModel::step(double dt, bool brake_holding) {
  const double a = params_.acceleration;
  double accel = 0.0;
  const bool driving = mode_ == MotorMode::kPosition || mode_ == MotorMode::kStopped || mode_ == MotorMode::kSpeed;
  if (brake_holding) {
    // The shaft is locked; the loops push against the brake and saturate.
    speed_ = 0.0;
    if (mode_ == MotorMode::kPosition || mode_ == MotorMode::kStopped) {
      current_ = std::clamp(params_.stall_gain * (target_ - position_), -params_.max_current, params_.max_current);
    } else if (mode_ == MotorMode::kSpeed && speed_command_ != 0.0) {
      current_ = std::copysign(params_.max_current, speed_command_);
    } else {
      current_ = 0.0;
    }
  } else {
    double v_des = 0.0;
    if (mode_ == MotorMode::kPosition || mode_ == MotorMode::kStopped) {
      const double d = target_ - position_;
      const double v_max = std::min(speed_limit_, params_.max_speed);
      // Fastest speed from which the motor can still stop at the target after this step (discrete form of
      // sqrt(2 a d), so the move neither overshoots nor ends with an unphysical jump to rest).
      const double v_stop = -a * dt + std::sqrt(a * dt * a * dt + 2.0 * a * std::fabs(d));
      v_des = std::copysign(std::min(v_max, v_stop), d);
    } else if (mode_ == MotorMode::kSpeed) {
      v_des = std::clamp(speed_command_, -params_.max_speed, params_.max_speed);
    }
    // Idle and off: no torque, the axis coasts to rest (friction modelled as the same deceleration).
    const double dv = std::clamp(v_des - speed_, -a * dt, a * dt);
    const double v_new = speed_ + dv;
    double p_new = position_ + 0.5 * (speed_ + v_new) * dt;
    double v_end = v_new;
    if (mode_ == MotorMode::kPosition || mode_ == MotorMode::kStopped) {
      const double d = target_ - position_;
      // Arrived (or would cross the target): the last sliver is less than one step of acceleration from rest.
      if ((target_ - p_new) * d <= 0.0 ||
          (std::fabs(target_ - p_new) <= 0.5 * a * dt * dt && std::fabs(v_new) <= a * dt)) {
        p_new = target_;
        v_end = 0.0;
      }
    }
    accel = (v_end - speed_) / dt;
    position_ = p_new;
    speed_ = v_end;
    current_ = driving ? std::clamp(params_.load_current + params_.inertia_current * accel +
                                        params_.viscous_current * speed_,
                                    -params_.max_current, params_.max_current)
                       : 0.0;
  }
  const double power = params_.winding_resistance * current_ * current_;
  const double t_inf = params_.ambient_temperature + params_.thermal_resistance * power;
  temperature_ += (t_inf - temperature_) * (1.0 - std::exp(-dt / params_.thermal_time_constant));
}

void MotorModel::protect() {
  if (temperature() >= params_.over_temperature) latched_ |= snake_can::rmd::kErrorOverTemperature;
  if (params_.supply_voltage < params_.low_voltage) latched_ |= snake_can::rmd::kErrorLowVoltage;
  if (encoder_fault_) latched_ |= snake_can::rmd::kErrorEncoder;
  if (latched_ != 0 && mode_ != MotorMode::kOff && mode_ != MotorMode::kIdle) {
    mode_ = MotorMode::kOff;
    resume_mode_ = MotorMode::kIdle;
  }
}

bool MotorModel::commandPosition(double target_rad, double max_speed_rad_s) {
  protect();
  if (latched_ != 0) return false;
  mode_ = MotorMode::kPosition;
  target_ = target_rad + zero_;
  speed_limit_ = std::max(0.0, max_speed_rad_s);
  return true;
}

bool MotorModel::commandIncrement(double delta_rad, double max_speed_rad_s) {
  return commandPosition(position_ - zero_ + delta_rad, max_speed_rad_s);
}

bool MotorModel::commandSpeed(double speed_rad_s) {
  protect();
  if (latched_ != 0) return false;
  mode_ = MotorMode::kSpeed;
  speed_command_ = speed_rad_s;
  return true;
}

void MotorModel::stop() {
  if (mode_ == MotorMode::kPosition || mode_ == MotorMode::kSpeed) {
    resume_mode_ = mode_;
    resume_target_ = target_;
    resume_speed_ = mode_ == MotorMode::kPosition ? speed_limit_ : speed_command_;
  } else if (mode_ != MotorMode::kStopped) {
    resume_mode_ = MotorMode::kIdle;
  }
  if (latched_ != 0) return;
  mode_ = MotorMode::kStopped;
  target_ = position_ + speed_ * std::fabs(speed_) / (2.0 * params_.acceleration);
  speed_limit_ = params_.max_speed;
}

void MotorModel::run() {
  if (latched_ != 0) return;
  if (mode_ == MotorMode::kStopped && resume_mode_ == MotorMode::kPosition) {
    mode_ = MotorMode::kPosition;
    target_ = resume_target_;
    speed_limit_ = resume_speed_;
  } else if (mode_ == MotorMode::kStopped && resume_mode_ == MotorMode::kSpeed) {
    mode_ = MotorMode::kSpeed;
    speed_command_ = resume_speed_;
  } else if (mode_ == MotorMode::kOff || mode_ == MotorMode::kIdle) {
    mode_ = MotorMode::kStopped;  // output on, holding where it is
    resume_mode_ = MotorMode::kIdle;
    target_ = position_;
    speed_limit_ = params_.max_speed;
  }
}

void MotorModel::off() {
  mode_ = MotorMode::kOff;
  resume_mode_ = MotorMode::kIdle;
}

uint8_t MotorModel::clearErrors() {
  if (temperature() < params_.over_temperature) latched_ &= static_cast<uint8_t>(~snake_can::rmd::kErrorOverTemperature);
  if (params_.supply_voltage >= params_.low_voltage) latched_ &= static_cast<uint8_t>(~snake_can::rmd::kErrorLowVoltage);
  if (!encoder_fault_) latched_ &= static_cast<uint8_t>(~snake_can::rmd::kErrorEncoder);
  return latched_;
}

uint16_t MotorModel::rawEncoder() const {
  double turn = std::fmod(position_, kTwoPi);
  if (turn < 0) turn += kTwoPi;
  return static_cast<uint16_t>(static_cast<int>(std::floor(turn / kTwoPi * 16384.0)) & 0x3FFF);
}

uint16_t MotorModel::encoder() const {
  if (encoder_fault_) return frozen_encoder_;
  return static_cast<uint16_t>((rawEncoder() - offset_ + 16384) & 0x3FFF);
}

double MotorModel::angle() const {
  if (frozen_angle_) return *frozen_angle_;
  return position_ - zero_;
}

uint16_t MotorModel::writeZeroToRom() {
  rom_offset_ = rawEncoder();
  return rom_offset_;
}

void MotorModel::powerCycle() {
  offset_ = rom_offset_;
  mode_ = MotorMode::kIdle;
  resume_mode_ = MotorMode::kIdle;
  speed_ = 0.0;
  current_ = 0.0;
  latched_ = 0;
  zero_ = position_ - static_cast<uint16_t>((rawEncoder() - offset_ + 16384) & 0x3FFF) * kTwoPi / 16384.0;
  protect();
}

double MotorModel::temperature() const {
  return over_temperature_fault_ ? std::max(temperature_, params_.over_temperature + kOverTemperatureMargin)
                                 : temperature_;
}

uint8_t MotorModel::errorState() const { return latched_; }

void MotorModel::setOverTemperatureFault(bool on) {
  over_temperature_fault_ = on;
  protect();
}

void MotorModel::setEncoderFault(bool on) {
  if (on && !encoder_fault_) {
    frozen_angle_ = angle();
    frozen_encoder_ = encoder();
  }
  if (!on) frozen_angle_.reset();
  encoder_fault_ = on;
  protect();
}

// ---------------------------------------------------------------------------------------------------------------

BrakeBank::BrakeBank(const BrakeParams& params) : params_(params) {}

void BrakeBank::command(int index, bool engage, double now) {
  Brake& b = brakes_[index];
  if (b.target == engage) return;
  b.was_holding = holding(index, now);
  b.target = engage;
  b.change_at = now + (engage ? params_.engage_time : params_.release_time);
}

bool BrakeBank::holding(int index, double now) const {
  if (supply_fault_) return true;
  const Brake& b = brakes_[index];
  return now >= b.change_at ? b.target : b.was_holding;
}

std::optional<double> BrakeBank::nextChange(double now) const {
  std::optional<double> next;
  for (const Brake& b : brakes_) {
    if (b.change_at > now && b.target != b.was_holding && (!next || b.change_at < *next)) next = b.change_at;
  }
  return next;
}

uint32_t BrakeBank::holdingMask(double now) const {
  uint32_t m = 0;
  for (int i = 0; i < 25; ++i)
    if (holding(i, now)) m |= 1u << i;
  return m;
}

bool BrakeBank::inTransition(double now) const { return nextChange(now).has_value(); }

void BrakeBank::setSupplyFault(bool on, double now) {
  if (supply_fault_ && !on) {
    // Power back: every brake is held; released ones need their release time again.
    for (int i = 0; i < 25; ++i) {
      Brake& b = brakes_[i];
      b.was_holding = true;
      b.change_at = b.target ? now : now + params_.release_time;
    }
  }
  supply_fault_ = on;
}

}  // namespace can
}  // namespace snake_sim
