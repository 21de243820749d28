// PlantOptions: the shipped YAML loads; missing, unknown and out-of-range keys are refused by name.
#include <snake_sim/plant/plant_options.h>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace {

using snake_sim::plant::PlantOptions;
using snake_sim::plant::PlantOptionsError;

std::string shipped() {
  std::ifstream in(SNAKE_SIM_ARM_PLANT_YAML);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The shipped text with the first occurrence of @p from replaced by @p to (which must exist).
std::string edited(const std::string& from, const std::string& to) {
  std::string s = shipped();
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

std::string refusedKey(const std::string& yaml) {
  try {
    snake_sim::plant::parsePlantOptions(yaml);
  } catch (const PlantOptionsError& e) {
    EXPECT_NE(std::string(e.what()).find(e.key()), std::string::npos);
    return e.key();
  }
  return "(accepted)";
}

TEST(PlantOptions, ShippedFileLoads) {
  const PlantOptions o = snake_sim::plant::loadPlantOptions(SNAKE_SIM_ARM_PLANT_YAML);
  EXPECT_TRUE(o.zero_offsets.enabled && o.link_lengths.enabled && o.elasticity.enabled && o.backlash.enabled);
  EXPECT_NEAR(o.zero_offsets.std_dev, 0.3 * 3.14159265358979323846 / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(o.feed_metres_per_motor_rev, 0.020);
  EXPECT_DOUBLE_EQ(o.elasticity.payload_mass, 1.5);
  EXPECT_DOUBLE_EQ(o.rate, 100.0);
  const PlantOptions off = o.withoutErrors();
  EXPECT_FALSE(off.zero_offsets.enabled || off.link_lengths.enabled || off.elasticity.enabled || off.backlash.enabled);
}

TEST(PlantOptions, BadValuesAreRefusedNamingTheKey) {
  EXPECT_EQ(refusedKey(edited("dead_band_deg: 0.", "dead_band_deg: -0.")), "sim_arm_plant.backlash.dead_band_deg");
  EXPECT_EQ(refusedKey(edited("std_dev_m: 0.0003", "std_dev_m: .nan")), "sim_arm_plant.link_lengths.std_dev_m");
  EXPECT_EQ(refusedKey(edited("payload_mass_kg: 1.5", "payload_mass_kg: heavy")),
            "sim_arm_plant.elasticity.payload_mass_kg");
  EXPECT_EQ(refusedKey(edited("cable_axial_stiffness_n:", "cable_axial_stiffnes_n:")),
            "sim_arm_plant.elasticity.cable_axial_stiffnes_n");  // a typo is an unknown key, not a silent default
  EXPECT_EQ(refusedKey(edited("rate_hz: 100.0", "rate_hz: 0.0")), "sim_arm_plant.rate_hz");
  EXPECT_EQ(refusedKey(edited("payload_com_m: [0.05, 0.0, 0.0]", "payload_com_m: [0.05, 0.0]")),
            "sim_arm_plant.elasticity.payload_com_m");
  EXPECT_EQ(refusedKey(edited("    iterations: 3\n", "")), "sim_arm_plant.elasticity.iterations");
  EXPECT_EQ(refusedKey(edited("metres_per_motor_rev: 0.020", "metres_per_motor_rev: 0")),
            "sim_arm_plant.feed.metres_per_motor_rev");
  EXPECT_EQ(refusedKey(edited("sim_arm_plant:", "arm_plant:")), "sim_arm_plant");
  EXPECT_EQ(refusedKey(shipped()), "(accepted)");
}

TEST(PlantOptions, UnreadableFileIsRefused) {
  EXPECT_THROW(snake_sim::plant::loadPlantOptions("/nonexistent/sim_arm_plant.yaml"), PlantOptionsError);
}

}  // namespace
