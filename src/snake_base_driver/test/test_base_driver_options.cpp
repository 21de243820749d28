// The shipped config/base_driver.yaml and config/base.yaml load through the typed loader, agree with the simulated
// base (config/sim_base_plant.yaml) and with the struct's defaults; every kind of bad option fails with one typed
// OptionsError naming the file and the key path.
#include <gtest/gtest.h>
#include <snake_base_driver/options.h>
#include <snake_sim/plant/base_plant.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <optional>
#include <string>

namespace {

using snake_base_driver::BaseDriverOptions;
using snake_base_driver::loadBaseDriverOptions;
using snake_base_driver::OptionsError;
using snake_base_driver::OptionsErrorKind;

// Writes @p text to a temporary file named after @p tag and returns its path.
std::string writeTemp(const std::string& tag, const std::string& text) {
  const std::string path = "/tmp/test_base_driver_options_" + tag + "_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

// The shipped @p source with one edit, in a temporary file.
std::string edited(const std::string& source, const std::string& tag, const std::function<void(YAML::Node&)>& edit) {
  YAML::Node root = YAML::LoadFile(source);
  edit(root);
  return writeTemp(tag, YAML::Dump(root));
}
std::string editedDriver(const std::function<void(YAML::Node&)>& edit) {
  return edited(SNAKE_BASE_DRIVER_YAML, "driver", edit);
}
std::string editedBase(const std::function<void(YAML::Node&)>& edit) { return edited(SNAKE_BASE_YAML, "base", edit); }

// The OptionsError a load throws, if any.
std::optional<OptionsError> loadError(const std::string& driver_yaml, const std::string& base_yaml = SNAKE_BASE_YAML) {
  try {
    loadBaseDriverOptions(driver_yaml, base_yaml);
  } catch (const OptionsError& e) {
    return e;
  }
  return std::nullopt;
}

// One bad file: the error's kind, file and key path, and what() carries both names.
void expectError(const std::optional<OptionsError>& e, OptionsErrorKind kind, const std::string& file,
                 const std::string& key_path) {
  ASSERT_TRUE(e.has_value()) << "no error for " << key_path;
  EXPECT_EQ(e->kind(), kind) << e->what();
  EXPECT_EQ(e->file(), file) << e->what();
  EXPECT_EQ(e->keyPath(), key_path) << e->what();
  EXPECT_NE(std::string(e->what()).find(file), std::string::npos) << e->what();
  EXPECT_NE(std::string(e->what()).find(key_path), std::string::npos) << e->what();
}

TEST(BaseDriverOptions, ShippedFilesLoad) {
  const auto o = loadBaseDriverOptions(SNAKE_BASE_DRIVER_YAML, SNAKE_BASE_YAML);
  EXPECT_DOUBLE_EQ(o.cycle_rate, 100.0);
  EXPECT_DOUBLE_EQ(o.cmd_timeout, 0.5);
  EXPECT_EQ(o.base_frame, "base_link");
  EXPECT_EQ(o.odom_frame, "odom");
  EXPECT_EQ(o.left_joint, "left_wheel_joint");
  EXPECT_EQ(o.right_joint, "right_wheel_joint");
  EXPECT_DOUBLE_EQ(o.max_linear_velocity, 1.0);  // SPEC section 2
  EXPECT_DOUBLE_EQ(o.max_angular_velocity, 1.0);
  EXPECT_NEAR(o.max_motor_speed, 7200.0 * M_PI / 180.0, 1e-9);
}

// The kinematics test and the core's documentation take the struct's defaults for the shipped values.
TEST(BaseDriverOptions, DefaultsAreTheShippedValues) {
  const auto f = loadBaseDriverOptions(SNAKE_BASE_DRIVER_YAML, SNAKE_BASE_YAML);
  const BaseDriverOptions d;
  EXPECT_EQ(f.bus_uri, d.bus_uri);
  EXPECT_EQ(f.cycle_rate, d.cycle_rate);
  EXPECT_EQ(f.bitrate, d.bitrate);
  EXPECT_EQ(f.realtime_priority, d.realtime_priority);
  EXPECT_EQ(f.reply_timeout_fraction, d.reply_timeout_fraction);
  EXPECT_EQ(f.retry_fraction, d.retry_fraction);
  EXPECT_EQ(f.max_missed_cycles, d.max_missed_cycles);
  EXPECT_EQ(f.max_temperature, d.max_temperature);
  EXPECT_EQ(f.warn_temperature, d.warn_temperature);
  EXPECT_EQ(f.left.id, d.left.id);
  EXPECT_EQ(f.left.mirrored, d.left.mirrored);
  EXPECT_EQ(f.right.id, d.right.id);
  EXPECT_EQ(f.right.mirrored, d.right.mirrored);
  EXPECT_EQ(f.gear_ratio, d.gear_ratio);
  EXPECT_NEAR(f.max_motor_speed, d.max_motor_speed, 1e-12);
  EXPECT_EQ(f.wheel_radius, d.wheel_radius);
  EXPECT_EQ(f.wheel_separation, d.wheel_separation);
  EXPECT_EQ(f.left_joint, d.left_joint);
  EXPECT_EQ(f.right_joint, d.right_joint);
  EXPECT_EQ(f.base_frame, d.base_frame);
  EXPECT_EQ(f.odom_frame, d.odom_frame);
  EXPECT_EQ(f.max_linear_velocity, d.max_linear_velocity);
  EXPECT_EQ(f.max_angular_velocity, d.max_angular_velocity);
  EXPECT_EQ(f.max_linear_acceleration, d.max_linear_acceleration);
  EXPECT_EQ(f.max_angular_acceleration, d.max_angular_acceleration);
  EXPECT_EQ(f.cmd_timeout, d.cmd_timeout);
  EXPECT_EQ(f.wheel_travel_std, d.wheel_travel_std);
  EXPECT_EQ(f.linear_velocity_std, d.linear_velocity_std);
  EXPECT_EQ(f.angular_velocity_std, d.angular_velocity_std);
}

TEST(BaseDriverOptions, AgreesWithTheSimulatedBase) {
  const auto o = loadBaseDriverOptions(SNAKE_BASE_DRIVER_YAML, SNAKE_BASE_YAML);
  const auto p = snake_sim::plant::loadBasePlantOptions(SNAKE_SIM_BASE_PLANT_YAML);
  EXPECT_DOUBLE_EQ(o.wheel_radius, p.wheel_radius);
  EXPECT_DOUBLE_EQ(o.wheel_separation, p.wheel_separation);
  EXPECT_DOUBLE_EQ(o.gear_ratio, p.gear_ratio);
  EXPECT_EQ(o.left.id, p.left_motor_id);
  EXPECT_EQ(o.right.id, p.right_motor_id);
  EXPECT_TRUE(o.left.mirrored);  // base_plant.h: the left drive is mounted mirrored
  EXPECT_FALSE(o.right.mirrored);
  EXPECT_LE(o.max_motor_speed, p.motor_max_speed + 1e-9);
  // The driver's acceleration at either wheel rim stays within what the motors can do.
  const double rim = p.motor_acceleration / p.gear_ratio * p.wheel_radius;
  EXPECT_LE(o.max_linear_acceleration + 0.5 * o.wheel_separation * o.max_angular_acceleration, rim);
}

TEST(BaseDriverOptions, UnreadableFilesAreNamed) {
  expectError(loadError("/nonexistent/base_driver.yaml"), OptionsErrorKind::kFile, "/nonexistent/base_driver.yaml", "");
  expectError(loadError(SNAKE_BASE_DRIVER_YAML, "/nonexistent/base.yaml"), OptionsErrorKind::kFile,
              "/nonexistent/base.yaml", "");
  const std::string broken = writeTemp("broken", "base_driver: {cycle_rate_hz: [100\n");
  expectError(loadError(broken), OptionsErrorKind::kFile, broken, "");
}

TEST(BaseDriverOptions, MissingKeysAreNamed) {
  const std::string no_root = writeTemp("noroot", "arm_driver: {}\n");
  expectError(loadError(no_root), OptionsErrorKind::kMissing, no_root, "base_driver");
  const std::string d = editedDriver([](YAML::Node& r) { r["base_driver"].remove("cmd_timeout_s"); });
  expectError(loadError(d), OptionsErrorKind::kMissing, d, "base_driver.cmd_timeout_s");
  const std::string m = editedDriver([](YAML::Node& r) { r["base_driver"]["motors"].remove("right"); });
  expectError(loadError(m), OptionsErrorKind::kMissing, m, "base_driver.motors.right");
  const std::string b = editedBase([](YAML::Node& r) { r["base"]["wheels"].remove("left_joint"); });
  expectError(loadError(SNAKE_BASE_DRIVER_YAML, b), OptionsErrorKind::kMissing, b, "base.wheels.left_joint");
}

TEST(BaseDriverOptions, WrongTypesAreNamed) {
  const std::string d = editedDriver([](YAML::Node& r) { r["base_driver"]["motors"]["gear_ratio"] = "ten"; });
  expectError(loadError(d), OptionsErrorKind::kWrongType, d, "base_driver.motors.gear_ratio");
  const std::string id = editedDriver([](YAML::Node& r) { r["base_driver"]["motors"]["left"]["id"] = 1.5; });
  expectError(loadError(id), OptionsErrorKind::kWrongType, id, "base_driver.motors.left.id");
  const std::string map = editedDriver([](YAML::Node& r) { r["base_driver"]["limits"] = 3.0; });
  expectError(loadError(map), OptionsErrorKind::kWrongType, map, "base_driver.limits");
  const std::string b = editedBase([](YAML::Node& r) { r["base"]["wheels"]["radius"] = "big"; });
  expectError(loadError(SNAKE_BASE_DRIVER_YAML, b), OptionsErrorKind::kWrongType, b, "base.wheels.radius");
}

TEST(BaseDriverOptions, UnknownKeysAreNamed) {
  const std::string d = editedDriver([](YAML::Node& r) { r["base_driver"]["limits"]["max_jerk"] = 3.0; });
  expectError(loadError(d), OptionsErrorKind::kUnknownKey, d, "base_driver.limits.max_jerk");
  const std::string top = editedDriver([](YAML::Node& r) { r["base_driver"]["max_misssed_cycles"] = 3; });
  expectError(loadError(top), OptionsErrorKind::kUnknownKey, top, "base_driver.max_misssed_cycles");
  // base.yaml: a key neither the driver nor the URDF generator takes.
  const std::string b = editedBase([](YAML::Node& r) { r["base"]["wheels"]["radious"] = 0.085; });
  expectError(loadError(SNAKE_BASE_DRIVER_YAML, b), OptionsErrorKind::kUnknownKey, b, "base.wheels.radious");
}

TEST(BaseDriverOptions, OutOfRangeValuesAreNamedWithTheirFile) {
  const std::pair<std::function<void(YAML::Node&)>, std::string> driver_cases[] = {
      {[](YAML::Node& r) { r["base_driver"]["cmd_timeout_s"] = -1.0; }, "base_driver.cmd_timeout_s"},
      {[](YAML::Node& r) { r["base_driver"]["cmd_timeout_s"] = std::nan(""); }, "base_driver.cmd_timeout_s"},
      {[](YAML::Node& r) { r["base_driver"]["cycle_rate_hz"] = 5000.0; }, "base_driver.cycle_rate_hz"},
      {[](YAML::Node& r) { r["base_driver"]["motors"]["right"]["id"] = 1; }, "base_driver.motors.right.id"},
      {[](YAML::Node& r) { r["base_driver"]["motors"]["left"]["id"] = 40; }, "base_driver.motors.left.id"},
      {[](YAML::Node& r) { r["base_driver"]["limits"]["max_linear_acceleration_m_s2"] = 0.0; },
       "base_driver.limits.max_linear_acceleration_m_s2"},
      {[](YAML::Node& r) { r["base_driver"]["warn_temperature_c"] = 90.0; }, "base_driver.warn_temperature_c"},
      {[](YAML::Node& r) { r["base_driver"]["bus_uri"] = "can0"; }, "base_driver.bus_uri"},
      {[](YAML::Node& r) { r["base_driver"]["realtime_priority"] = 120; }, "base_driver.realtime_priority"},
      {[](YAML::Node& r) { r["base_driver"]["odom_frame"] = "base_link"; }, "base_driver.odom_frame"},
  };
  for (const auto& c : driver_cases) {
    const std::string d = editedDriver(c.first);
    expectError(loadError(d), OptionsErrorKind::kOutOfRange, d, c.second);
  }
  const std::pair<std::function<void(YAML::Node&)>, std::string> base_cases[] = {
      {[](YAML::Node& r) { r["base"]["wheels"]["radius"] = 0.0; }, "base.wheels.radius"},
      {[](YAML::Node& r) { r["base"]["wheels"]["right_joint"] = "left_wheel_joint"; }, "base.wheels.right_joint"},
      {[](YAML::Node& r) { r["base"]["limits"]["max_angular_velocity"] = -1.0; }, "base.limits.max_angular_velocity"},
  };
  for (const auto& c : base_cases) {
    const std::string b = editedBase(c.first);
    expectError(loadError(SNAKE_BASE_DRIVER_YAML, b), OptionsErrorKind::kOutOfRange, b, c.second);
  }
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
