#include <snake_sim/can/emulator_options.h>

#include <snake_can/rmd.h>
#include <snake_common/options.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace snake_sim {
namespace can {
namespace {

using snake_common::OptionsReader;
using snake_common::require;

constexpr double kDeg = M_PI / 180.0;
const std::string kRoot = "sim_motors";

// Every key of sim_motors.yaml is optional: an absent one keeps the value @p out has (the struct's default, or the
// common motor's for an override).
template <class T>
void optional(const OptionsReader& r, const char* key, T& out) {
  out = r.get<T>(key, out);
}

// Lists through getList(), so a bad item is named by its index.
void optional(const OptionsReader& r, const char* key, std::vector<int>& out) {
  if (r.has(key)) out = r.getList<int>(key);
  r.ignore(key);
}

void optionalScaled(const OptionsReader& r, const char* key, double& out, double scale) {
  if (r.has(key)) out = r.get<double>(key) * scale;
  r.ignore(key);
}

void readMotor(const OptionsReader& r, MotorParams& p) {
  optionalScaled(r, "max_speed_deg_s", p.max_speed, kDeg);
  optionalScaled(r, "acceleration_deg_s2", p.acceleration, kDeg);
  optional(r, "max_current_a", p.max_current);
  optional(r, "load_current_a", p.load_current);
  optionalScaled(r, "viscous_current_a_per_deg_s", p.viscous_current, 1.0 / kDeg);
  optionalScaled(r, "inertia_current_a_per_deg_s2", p.inertia_current, 1.0 / kDeg);
  optionalScaled(r, "stall_gain_a_per_deg", p.stall_gain, 1.0 / kDeg);
  optional(r, "winding_resistance_ohm", p.winding_resistance);
  optional(r, "thermal_resistance_c_per_w", p.thermal_resistance);
  optional(r, "thermal_time_constant_s", p.thermal_time_constant);
  optional(r, "ambient_temperature_c", p.ambient_temperature);
  optional(r, "over_temperature_c", p.over_temperature);
  optional(r, "supply_voltage_v", p.supply_voltage);
  optional(r, "low_voltage_v", p.low_voltage);
  optionalScaled(r, "initial_angle_deg", p.initial_angle, kDeg);
  optional(r, "encoder_offset", p.encoder_offset);
  p.validate(r.path());
}

void checkIds(const std::vector<int>& ids, const std::string& key, const std::vector<int>& known) {
  for (int id : ids) {
    require(std::find(known.begin(), known.end(), id) != known.end(), key,
            "motor " + std::to_string(id) + " is not in motor_ids");
  }
}

EmulatorOptions readDocument(const OptionsReader& root) {
  const OptionsReader top = root.map(kRoot);
  EmulatorOptions o;
  optional(top, "bus_uri", o.bus_uri);
  optional(top, "motor_ids", o.motor_ids);
  optional(top, "brake_controller", o.brake_controller);
  if (top.has("reply_latency_s")) {
    const std::vector<double> latency = top.getList<double>("reply_latency_s", 2);
    o.reply_latency_min = latency[0];
    o.reply_latency_max = latency[1];
  }
  top.ignore("reply_latency_s");
  optional(top, "seed", o.seed);
  if (top.has("motor")) readMotor(top.map("motor"), o.motor);
  top.ignore("motor");
  if (top.has("overrides")) {
    for (const OptionsReader& m : top.mapList("overrides")) {
      const int id = m.get<int>("id");
      if (std::find(o.motor_ids.begin(), o.motor_ids.end(), id) == o.motor_ids.end())
        m.fail("id", "motor " + std::to_string(id) + " is not in motor_ids");
      if (o.overrides.count(id)) m.fail("id", "motor " + std::to_string(id) + " is overridden twice");
      MotorParams p = o.motor;
      readMotor(m, p);
      o.overrides[id] = p;
    }
  }
  top.ignore("overrides");
  if (top.has("brakes")) {
    const OptionsReader b = top.map("brakes");
    optional(b, "engage_time_s", o.brakes.engage_time);
    optional(b, "release_time_s", o.brakes.release_time);
  }
  top.ignore("brakes");
  if (top.has("faults")) {
    const OptionsReader f = top.map("faults");
    optional(f, "frame_loss_rate", o.faults.frame_loss_rate);
    optional(f, "silent_motors", o.faults.silent_motors);
    optional(f, "over_temperature_motors", o.faults.over_temperature_motors);
    optional(f, "encoder_error_motors", o.faults.encoder_error_motors);
    optional(f, "bus_off_at_s", o.faults.bus_off_at);
    optional(f, "bus_off_duration_s", o.faults.bus_off_duration);
  }
  top.ignore("faults");
  root.finish();
  o.validate();
  return o;
}

EmulatorOptions readAndValidate(const OptionsReader& root) {
  try {
    return readDocument(root);
  } catch (const snake_common::OptionsError& e) {
    if (!e.file().empty()) throw;
    throw e.withFile(root.file());
  }
}

}  // namespace

EmulatorOptions::EmulatorOptions() {
  for (int id = 1; id <= 25; ++id) motor_ids.push_back(id);
}

const MotorParams& EmulatorOptions::paramsFor(int id) const {
  auto it = overrides.find(id);
  return it == overrides.end() ? motor : it->second;
}

void EmulatorOptions::validate() const {
  require(!bus_uri.empty(), kRoot + ".bus_uri", "empty");
  require(!motor_ids.empty() || brake_controller, kRoot + ".motor_ids",
          "empty and no brake controller: nothing to emulate");
  std::set<int> unique;
  for (int id : motor_ids) {
    require(id >= snake_can::rmd::kMinMotorId && id <= snake_can::rmd::kMaxMotorId, kRoot + ".motor_ids",
            std::to_string(id) + " outside 1..32");
    require(unique.insert(id).second, kRoot + ".motor_ids", std::to_string(id) + " twice");
  }
  require(reply_latency_min >= 0 && reply_latency_max >= reply_latency_min && reply_latency_max < 0.1,
          kRoot + ".reply_latency_s", "need 0 <= min <= max < 0.1 s");
  motor.validate(kRoot + ".motor");
  for (const auto& [id, p] : overrides) {
    require(unique.count(id) > 0, kRoot + ".overrides", "motor " + std::to_string(id) + " is not in motor_ids");
    p.validate(kRoot + ".overrides(id " + std::to_string(id) + ")");
  }
  brakes.validate(kRoot + ".brakes");
  require(faults.frame_loss_rate >= 0 && faults.frame_loss_rate <= 1, kRoot + ".faults.frame_loss_rate",
          "must be in [0, 1]");
  checkIds(faults.silent_motors, kRoot + ".faults.silent_motors", motor_ids);
  checkIds(faults.over_temperature_motors, kRoot + ".faults.over_temperature_motors", motor_ids);
  checkIds(faults.encoder_error_motors, kRoot + ".faults.encoder_error_motors", motor_ids);
  require(!(faults.bus_off_at >= 0) || faults.bus_off_duration > 0, kRoot + ".faults.bus_off_duration_s",
          "must be > 0");
}

EmulatorOptions parseEmulatorOptions(const std::string& yaml_text, const std::string& origin) {
  return readAndValidate(OptionsReader::fromString(yaml_text, origin));
}

EmulatorOptions loadEmulatorOptions(const std::string& path) { return readAndValidate(OptionsReader::fromFile(path)); }

}  // namespace can
}  // namespace snake_sim
