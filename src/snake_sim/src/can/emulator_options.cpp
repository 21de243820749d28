#include <snake_sim/can/emulator_options.h>

#include <snake_can/rmd.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace snake_sim {
namespace can {
namespace {

constexpr double kDeg = M_PI / 180.0;

/** Reads the keys of one YAML map, failing on any key not read (a typo must not pass silently). */
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string where) : node_(node), where_(std::move(where)) {
    if (node_ && !node_.IsMap()) throw std::invalid_argument(where_ + ": must be a map");
  }
  template <class T>
  void get(const char* key, T& out, double scale = 1.0) {
    seen_.insert(key);
    if (!node_ || !node_[key]) return;
    try {
      if constexpr (std::is_floating_point_v<T>) {
        out = static_cast<T>(node_[key].as<double>() * scale);
      } else {
        out = node_[key].as<T>();
      }
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument(where_ + key + ": " + e.what());
    }
  }
  YAML::Node child(const char* key) {
    seen_.insert(key);
    return node_ ? node_[key] : YAML::Node();
  }
  void finish() const {
    if (!node_) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!seen_.count(k)) throw std::invalid_argument(where_ + k + ": unknown key");
    }
  }

 private:
  YAML::Node node_;
  std::string where_;
  std::set<std::string> seen_;
};

void readMotor(MapReader& r, MotorParams& p) {
  r.get("max_speed_deg_s", p.max_speed, kDeg);
  r.get("acceleration_deg_s2", p.acceleration, kDeg);
  r.get("max_current_a", p.max_current);
  r.get("load_current_a", p.load_current);
  r.get("viscous_current_a_per_deg_s", p.viscous_current, 1.0 / kDeg);
  r.get("inertia_current_a_per_deg_s2", p.inertia_current, 1.0 / kDeg);
  r.get("stall_gain_a_per_deg", p.stall_gain, 1.0 / kDeg);
  r.get("winding_resistance_ohm", p.winding_resistance);
  r.get("thermal_resistance_c_per_w", p.thermal_resistance);
  r.get("thermal_time_constant_s", p.thermal_time_constant);
  r.get("ambient_temperature_c", p.ambient_temperature);
  r.get("over_temperature_c", p.over_temperature);
  r.get("supply_voltage_v", p.supply_voltage);
  r.get("low_voltage_v", p.low_voltage);
  r.get("initial_angle_deg", p.initial_angle, kDeg);
  r.get("encoder_offset", p.encoder_offset);
}

void checkIds(const std::vector<int>& ids, const std::string& key, const std::vector<int>& known) {
  for (int id : ids) {
    if (std::find(known.begin(), known.end(), id) == known.end())
      throw std::invalid_argument(key + ": motor " + std::to_string(id) + " is not in motor_ids");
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
  if (bus_uri.empty()) throw std::invalid_argument("bus_uri: empty");
  if (motor_ids.empty() && !brake_controller)
    throw std::invalid_argument("motor_ids: empty and no brake controller: nothing to emulate");
  std::set<int> unique;
  for (int id : motor_ids) {
    if (id < snake_can::rmd::kMinMotorId || id > snake_can::rmd::kMaxMotorId)
      throw std::invalid_argument("motor_ids: " + std::to_string(id) + " outside 1..32");
    if (!unique.insert(id).second) throw std::invalid_argument("motor_ids: " + std::to_string(id) + " twice");
  }
  if (!(reply_latency_min >= 0 && reply_latency_max >= reply_latency_min && reply_latency_max < 0.1))
    throw std::invalid_argument("reply_latency_s: need 0 <= min <= max < 0.1 s");
  motor.validate("motor.");
  for (const auto& [id, p] : overrides) {
    if (!unique.count(id)) throw std::invalid_argument("overrides: motor " + std::to_string(id) + " is not in motor_ids");
    p.validate("overrides[" + std::to_string(id) + "].");
  }
  brakes.validate();
  if (!(faults.frame_loss_rate >= 0 && faults.frame_loss_rate <= 1))
    throw std::invalid_argument("faults.frame_loss_rate: must be in [0, 1]");
  checkIds(faults.silent_motors, "faults.silent_motors", motor_ids);
  checkIds(faults.over_temperature_motors, "faults.over_temperature_motors", motor_ids);
  checkIds(faults.encoder_error_motors, "faults.encoder_error_motors", motor_ids);
  if (faults.bus_off_at >= 0 && !(faults.bus_off_duration > 0))
    throw std::invalid_argument("faults.bus_off_duration_s: must be > 0");
}

EmulatorOptions parseEmulatorOptions(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(origin + ": " + e.what());
  }
  EmulatorOptions o;
  try {
    if (!root || !root["sim_motors"]) throw std::invalid_argument("sim_motors: missing root key");
    MapReader top(root["sim_motors"], "sim_motors.");
    top.get("bus_uri", o.bus_uri);
    top.get("motor_ids", o.motor_ids);
    top.get("brake_controller", o.brake_controller);
    std::vector<double> latency{o.reply_latency_min, o.reply_latency_max};
    top.get("reply_latency_s", latency);
    if (latency.size() != 2) throw std::invalid_argument("sim_motors.reply_latency_s: expected [min, max]");
    o.reply_latency_min = latency[0];
    o.reply_latency_max = latency[1];
    top.get("seed", o.seed);
    {
      MapReader m(top.child("motor"), "sim_motors.motor.");
      readMotor(m, o.motor);
      m.finish();
    }
    const YAML::Node overrides = top.child("overrides");
    if (overrides) {
      if (!overrides.IsSequence()) throw std::invalid_argument("sim_motors.overrides: must be a list");
      for (size_t i = 0; i < overrides.size(); ++i) {
        const std::string where = "sim_motors.overrides[" + std::to_string(i) + "].";
        MapReader m(overrides[i], where);
        int id = 0;
        m.get("id", id);
        if (id == 0) throw std::invalid_argument(where + "id: missing");
        MotorParams p = o.motor;
        readMotor(m, p);
        m.finish();
        o.overrides[id] = p;
      }
    }
    {
      MapReader b(top.child("brakes"), "sim_motors.brakes.");
      b.get("engage_time_s", o.brakes.engage_time);
      b.get("release_time_s", o.brakes.release_time);
      b.finish();
    }
    {
      MapReader f(top.child("faults"), "sim_motors.faults.");
      f.get("frame_loss_rate", o.faults.frame_loss_rate);
      f.get("silent_motors", o.faults.silent_motors);
      f.get("over_temperature_motors", o.faults.over_temperature_motors);
      f.get("encoder_error_motors", o.faults.encoder_error_motors);
      f.get("bus_off_at_s", o.faults.bus_off_at);
      f.get("bus_off_duration_s", o.faults.bus_off_duration);
      f.finish();
    }
    top.finish();
    o.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(origin + ": " + e.what());
  }
  return o;
}

EmulatorOptions loadEmulatorOptions(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read emulator options '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseEmulatorOptions(ss.str(), path);
}

}  // namespace can
}  // namespace snake_sim
