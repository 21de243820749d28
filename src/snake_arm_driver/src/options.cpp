#include "snake_arm_driver/options.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <set>

namespace snake_arm_driver {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

template <class T>
T get(const YAML::Node& map, const std::string& key, const std::string& where) {
  const YAML::Node n = map[key];
  if (!n) throw OptionsError(where + ": missing key '" + key + "'");
  try {
    return n.as<T>();
  } catch (const YAML::Exception& e) {
    throw OptionsError(where + ": key '" + key + "' has the wrong type: " + e.what());
  }
}

void require(bool ok, const std::string& key, const std::string& why) {
  if (!ok) throw OptionsError("driver." + key + " " + why);
}

}  // namespace

void DriverOptions::validate() const {
  require(bus_uri.find("://") != std::string::npos, "bus_uri", "must be a URI such as sim:///path or socketcan://can0");
  require(std::isfinite(cycle_rate) && cycle_rate >= 10.0 && cycle_rate <= 500.0, "cycle_rate", "must be in [10, 500] Hz");
  require(std::isfinite(bitrate) && bitrate >= 10e3 && bitrate <= 1e6, "bitrate", "must be in [10 kbit/s, 1 Mbit/s]");
  require(realtime_priority >= 0 && realtime_priority <= 99, "realtime_priority", "must be in [0, 99]");
  require(reply_timeout_fraction > 0.1 && reply_timeout_fraction < 0.95, "reply_timeout_fraction", "must be in (0.1, 0.95)");
  require(retry_fraction > 0.0 && retry_fraction < reply_timeout_fraction, "retry_fraction",
          "must be in (0, reply_timeout_fraction)");
  require(max_missed_cycles >= 1 && max_missed_cycles <= 100, "max_missed_cycles", "must be in [1, 100]");
  require(status1_per_cycle >= 1 && status1_per_cycle <= kMotors, "status1_per_cycle", "must be in [1, 25]");
  require(std::isfinite(max_temperature) && max_temperature > 20.0 && max_temperature < 120.0, "max_temperature",
          "must be in (20, 120) degC");
  require(warn_temperature < max_temperature, "warn_temperature", "must be below max_temperature");
  require(std::isfinite(command_timeout) && command_timeout > 0.0 && command_timeout <= 1.0, "command_timeout",
          "must be in (0, 1] s");
  require(std::isfinite(max_motor_speed) && max_motor_speed > 0.0 && max_motor_speed < 1000.0 * kDeg,
          "max_motor_speed_deg", "must be in (0, 1000) deg/s");
  require(brake_release_delay >= 0.0 && brake_release_delay <= 2.0, "brake_release_delay", "must be in [0, 2] s");
  require(brake_engage_lead >= 0.0 && brake_engage_lead <= 2.0, "brake_engage_lead", "must be in [0, 2] s");
  std::set<int> ids;
  for (int i = 0; i < kMotors; ++i) {
    const int id = motorId(i);
    require(id >= 1 && id <= 25, i < kCableMotors ? "cable_motor_ids" : "feed.motor_id",
            "holds " + std::to_string(id) + ": ids are 1..25 (the brake controller serves 25 motors)");
    require(ids.insert(id).second, "cable_motor_ids", "repeats motor id " + std::to_string(id));
  }
  require(std::isfinite(feed_metres_per_rad) && feed_metres_per_rad > 0.0, "feed.metres_per_motor_rev", "must be > 0");
  require(default_path_tolerance > 0.0, "trajectory.default_path_tolerance_deg", "must be > 0");
  require(default_goal_tolerance > 0.0, "trajectory.default_goal_tolerance_deg", "must be > 0");
  require(default_goal_time_tolerance >= 0.0, "trajectory.default_goal_time_tolerance", "must be >= 0");
}

std::string expandHome(const std::string& path) {
  if (path.rfind("~/", 0) == 0) {
    const char* home = std::getenv("HOME");
    return std::string(home ? home : "") + path.substr(1);
  }
  return path;
}

DriverOptions loadDriverOptions(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw OptionsError(path + ": " + e.what());
  }
  const YAML::Node d = root["driver"];
  if (!d || !d.IsMap()) throw OptionsError(path + ": missing map 'driver'");
  const std::string w = path + ": driver";
  DriverOptions o;
  o.bus_uri = get<std::string>(d, "bus_uri", w);
  o.cycle_rate = get<double>(d, "cycle_rate", w);
  o.bitrate = get<double>(d, "bitrate", w);
  o.realtime_priority = get<int>(d, "realtime_priority", w);
  o.reply_timeout_fraction = get<double>(d, "reply_timeout_fraction", w);
  o.retry_fraction = get<double>(d, "retry_fraction", w);
  o.max_missed_cycles = get<int>(d, "max_missed_cycles", w);
  o.status1_per_cycle = get<int>(d, "status1_per_cycle", w);
  o.max_temperature = get<double>(d, "max_temperature", w);
  o.warn_temperature = get<double>(d, "warn_temperature", w);
  o.command_timeout = get<double>(d, "command_timeout", w);
  o.max_motor_speed = get<double>(d, "max_motor_speed_deg", w) * kDeg;
  o.brake_release_delay = get<double>(d, "brake_release_delay", w);
  o.brake_engage_lead = get<double>(d, "brake_engage_lead", w);
  o.home_file = expandHome(get<std::string>(d, "home_file", w));
  const YAML::Node ids = d["cable_motor_ids"];
  if (!ids || !ids.IsSequence() || ids.size() != kCableMotors)
    throw OptionsError(w + ".cable_motor_ids: must list exactly 24 motor ids");
  for (int i = 0; i < kCableMotors; ++i) o.cable_motor_ids[i] = ids[i].as<int>();
  const YAML::Node feed = d["feed"];
  if (!feed || !feed.IsMap()) throw OptionsError(w + ": missing map 'feed'");
  o.feed_motor_id = get<int>(feed, "motor_id", w + ".feed");
  o.feed_metres_per_rad = get<double>(feed, "metres_per_motor_rev", w + ".feed") / (2.0 * 3.14159265358979323846);
  const YAML::Node t = d["trajectory"];
  if (!t || !t.IsMap()) throw OptionsError(w + ": missing map 'trajectory'");
  o.default_path_tolerance = get<double>(t, "default_path_tolerance_deg", w + ".trajectory") * kDeg;
  o.default_goal_tolerance = get<double>(t, "default_goal_tolerance_deg", w + ".trajectory") * kDeg;
  o.default_goal_time_tolerance = get<double>(t, "default_goal_time_tolerance", w + ".trajectory");
  try {
    o.validate();
  } catch (const OptionsError& e) {
    throw OptionsError(path + ": " + e.what());
  }
  return o;
}

}  // namespace snake_arm_driver
