// config/arm_driver.yaml loads and validates; a bad or missing value is refused with its key named.
#include <gtest/gtest.h>
#include <snake_arm_driver/options.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

using snake_arm_driver::DriverOptions;
using snake_arm_driver::loadDriverOptions;
using snake_arm_driver::OptionsError;

namespace {

std::string shipped() {
  std::ifstream in(SNAKE_DRIVER_YAML);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes @p text to a temporary file and loads it.
DriverOptions loadText(const std::string& text) {
  char path[] = "/tmp/arm_driver_test_XXXXXX";
  const int fd = mkstemp(path);
  EXPECT_GE(fd, 0);
  ::close(fd);
  std::ofstream(path) << text;
  try {
    DriverOptions o = loadDriverOptions(path);
    std::remove(path);
    return o;
  } catch (...) {
    std::remove(path);
    throw;
  }
}

void expectRefused(const std::string& text, const std::string& key) {
  try {
    loadText(text);
    ADD_FAILURE() << "accepted an invalid " << key;
  } catch (const OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

TEST(Options, ShippedFileLoads) {
  const DriverOptions o = loadDriverOptions(SNAKE_DRIVER_YAML);
  EXPECT_EQ(o.bus_uri.rfind("sim://", 0), 0u);
  EXPECT_GE(o.cycle_rate, 100.0);  // joint_states at >= 100 Hz
  EXPECT_NEAR(o.max_motor_speed, 50.0 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(o.motorId(0), 1);
  EXPECT_EQ(o.motorId(23), 24);
  EXPECT_EQ(o.motorId(24), 25);
  EXPECT_NEAR(o.brake_release_delay, 0.10, 1e-12);
  EXPECT_NEAR(o.brake_engage_lead, 0.15, 1e-12);
  EXPECT_NEAR(o.feed_metres_per_rad, 0.020 / (2 * M_PI), 1e-12);
}

TEST(Options, BadValuesNameTheirKey) {
  const std::string s = shipped();
  expectRefused(std::regex_replace(s, std::regex("cycle_rate: [0-9.]+"), "cycle_rate: 5000"), "cycle_rate");
  expectRefused(std::regex_replace(s, std::regex("max_temperature: [0-9.]+"), "max_temperature: .nan"),
                "max_temperature");
  expectRefused(std::regex_replace(s, std::regex("  command_timeout: [0-9.]+"), ""), "command_timeout");
  expectRefused(std::regex_replace(s, std::regex("\\[1, 2, 3,"), "[1, 1, 3,"), "cable_motor_ids");
  expectRefused(std::regex_replace(s, std::regex("motor_id: 25"), "motor_id: 40"), "feed.motor_id");
  expectRefused(std::regex_replace(s, std::regex("warn_temperature: [0-9.]+"), "warn_temperature: 90"),
                "warn_temperature");
  expectRefused(std::regex_replace(s, std::regex("bus_uri: \"[^\"]*\""), "bus_uri: \"can0\""), "bus_uri");
  expectRefused("driver: 3\n", "driver");
}

TEST(Options, UnknownKeysAreRefusedNamingThem) {
  const std::string s = shipped();
  // A misspelling beside the right key, one in a nested map, one at the top of the file.
  expectRefused(
      std::regex_replace(s, std::regex("  max_missed_cycles: 4"), "  max_missed_cycles: 4\n  max_misssed_cycles: 5"),
      "driver.max_misssed_cycles");
  expectRefused(std::regex_replace(s, std::regex("    motor_id: 25"), "    motor_id: 25\n    motor_idd: 25"),
                "driver.feed.motor_idd");
  expectRefused(s + "drivr:\n  cycle_rate: 100\n", "drivr");
  // A node parameter put into the file is not one of the file's keys.
  expectRefused(std::regex_replace(s, std::regex("  cycle_rate: "), "  motor_state_rate: -5\n  cycle_rate: "),
                "driver.motor_state_rate");
  // The misspelling alone: the right key is missing, and named.
  expectRefused(std::regex_replace(s, std::regex("  max_missed_cycles:"), "  max_misssed_cycles:"),
                "driver.max_missed_cycles");
  try {
    snake_arm_driver::parseDriverOptions(s + "extra: 1\n", "arm_driver.yaml");
    ADD_FAILURE() << "accepted an unknown top-level key";
  } catch (const OptionsError& e) {
    EXPECT_EQ(e.kind(), snake_common::OptionsErrorKind::kUnknownKey) << e.what();
    EXPECT_EQ(e.keyPath(), "extra") << e.what();
    EXPECT_EQ(e.file(), "arm_driver.yaml") << e.what();
  }
}

TEST(Options, ShippedFileLoadsThroughTheTypedLoaderFromTextToo) {
  const DriverOptions a = loadDriverOptions(SNAKE_DRIVER_YAML);
  const DriverOptions b = snake_arm_driver::parseDriverOptions(shipped(), "arm_driver.yaml");
  EXPECT_EQ(a.bus_uri, b.bus_uri);
  EXPECT_EQ(a.cycle_rate, b.cycle_rate);
  EXPECT_EQ(a.max_missed_cycles, 4);
  EXPECT_EQ(a.status1_per_cycle, b.status1_per_cycle);
  EXPECT_EQ(a.cable_motor_ids, b.cable_motor_ids);
  EXPECT_EQ(a.home_file.find('~'), std::string::npos) << "~ must be expanded: " << a.home_file;
}

TEST(Options, ValidationErrorsNameTheFile) {
  try {
    snake_arm_driver::parseDriverOptions(
        std::regex_replace(shipped(), std::regex("cycle_rate: [0-9.]+"), "cycle_rate: 5000"), "my_driver.yaml");
    ADD_FAILURE() << "accepted cycle_rate 5000";
  } catch (const OptionsError& e) {
    EXPECT_EQ(e.file(), "my_driver.yaml") << e.what();
    EXPECT_EQ(e.keyPath(), "driver.cycle_rate") << e.what();
  }
}

TEST(Options, NodeParametersAreValidated) {
  snake_arm_driver::NodeParameters p;
  EXPECT_NO_THROW(p.validate());
  for (double bad : {-5.0, 0.0, std::nan(""), 1e6}) {
    p.motor_state_rate = bad;
    try {
      p.validate();
      ADD_FAILURE() << "accepted motor_state_rate " << bad;
    } catch (const OptionsError& e) {
      EXPECT_NE(std::string(e.what()).find("~motor_state_rate"), std::string::npos) << e.what();
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
