#include <snake_sim/plant/base_plant.h>

#include <snake_common/options.h>

#include <algorithm>
#include <cmath>

namespace snake_sim {
namespace plant {
namespace {

using snake_common::OptionsReader;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

void require(bool ok, const std::string& key, const std::string& reason) {
  snake_common::require(ok, "sim_base_plant." + key, reason);
}

bool inRange(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

BasePlantOptions readDocument(const OptionsReader& root) {
  const OptionsReader n = root.map("sim_base_plant");
  BasePlantOptions o;
  const long long seed = n.get<long long>("seed");
  if (seed < 0) n.fail("seed", "must be >= 0");
  o.seed = static_cast<uint64_t>(seed);
  o.rate = n.getFinite("rate_hz");

  const OptionsReader w = n.map("wheels");
  o.wheel_radius = w.getFinite("radius_m");
  o.wheel_separation = w.getFinite("separation_m");

  const OptionsReader m = n.map("motors");
  o.gear_ratio = m.getFinite("gear_ratio");
  o.left_motor_id = m.get<int>("left_id");
  o.right_motor_id = m.get<int>("right_id");
  o.motor_max_speed = m.getFinite("max_speed_deg_s") * kDegToRad;
  o.motor_acceleration = m.getFinite("acceleration_deg_s2") * kDegToRad;

  const OptionsReader s = n.map("slip");
  o.slip.enabled = s.get<bool>("enabled");
  o.slip.speed_std = s.getFinite("speed_std");
  o.slip.lateral_std = s.getFinite("lateral_std");
  o.slip.correlation_time = s.getFinite("correlation_time_s");

  root.finish();
  snake_common::validateIn(root, [&] { o.validate(); });
  return o;
}

double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

}  // namespace

void BasePlantOptions::validate() const {
  require(std::isfinite(rate) && rate > 0.0 && rate <= 1000.0, "rate_hz", "must be in (0, 1000]");
  // Bounds: a plausible mobile base (SPEC section 2: 660 x 500 mm footprint), not arbitrary numbers.
  require(inRange(wheel_radius, 0.01, 0.5), "wheels.radius_m", "must be in [0.01, 0.5]");
  require(inRange(wheel_separation, 0.05, 2.0), "wheels.separation_m", "must be in [0.05, 2]");
  require(inRange(gear_ratio, 0.01, 1000.0), "motors.gear_ratio", "must be in [0.01, 1000]");
  // RMD ids are 1..32 (0x141 + id - 1 up to 0x160).
  require(left_motor_id >= 1 && left_motor_id <= 32, "motors.left_id", "must be in [1, 32]");
  require(right_motor_id >= 1 && right_motor_id <= 32, "motors.right_id", "must be in [1, 32]");
  require(left_motor_id != right_motor_id, "motors.right_id", "must differ from motors.left_id");
  // The 0xA2 reply carries the speed as int16 deg/s.
  require(std::isfinite(motor_max_speed) && motor_max_speed > 0.0 && motor_max_speed <= 32767.0 * kDegToRad,
          "motors.max_speed_deg_s", "must be in (0, 32767]");
  require(std::isfinite(motor_acceleration) && motor_acceleration > 0.0 && motor_acceleration <= 1e6 * kDegToRad,
          "motors.acceleration_deg_s2", "must be in (0, 1e6]");
  require(inRange(slip.speed_std, 0.0, 0.2), "slip.speed_std", "must be in [0, 0.2]");
  require(inRange(slip.lateral_std, 0.0, 0.2), "slip.lateral_std", "must be in [0, 0.2]");
  require(inRange(slip.correlation_time, 1e-4, 100.0), "slip.correlation_time_s", "must be in [1e-4, 100]");
}

BasePlantOptions BasePlantOptions::withoutErrors() const {
  BasePlantOptions o = *this;
  o.slip.enabled = false;
  return o;
}

BasePlantOptions loadBasePlantOptions(const std::string& path) { return readDocument(OptionsReader::fromFile(path)); }

BasePlantOptions parseBasePlantOptions(const std::string& yaml_text, const std::string& source) {
  return readDocument(OptionsReader::fromString(yaml_text, source));
}

BasePlant::BasePlant(const BasePlantOptions& options) : options_(options), rng_(options.seed) {
  options_.validate();
  // Start the slip processes in their stationary distribution (no start-up transient).
  slip_left_ = unit_(rng_) * options_.slip.speed_std;
  slip_right_ = unit_(rng_) * options_.slip.speed_std;
  slip_lateral_ = unit_(rng_) * options_.slip.lateral_std;
}

double BasePlant::stepNoise(double previous, double std_dev, double dt) {
  // Exact discretisation of the Ornstein-Uhlenbeck process: stationary std stays std_dev whatever dt is.
  const double a = std::exp(-dt / options_.slip.correlation_time);
  return a * previous + std::sqrt(std::max(0.0, 1.0 - a * a)) * std_dev * unit_(rng_);
}

Pose2D BasePlant::integrate(const Pose2D& start, double v, double v_y, double omega, double dt) {
  const double th = omega * dt;
  // s = sin(th) / omega, c = (1 - cos(th)) / omega, by their series near th = 0 (no 0 / 0, no cancellation).
  double s, c;
  if (std::fabs(th) < 1e-4) {
    const double th2 = th * th;
    s = dt * (1.0 - th2 / 6.0 + th2 * th2 / 120.0);
    c = dt * th * (0.5 - th2 / 24.0 + th2 * th2 / 720.0);
  } else {
    s = std::sin(th) / omega;
    c = (1.0 - std::cos(th)) / omega;
  }
  const double dx = s * v - c * v_y;  // displacement in the start body frame
  const double dy = c * v + s * v_y;
  const double cy = std::cos(start.yaw);
  const double sy = std::sin(start.yaw);
  Pose2D p;
  p.x = start.x + cy * dx - sy * dy;
  p.y = start.y + sy * dx + cy * dy;
  p.yaw = wrapAngle(start.yaw + th);
  return p;
}

const BaseState& BasePlant::update(double left_motor_speed, double right_motor_speed, double dt) {
  if (!std::isfinite(left_motor_speed) || !std::isfinite(right_motor_speed))
    throw std::invalid_argument("BasePlant::update: non-finite motor speed");
  if (!std::isfinite(dt) || dt < 0.0) throw std::invalid_argument("BasePlant::update: dt must be finite and >= 0");
  const double wl = -left_motor_speed / options_.gear_ratio;  // mirrored mount
  const double wr = right_motor_speed / options_.gear_ratio;
  // The noise is drawn whether or not slip is enabled, so the sequence does not depend on the switch.
  if (dt > 0.0) {
    slip_left_ = stepNoise(slip_left_, options_.slip.speed_std, dt);
    slip_right_ = stepNoise(slip_right_, options_.slip.speed_std, dt);
    slip_lateral_ = stepNoise(slip_lateral_, options_.slip.lateral_std, dt);
  }
  const bool slip = options_.slip.enabled;
  const double r = options_.wheel_radius;
  const double vl = r * wl * (slip ? 1.0 + slip_left_ : 1.0);  // ground speed of the contact points
  const double vr = r * wr * (slip ? 1.0 + slip_right_ : 1.0);
  const double v = 0.5 * (vl + vr);
  const double omega = (vr - vl) / options_.wheel_separation;
  const double v_y = slip ? slip_lateral_ * std::fabs(v) : 0.0;

  state_.pose = integrate(state_.pose, v, v_y, omega, dt);
  state_.time += dt;
  state_.distance += std::hypot(v, v_y) * dt;
  state_.linear_velocity = v;
  state_.lateral_velocity = v_y;
  state_.angular_velocity = omega;
  state_.left_wheel_speed = wl;
  state_.right_wheel_speed = wr;
  state_.left_wheel_angle += wl * dt;
  state_.right_wheel_angle += wr * dt;
  return state_;
}

void BasePlant::motorSpeedsFor(double v, double omega, double* left_motor_speed, double* right_motor_speed) const {
  const double r = options_.wheel_radius;
  const double wl = (v - 0.5 * omega * options_.wheel_separation) / r;
  const double wr = (v + 0.5 * omega * options_.wheel_separation) / r;
  if (left_motor_speed) *left_motor_speed = -wl * options_.gear_ratio;
  if (right_motor_speed) *right_motor_speed = wr * options_.gear_ratio;
}

can::EmulatorOptions wheelDriveEmulatorOptions(const BasePlantOptions& plant, can::EmulatorOptions motors) {
  motors.motor_ids = {plant.left_motor_id, plant.right_motor_id};
  motors.brake_controller = false;
  motors.overrides.clear();
  motors.motor.max_speed = plant.motor_max_speed;
  motors.motor.acceleration = plant.motor_acceleration;
  motors.faults = can::FaultOptions();
  return motors;
}

}  // namespace plant
}  // namespace snake_sim
