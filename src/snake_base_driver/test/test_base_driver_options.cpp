// The shipped config/base_driver.yaml and config/base.yaml load, agree with the simulated base
// (config/sim_base_plant.yaml), and bad files fail with a message naming the key.
#include <gtest/gtest.h>
#include <snake_base_driver/options.h>
#include <snake_sim/plant/base_plant.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <string>

namespace {

using snake_base_driver::loadBaseDriverOptions;
using snake_base_driver::OptionsError;

// Writes the shipped driver YAML with one edit to a temporary file and returns its path.
std::string editedDriverYaml(const std::function<void(YAML::Node&)>& edit) {
  YAML::Node root = YAML::LoadFile(SNAKE_BASE_DRIVER_YAML);
  edit(root);
  const std::string path = "/tmp/test_base_driver_options_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << YAML::Dump(root);
  return path;
}

// The message of the OptionsError a load throws ("" if none).
std::string loadError(const std::string& driver_yaml, const std::string& base_yaml = SNAKE_BASE_YAML) {
  try {
    loadBaseDriverOptions(driver_yaml, base_yaml);
  } catch (const OptionsError& e) {
    return e.what();
  }
  return "";
}

TEST(BaseDriverOptions, ShippedFilesLoad) {
  const auto o = loadBaseDriverOptions(SNAKE_BASE_DRIVER_YAML, SNAKE_BASE_YAML);
  EXPECT_DOUBLE_EQ(o.cycle_rate, 100.0);
  EXPECT_DOUBLE_EQ(o.cmd_timeout, 0.5);
  EXPECT_EQ(o.base_frame, "base_link");
  EXPECT_EQ(o.odom_frame, "odom");
  EXPECT_EQ(o.left_joint, "left_wheel_joint");
  EXPECT_EQ(o.right_joint, "right_wheel_joint");
  EXPECT_DOUBLE_EQ(o.max_linear_velocity, 1.0);   // SPEC section 2
  EXPECT_DOUBLE_EQ(o.max_angular_velocity, 1.0);
  EXPECT_NEAR(o.max_motor_speed, 7200.0 * M_PI / 180.0, 1e-9);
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

TEST(BaseDriverOptions, MissingKeyIsNamed) {
  const std::string e = loadError(editedDriverYaml([](YAML::Node& r) { r["base_driver"].remove("cmd_timeout_s"); }));
  EXPECT_NE(e.find("base_driver.cmd_timeout_s"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
}

TEST(BaseDriverOptions, UnknownKeyIsNamed) {
  const std::string e =
      loadError(editedDriverYaml([](YAML::Node& r) { r["base_driver"]["limits"]["max_jerk"] = 3.0; }));
  EXPECT_NE(e.find("base_driver.limits.max_jerk"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown"), std::string::npos) << e;
}

TEST(BaseDriverOptions, OutOfRangeValuesAreNamed) {
  const std::pair<std::function<void(YAML::Node&)>, std::string> cases[] = {
      {[](YAML::Node& r) { r["base_driver"]["cmd_timeout_s"] = -1.0; }, "base_driver.cmd_timeout_s"},
      {[](YAML::Node& r) { r["base_driver"]["cycle_rate_hz"] = 5000.0; }, "base_driver.cycle_rate_hz"},
      {[](YAML::Node& r) { r["base_driver"]["motors"]["right"]["id"] = 1; }, "base_driver.motors.right.id"},
      {[](YAML::Node& r) { r["base_driver"]["motors"]["left"]["id"] = 40; }, "base_driver.motors.left.id"},
      {[](YAML::Node& r) { r["base_driver"]["limits"]["max_linear_acceleration_m_s2"] = 0.0; },
       "base_driver.limits.max_linear_acceleration_m_s2"},
      {[](YAML::Node& r) { r["base_driver"]["warn_temperature_c"] = 90.0; }, "base_driver.warn_temperature_c"},
      {[](YAML::Node& r) { r["base_driver"]["motors"]["gear_ratio"] = "ten"; }, "base_driver.motors.gear_ratio"},
      {[](YAML::Node& r) { r["base_driver"]["bus_uri"] = "can0"; }, "base_driver.bus_uri"},
  };
  for (const auto& c : cases) {
    const std::string e = loadError(editedDriverYaml(c.first));
    EXPECT_NE(e.find(c.second), std::string::npos) << "expected " << c.second << " in: " << e;
  }
}

TEST(BaseDriverOptions, BadBaseGeometryIsNamed) {
  YAML::Node base = YAML::LoadFile(SNAKE_BASE_YAML);
  base["base"]["wheels"]["radius"] = 0.0;
  const std::string path = "/tmp/test_base_driver_options_base_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << YAML::Dump(base);
  const std::string e = loadError(SNAKE_BASE_DRIVER_YAML, path);
  EXPECT_NE(e.find("base.wheels.radius"), std::string::npos) << e;
  EXPECT_NE(loadError("/nonexistent/base_driver.yaml").find("/nonexistent/base_driver.yaml"), std::string::npos);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
