// PlantOptions: the shipped YAML loads; missing, unknown and out-of-range keys are refused by name.
#include <snake_common/options.h>
#include <snake_sim/plant/plant_options.h>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace {

using snake_common::OptionsError;
using snake_common::OptionsErrorKind;
using snake_sim::plant::PlantOptions;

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

/// The key path of the one error parsing @p yaml raises (which must be of @p kind), "(accepted)" if none.
std::string refusedKey(const std::string& yaml, OptionsErrorKind kind = OptionsErrorKind::kOutOfRange) {
  try {
    snake_sim::plant::parsePlantOptions(yaml, "edited.yaml");
  } catch (const OptionsError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("edited.yaml: " + e.keyPath(), 0), 0u) << e.what();
    EXPECT_EQ(e.kind(), kind) << e.what();
    return e.keyPath();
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
  constexpr OptionsErrorKind kType = OptionsErrorKind::kWrongType;
  EXPECT_EQ(refusedKey(edited("dead_band_deg: 0.", "dead_band_deg: -0.")), "sim_arm_plant.backlash.dead_band_deg");
  EXPECT_EQ(refusedKey(edited("std_dev_m: 0.0003", "std_dev_m: .nan")), "sim_arm_plant.link_lengths.std_dev_m");
  EXPECT_EQ(refusedKey(edited("payload_mass_kg: 1.5", "payload_mass_kg: heavy"), kType),
            "sim_arm_plant.elasticity.payload_mass_kg");
  EXPECT_EQ(refusedKey(edited("cable_axial_stiffness_n:", "cable_axial_stiffnes_n:"), OptionsErrorKind::kMissing),
            "sim_arm_plant.elasticity.cable_axial_stiffness_n");
  EXPECT_EQ(refusedKey(edited("rate_hz: 100.0", "rate_hz: 0.0")), "sim_arm_plant.rate_hz");
  EXPECT_EQ(refusedKey(edited("payload_com_m: [0.05, 0.0, 0.0]", "payload_com_m: [0.05, 0.0]")),
            "sim_arm_plant.elasticity.payload_com_m");
  EXPECT_EQ(refusedKey(edited("    iterations: 3\n", ""), OptionsErrorKind::kMissing),
            "sim_arm_plant.elasticity.iterations");
  EXPECT_EQ(refusedKey(edited("    iterations: 3\n", "    iterations: 3.5\n"), kType),
            "sim_arm_plant.elasticity.iterations");
  EXPECT_EQ(refusedKey(edited("metres_per_motor_rev: 0.020", "metres_per_motor_rev: 0")),
            "sim_arm_plant.feed.metres_per_motor_rev");
  EXPECT_EQ(refusedKey(edited("sim_arm_plant:", "arm_plant:"), OptionsErrorKind::kMissing), "sim_arm_plant");
  EXPECT_EQ(refusedKey(shipped()), "(accepted)");
}

TEST(PlantOptions, UnknownKeysAreRefused) {
  constexpr OptionsErrorKind kUnknown = OptionsErrorKind::kUnknownKey;
  // A typo beside the right key is an unknown key, not a silent default.
  EXPECT_EQ(refusedKey(edited("    iterations: 3\n", "    iterations: 3\n    iteration: 4\n"), kUnknown),
            "sim_arm_plant.elasticity.iteration");
  EXPECT_EQ(refusedKey(edited("  seed: 1", "  seed: 1\n  sed: 2"), kUnknown), "sim_arm_plant.sed");
  EXPECT_EQ(refusedKey(shipped() + "sim_base_plant: {}\n", kUnknown), "sim_base_plant");
}

TEST(PlantOptions, UnreadableFileIsRefused) {
  try {
    snake_sim::plant::loadPlantOptions("/nonexistent/sim_arm_plant.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const OptionsError& e) {
    EXPECT_EQ(e.kind(), OptionsErrorKind::kFile);
    EXPECT_EQ(e.file(), "/nonexistent/sim_arm_plant.yaml");
  }
}

TEST(PlantOptions, ValidateNamesTheKeyWithoutAFile) {
  PlantOptions o = snake_sim::plant::loadPlantOptions(SNAKE_SIM_ARM_PLANT_YAML);
  o.elasticity.iterations = 0;
  try {
    o.validate();
    ADD_FAILURE() << "accepted";
  } catch (const OptionsError& e) {
    EXPECT_EQ(e.keyPath(), "sim_arm_plant.elasticity.iterations");
    EXPECT_EQ(e.file(), "");
  }
}

}  // namespace
