#include "snake_base_driver/options.h"

#include <cmath>

namespace snake_base_driver {
namespace {

using snake_common::finiteIn;
using snake_common::OptionsReader;
using snake_common::require;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

WheelMotorOptions readMotor(const OptionsReader& m) {
  WheelMotorOptions w;
  w.id = m.get<int>("id");
  w.mirrored = m.get<bool>("mirrored");
  return w;
}

}  // namespace

void BaseDriverOptions::validate() const {
  require(bus_uri.find("://") != std::string::npos, "base_driver.bus_uri",
          "must be a URI such as sim:///path or socketcan://can0, not '" + bus_uri + "'");
  require(finiteIn(cycle_rate, 10.0, 500.0), "base_driver.cycle_rate_hz", "must be in [10, 500] Hz");
  require(finiteIn(bitrate, 10e3, 1e6), "base_driver.bitrate", "must be in [10 kbit/s, 1 Mbit/s]");
  require(realtime_priority >= 0 && realtime_priority <= 99, "base_driver.realtime_priority", "must be in [0, 99]");
  require(reply_timeout_fraction > 0.1 && reply_timeout_fraction < 0.95, "base_driver.reply_timeout_fraction",
          "must be in (0.1, 0.95)");
  require(retry_fraction > 0.0 && retry_fraction < reply_timeout_fraction, "base_driver.retry_fraction",
          "must be in (0, reply_timeout_fraction)");
  require(max_missed_cycles >= 1 && max_missed_cycles <= 100, "base_driver.max_missed_cycles", "must be in [1, 100]");
  require(finiteIn(max_temperature, 20.0, 120.0), "base_driver.max_temperature_c", "must be in [20, 120] degC");
  require(std::isfinite(warn_temperature) && warn_temperature < max_temperature, "base_driver.warn_temperature_c",
          "must be below max_temperature_c");
  require(left.id >= 1 && left.id <= 32, "base_driver.motors.left.id", "must be in [1, 32]");
  require(right.id >= 1 && right.id <= 32, "base_driver.motors.right.id", "must be in [1, 32]");
  require(left.id != right.id, "base_driver.motors.right.id", "repeats the left motor's id");
  require(finiteIn(gear_ratio, 0.1, 1000.0), "base_driver.motors.gear_ratio", "must be in [0.1, 1000]");
  require(std::isfinite(max_motor_speed) && max_motor_speed > 0.0 && max_motor_speed < 20000.0 * kDeg,
          "base_driver.motors.max_speed_deg_s", "must be in (0, 20000) deg/s");
  require(finiteIn(wheel_radius, 0.01, 1.0), "base.wheels.radius", "must be in [0.01, 1] m");
  require(finiteIn(wheel_separation, 0.05, 5.0), "base.wheels.separation", "must be in [0.05, 5] m");
  require(!left_joint.empty() && !right_joint.empty() && left_joint != right_joint, "base.wheels.right_joint",
          "must be a name other than left_joint's");
  require(!base_frame.empty(), "base.frame", "must not be empty");
  require(!odom_frame.empty() && base_frame != odom_frame, "base_driver.odom_frame",
          "must be a frame other than base.frame");
  require(std::isfinite(max_linear_velocity) && max_linear_velocity > 0.0 && max_linear_velocity <= 10.0,
          "base.limits.max_linear_velocity", "must be in (0, 10] m/s");
  require(std::isfinite(max_angular_velocity) && max_angular_velocity > 0.0 && max_angular_velocity <= 10.0,
          "base.limits.max_angular_velocity", "must be in (0, 10] rad/s");
  require(std::isfinite(max_linear_acceleration) && max_linear_acceleration > 0.0 && max_linear_acceleration <= 20.0,
          "base_driver.limits.max_linear_acceleration_m_s2", "must be in (0, 20]");
  require(std::isfinite(max_angular_acceleration) && max_angular_acceleration > 0.0 && max_angular_acceleration <= 40.0,
          "base_driver.limits.max_angular_acceleration_rad_s2", "must be in (0, 40]");
  require(finiteIn(cmd_timeout, 0.02, 10.0), "base_driver.cmd_timeout_s", "must be in [0.02, 10] s");
  require(cmd_timeout * cycle_rate >= 2.0, "base_driver.cmd_timeout_s", "must span at least two cycles");
  require(finiteIn(wheel_travel_std, 0.0, 1.0), "base_driver.odometry.wheel_travel_std_m_per_sqrt_m",
          "must be in [0, 1]");
  require(finiteIn(linear_velocity_std, 1e-6, 10.0), "base_driver.odometry.linear_velocity_std_m_s",
          "must be in [1e-6, 10]");
  require(finiteIn(angular_velocity_std, 1e-6, 10.0), "base_driver.odometry.angular_velocity_std_rad_s",
          "must be in [1e-6, 10]");
}

BaseDriverOptions loadBaseDriverOptions(const std::string& driver_yaml, const std::string& base_yaml) {
  BaseDriverOptions o;
  const OptionsReader d = OptionsReader::fromFile(driver_yaml, "base_driver");
  o.bus_uri = d.get<std::string>("bus_uri");
  o.cycle_rate = d.get<double>("cycle_rate_hz");
  o.bitrate = d.get<double>("bitrate");
  o.realtime_priority = d.get<int>("realtime_priority");
  o.reply_timeout_fraction = d.get<double>("reply_timeout_fraction");
  o.retry_fraction = d.get<double>("retry_fraction");
  o.max_missed_cycles = d.get<int>("max_missed_cycles");
  o.max_temperature = d.get<double>("max_temperature_c");
  o.warn_temperature = d.get<double>("warn_temperature_c");
  o.odom_frame = d.get<std::string>("odom_frame");
  o.cmd_timeout = d.get<double>("cmd_timeout_s");
  const OptionsReader motors = d.map("motors");
  o.gear_ratio = motors.get<double>("gear_ratio");
  o.max_motor_speed = motors.get<double>("max_speed_deg_s") * kDeg;
  o.left = readMotor(motors.map("left"));
  o.right = readMotor(motors.map("right"));
  const OptionsReader limits = d.map("limits");
  o.max_linear_acceleration = limits.get<double>("max_linear_acceleration_m_s2");
  o.max_angular_acceleration = limits.get<double>("max_angular_acceleration_rad_s2");
  const OptionsReader odom = d.map("odometry");
  o.wheel_travel_std = odom.get<double>("wheel_travel_std_m_per_sqrt_m");
  o.linear_velocity_std = odom.get<double>("linear_velocity_std_m_s");
  o.angular_velocity_std = odom.get<double>("angular_velocity_std_rad_s");
  d.finish();

  const OptionsReader b = OptionsReader::fromFile(base_yaml, "base");
  o.base_frame = b.get<std::string>("frame");
  const OptionsReader wheels = b.map("wheels");
  o.wheel_radius = wheels.get<double>("radius");
  o.wheel_separation = wheels.get<double>("separation");
  o.left_joint = wheels.get<std::string>("left_joint");
  o.right_joint = wheels.get<std::string>("right_joint");
  const OptionsReader blimits = b.map("limits");
  o.max_linear_velocity = blimits.get<double>("max_linear_velocity");
  o.max_angular_velocity = blimits.get<double>("max_angular_velocity");
  // The body, its casters, mast and lidar are the URDF generator's (scripts/generate_urdf.py); a key neither takes is
  // an error here, so a misspelling in base.yaml does not pass unnoticed.
  for (const char* key : {"length", "width", "height", "ground_clearance", "mass", "casters", "mast", "lidar"}) {
    b.ignore(key);
  }
  for (const char* key : {"width", "x"}) wheels.ignore(key);
  b.finish();

  try {
    o.validate();
  } catch (const OptionsError& e) {
    throw e.withFile(e.keyPath().rfind("base.", 0) == 0 ? base_yaml : driver_yaml);
  }
  return o;
}

}  // namespace snake_base_driver
