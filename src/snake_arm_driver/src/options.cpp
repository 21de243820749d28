#include "snake_arm_driver/options.h"

#include <cmath>
#include <set>

namespace snake_arm_driver {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
using snake_common::OptionsReader;
using snake_common::require;

// The file is the driver's own: `driver:` is its one top-level key, and OptionsReader::finish() refuses any key
// nobody read, at the top and in every map below.
DriverOptions readDriver(const OptionsReader& root) {
  const OptionsReader d = root.map("driver");
  DriverOptions o;
  o.bus_uri = d.get<std::string>("bus_uri");
  o.cycle_rate = d.getFinite("cycle_rate");
  o.bitrate = d.getFinite("bitrate");
  o.realtime_priority = d.get<int>("realtime_priority");
  o.reply_timeout_fraction = d.getFinite("reply_timeout_fraction");
  o.retry_fraction = d.getFinite("retry_fraction");
  o.max_missed_cycles = d.get<int>("max_missed_cycles");
  o.status1_per_cycle = d.get<int>("status1_per_cycle");
  o.max_temperature = d.getFinite("max_temperature");
  o.warn_temperature = d.getFinite("warn_temperature");
  o.command_timeout = d.getFinite("command_timeout");
  o.max_motor_speed = d.getFinite("max_motor_speed_deg") * kDeg;
  o.brake_release_delay = d.getFinite("brake_release_delay");
  o.brake_engage_lead = d.getFinite("brake_engage_lead");
  o.home_file = expandHome(d.get<std::string>("home_file"));
  const std::vector<int> ids = d.getList<int>("cable_motor_ids", kCableMotors);
  for (int i = 0; i < kCableMotors; ++i) o.cable_motor_ids[i] = ids[i];
  const OptionsReader feed = d.map("feed");
  o.feed_motor_id = feed.get<int>("motor_id");
  o.feed_metres_per_rad = feed.getFinite("metres_per_motor_rev") / (2.0 * 3.14159265358979323846);
  const OptionsReader t = d.map("trajectory");
  o.default_path_tolerance = t.getFinite("default_path_tolerance_deg") * kDeg;
  o.default_goal_tolerance = t.getFinite("default_goal_tolerance_deg") * kDeg;
  o.default_goal_time_tolerance = t.getFinite("default_goal_time_tolerance");
  root.finish();
  try {
    o.validate();
  } catch (const OptionsError& e) {
    throw e.withFile(root.file());
  }
  return o;
}

}  // namespace

void DriverOptions::validate() const {
  require(bus_uri.find("://") != std::string::npos, "driver.bus_uri",
          "must be a URI such as sim:///path or socketcan://can0");
  require(std::isfinite(cycle_rate) && cycle_rate >= 10.0 && cycle_rate <= 500.0, "driver.cycle_rate",
          "must be in [10, 500] Hz");
  require(std::isfinite(bitrate) && bitrate >= 10e3 && bitrate <= 1e6, "driver.bitrate",
          "must be in [10 kbit/s, 1 Mbit/s]");
  require(realtime_priority >= 0 && realtime_priority <= 99, "driver.realtime_priority", "must be in [0, 99]");
  require(reply_timeout_fraction > 0.1 && reply_timeout_fraction < 0.95, "driver.reply_timeout_fraction",
          "must be in (0.1, 0.95)");
  require(retry_fraction > 0.0 && retry_fraction < reply_timeout_fraction, "driver.retry_fraction",
          "must be in (0, reply_timeout_fraction)");
  require(max_missed_cycles >= 1 && max_missed_cycles <= 100, "driver.max_missed_cycles", "must be in [1, 100]");
  require(status1_per_cycle >= 1 && status1_per_cycle <= kMotors, "driver.status1_per_cycle", "must be in [1, 25]");
  require(std::isfinite(max_temperature) && max_temperature > 20.0 && max_temperature < 120.0, "driver.max_temperature",
          "must be in (20, 120) degC");
  require(warn_temperature < max_temperature, "driver.warn_temperature", "must be below max_temperature");
  require(std::isfinite(command_timeout) && command_timeout > 0.0 && command_timeout <= 1.0, "driver.command_timeout",
          "must be in (0, 1] s");
  require(std::isfinite(max_motor_speed) && max_motor_speed > 0.0 && max_motor_speed < 1000.0 * kDeg,
          "driver.max_motor_speed_deg", "must be in (0, 1000) deg/s");
  require(brake_release_delay >= 0.0 && brake_release_delay <= 2.0, "driver.brake_release_delay",
          "must be in [0, 2] s");
  require(brake_engage_lead >= 0.0 && brake_engage_lead <= 2.0, "driver.brake_engage_lead", "must be in [0, 2] s");
  std::set<int> ids;
  for (int i = 0; i < kMotors; ++i) {
    const int id = motorId(i);
    require(id >= 1 && id <= 25, i < kCableMotors ? "driver.cable_motor_ids" : "driver.feed.motor_id",
            "holds " + std::to_string(id) + ": ids are 1..25 (the brake controller serves 25 motors)");
    require(ids.insert(id).second, "driver.cable_motor_ids", "repeats motor id " + std::to_string(id));
  }
  require(std::isfinite(feed_metres_per_rad) && feed_metres_per_rad > 0.0, "driver.feed.metres_per_motor_rev",
          "must be > 0");
  require(default_path_tolerance > 0.0, "driver.trajectory.default_path_tolerance_deg", "must be > 0");
  require(default_goal_tolerance > 0.0, "driver.trajectory.default_goal_tolerance_deg", "must be > 0");
  require(default_goal_time_tolerance >= 0.0, "driver.trajectory.default_goal_time_tolerance", "must be >= 0");
}

DriverOptions loadDriverOptions(const std::string& path) { return readDriver(OptionsReader::fromFile(path)); }

DriverOptions parseDriverOptions(const std::string& yaml_text, const std::string& source) {
  return readDriver(OptionsReader::fromString(yaml_text, source));
}

void NodeParameters::validate() const {
  require(std::isfinite(motor_state_rate) && motor_state_rate > 0.0 && motor_state_rate <= 1000.0, "~motor_state_rate",
          "must be in (0, 1000] Hz");
}

}  // namespace snake_arm_driver
