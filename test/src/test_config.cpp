// Every shipped YAML in config/ (config/scenes/ included) is loaded through the typed loader of the program that
// reads it, not only parsed, and a YAML file no loader claims fails here: a new configuration file comes with its
// loader. The drivers' files are loaded by their own packages' option tests (named in the table and checked to
// exist); the loaders of this workspace's core packages also refuse a key nobody reads.
#include <gtest/gtest.h>
#include <snake_common/options.h>
#include <snake_kinematics/arm_model.h>
#include <snake_nav/grid_map.h>
#include <snake_nav/navigator_options.h>
#include <snake_nav/options.h>
#include <snake_sim/can/emulator_options.h>
#include <snake_sim/instrument/instrument_options.h>
#include <snake_sim/plant/base_plant.h>
#include <snake_sim/plant/plant_options.h>
#include <snake_ut/imaging_pipeline.h>
#include <snake_ut/models.h>
#include <snake_ut/tfm.h>
#include <snake_world/lidar.h>
#include <snake_world/scene.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kRoot = WORKSPACE_ROOT;
const fs::path kConfig = kRoot / "config";

/** @brief Who loads a shipped file. */
struct Loader {
  std::string file;                              ///< relative to config/; "scenes/" claims every YAML in that folder
  std::function<void(const std::string&)> load;  ///< the typed loader, given the file's path (empty: see tested_in)
  std::string tested_in;                         ///< package whose own tests load the file with its loader
  bool strict = false;                           ///< refuses an unknown top-level key with snake_common::OptionsError
};

const std::vector<Loader>& loaders() {
  static const std::vector<Loader> table = {
      {"arm.yaml", [](const std::string& p) { snake_kinematics::loadArmModel(p); }, "", true},
      {"arm_driver.yaml", nullptr, "snake_arm_driver", false},
      {"base.yaml", nullptr, "snake_base_driver", false},  // with base_driver.yaml; the rest is generate_urdf.py's
      {"base_driver.yaml", nullptr, "snake_base_driver", false},
      {"probe_5l64.yaml", [](const std::string& p) { snake_ut::loadProbeFile(p); }, "", false},
      {"sim_arm_plant.yaml", [](const std::string& p) { snake_sim::plant::loadPlantOptions(p); }, "", true},
      {"sim_base_plant.yaml", [](const std::string& p) { snake_sim::plant::loadBasePlantOptions(p); }, "", true},
      {"sim_instrument.yaml", [](const std::string& p) { snake_sim::instrument::loadSimInstrumentConfig(p); }, "",
       true},
      {"sim_lidar.yaml", [](const std::string& p) { snake_world::loadLidarOptions(p); }, "", true},
      {"sim_motors.yaml", [](const std::string& p) { snake_sim::can::loadEmulatorOptions(p); }, "", true},
      {"tfm.yaml",
       [](const std::string& p) {
         snake_ut::loadTfmConfigFiles(p, (kConfig / "probe_5l64.yaml").string());
         snake_ut::loadForwardModelFile(p);  // the emulator's forward_model section of the same file
       },
       "", false},
      // tfm_image's setup templates (loadTfmSetup; tfm_image takes the probe from the MFMC file, the 5L64 here).
      {"tfm_contact.yaml",
       [](const std::string& p) { snake_ut::loadTfmConfigFiles(p, (kConfig / "probe_5l64.yaml").string()); }, "", true},
      {"tfm_immersion.yaml",
       [](const std::string& p) { snake_ut::loadTfmConfigFiles(p, (kConfig / "probe_5l64.yaml").string()); }, "", true},
      {"tfm_wedge.yaml",
       [](const std::string& p) { snake_ut::loadTfmConfigFiles(p, (kConfig / "probe_5l64.yaml").string()); }, "", true},
      {"vision.yaml", nullptr, "snake_vision", false},          // test_surface loads it with loadVisionOptions
      {"vision_capture.yaml", nullptr, "snake_vision", false},  // test_capture_options loads it
      // test_analysis and test_mission load them
      {"inspection_analysis.yaml", nullptr, "snake_inspection", false},
      {"inspection_analysis_pipe.yaml", nullptr, "snake_inspection", false},
      {"inspection_mission.yaml", nullptr, "snake_inspection", false},
      {"visual_servo.yaml", nullptr, "snake_vision", false},  // test_servo_correction loads it
      {"ut_imaging.yaml", [](const std::string& p) { snake_ut::loadImagingNodeOptions(p); }, "", false},
      {"scenes/", [](const std::string& p) { snake_world::loadScene(p); }, "", true},
      {"mapping.yaml", [](const std::string& p) { snake_nav::loadMappingOptions(p); }, "", true},
      {"localization.yaml", [](const std::string& p) { snake_nav::loadLocalizationOptions(p); }, "", true},
      {"maps/", [](const std::string& p) { snake_nav::loadMapFile(p); }, "", true},
      {"navigator.yaml", [](const std::string& p) { snake_nav::loadNavigatorOptions(p); }, "", true},
  };
  return table;
}

/** @brief The table entry that claims @p relative (a path below config/), or nullptr. */
const Loader* claim(const std::string& relative) {
  for (const Loader& l : loaders()) {
    const bool folder = !l.file.empty() && l.file.back() == '/';
    if (folder ? relative.rfind(l.file, 0) == 0 && relative.find('/', l.file.size()) == std::string::npos
               : relative == l.file)
      return &l;
  }
  return nullptr;
}

/** @brief Every *.yaml below config/, relative to it, sorted. */
std::vector<std::string> shippedYamls() {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(kConfig)) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") out.insert(fs::relative(e.path(), kConfig).string());
  }
  return {out.begin(), out.end()};
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/** @brief True if a test source or the CMakeLists.txt of package @p package names @p text. */
bool packageTestsName(const std::string& package, const std::string& text) {
  const fs::path dir = kRoot / "src" / package;
  if (readFile(dir / "CMakeLists.txt").find(text) != std::string::npos) return true;
  if (!fs::is_directory(dir / "test")) return false;
  for (const auto& e : fs::recursive_directory_iterator(dir / "test")) {
    if (e.is_regular_file() && readFile(e.path()).find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(ShippedConfig, EveryYamlIsClaimedByALoader) {
  const std::vector<std::string> files = shippedYamls();
  ASSERT_GE(files.size(), 12u) << "the shipped configuration is missing from " << kConfig;
  for (const std::string& f : files) {
    EXPECT_NE(claim(f), nullptr) << "config/" << f << " is loaded by no typed loader: add it to the table in "
                                 << __FILE__ << " together with the loader of the program that reads it";
  }
}

// The instrument emulator's compliance is the end effector's of config/arm.yaml: half its travel either side of the
// probe frame's contact face (mid-travel), and the same tilt.
TEST(ShippedConfig, EmulatorComplianceIsTheEndEffectors) {
  const snake_kinematics::ArmModel arm = snake_kinematics::loadArmModel((kConfig / "arm.yaml").string());
  const auto sim = snake_sim::instrument::loadSimInstrumentConfig((kConfig / "sim_instrument.yaml").string());
  EXPECT_NEAR(sim.geometry.compliance, 0.5 * arm.end_effector.compliance_travel, 1e-12);
  EXPECT_NEAR(sim.geometry.max_tilt, arm.end_effector.compliance_tilt, 1e-12);
}

TEST(ShippedConfig, EveryTableEntryHasItsFile) {
  for (const Loader& l : loaders()) {
    const fs::path p = kConfig / l.file;
    EXPECT_TRUE(l.file.back() == '/' ? fs::is_directory(p) : fs::is_regular_file(p)) << "stale entry " << l.file;
  }
}

TEST(ShippedConfig, EveryYamlLoadsThroughItsTypedLoader) {
  int loaded = 0, delegated = 0;
  for (const std::string& f : shippedYamls()) {
    const Loader* l = claim(f);
    if (l == nullptr) continue;  // EveryYamlIsClaimedByALoader fails for it
    SCOPED_TRACE("config/" + f);
    const std::string path = (kConfig / f).string();
    if (!l->load) {
      ASSERT_FALSE(l->tested_in.empty());
      // The package's option tests load it (its CMakeLists.txt or a test names the file).
      EXPECT_TRUE(packageTestsName(l->tested_in, "config/" + f))
          << l->tested_in << "'s tests do not load config/" << f << " (tested there, says the table)";
      ++delegated;
      continue;
    }
    try {
      l->load(path);
      ++loaded;
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
    }
  }
  std::printf("[ figures  ] %d shipped YAML files loaded by their typed loaders here, %d by their packages' tests\n",
              loaded, delegated);
  EXPECT_GE(loaded, 10);
}

TEST(ShippedConfig, StrictLoadersRefuseAnUnreadKey) {
  int checked = 0;
  for (const std::string& f : shippedYamls()) {
    const Loader* l = claim(f);
    if (l == nullptr || !l->strict) continue;
    SCOPED_TRACE("config/" + f);
    const fs::path copy = fs::path(testing::TempDir()) / ("test_config_" + fs::path(f).filename().string());
    std::ofstream(copy) << readFile(kConfig / f) << "\nunread_section: {a: 1}\n";
    try {
      l->load(copy.string());
      ADD_FAILURE() << "an unknown top-level key was accepted";
    } catch (const snake_common::OptionsError& e) {
      EXPECT_EQ(e.kind(), snake_common::OptionsErrorKind::kUnknownKey) << e.what();
      EXPECT_EQ(e.keyPath(), "unread_section") << e.what();
      EXPECT_EQ(e.file(), copy.string()) << e.what();
    }
    fs::remove(copy);
    ++checked;
  }
  EXPECT_GE(checked, 6);
}

}  // namespace
