// config/sim_instrument.yaml loads; every bad key is named.
#include <snake_common/options.h>
#include <snake_sim/instrument/instrument_options.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

namespace si = snake_sim::instrument;

namespace {

std::string shipped() {
  std::ifstream in(SNAKE_SIM_INSTRUMENT_YAML);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kTestFile = ::testing::TempDir() + "/sim_instrument_test.yaml";

/** @brief Key path named by the error of loading @p text ("file" for a file error, "none" when it loads). */
std::string errorKey(const std::string& text) {
  std::ofstream(kTestFile) << text;
  try {
    si::loadSimInstrumentConfig(kTestFile);
  } catch (const snake_common::OptionsError& e) {
    EXPECT_EQ(e.file(), kTestFile) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(kTestFile + ": " + e.keyPath(), 0), 0u) << e.what();
    return e.kind() == snake_common::OptionsErrorKind::kFile ? "file" : e.keyPath();
  }
  return "none";
}

std::string replaced(const std::string& pattern, const std::string& with) {
  const std::string text = shipped();
  const std::string out = std::regex_replace(text, std::regex(pattern), with);
  EXPECT_NE(out, text) << pattern;
  return out;
}

}  // namespace

TEST(SimInstrumentOptions, ShippedFileLoads) {
  const si::SimInstrumentConfig c = si::loadSimInstrumentConfig(SNAKE_SIM_INSTRUMENT_YAML);
  EXPECT_EQ(c.server.bind_address, "127.0.0.1");
  EXPECT_EQ(c.server.port, 5600);
  EXPECT_EQ(c.server.info.model, "snake_sim FMC emulator");
  EXPECT_EQ(c.server.info.protocol_version, snake_ut::kInstrumentProtocolVersion);
  EXPECT_EQ(c.server.info.max_elements, 64);
  EXPECT_EQ(c.server.info.max_samples, 16384u);
  EXPECT_EQ(c.server.info.max_sampling_rate, 100e6);
  EXPECT_EQ(c.server.info.max_prf, 25e3);
  EXPECT_EQ(c.server.link_rate, 1e9);
  EXPECT_TRUE(c.server.emulate_timing);
  EXPECT_EQ(c.geometry.compliance, 0.0075);
  EXPECT_NEAR(c.geometry.max_tilt, 10.0 * M_PI / 180.0, 1e-12);
  EXPECT_FALSE(c.faults.stop_answering);
  EXPECT_EQ(c.faults.corrupt_frames, 0);
  EXPECT_EQ(errorKey(shipped()), "none");
}

TEST(SimInstrumentOptions, BadKeysNamed) {
  EXPECT_EQ(errorKey(replaced("port: 5600", "port: 70000")), "sim_instrument.port");
  // A misspelt key: the required one is missing, and the error names the misspelling too.
  EXPECT_EQ(errorKey(replaced("port: 5600", "prot: 5600")), "sim_instrument.port");
  try {
    std::ofstream(kTestFile) << replaced("port: 5600", "prot: 5600");
    si::loadSimInstrumentConfig(kTestFile);
    ADD_FAILURE() << "a misspelt port loaded";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("'prot'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(errorKey(replaced("max_elements: 64", "max_elements: 129")), "sim_instrument.limits.max_elements");
  EXPECT_EQ(errorKey(replaced("max_prf_hz: 25.0e3", "max_prf_hz: -1")), "sim_instrument.limits.max_prf_hz");
  EXPECT_EQ(errorKey(replaced("link_rate_bit_s: 1.0e9", "link_rate_bit_s: .nan")), "sim_instrument.link_rate_bit_s");
  EXPECT_EQ(errorKey(replaced("compliance_m: 0.0075", "compliance_m: -0.001")), "sim_instrument.geometry.compliance_m");
  EXPECT_EQ(errorKey(replaced("max_tilt_deg: 10.0", "max_tilt_deg: 95")), "sim_instrument.geometry.max_tilt_deg");
  EXPECT_EQ(errorKey(replaced("corrupt_frames: 0", "corrupt_frames: -2")), "sim_instrument.faults.corrupt_frames");
  EXPECT_EQ(errorKey(replaced("emulate_timing: true", "emulate_timing: maybe")), "sim_instrument.emulate_timing");
  EXPECT_EQ(errorKey(replaced("serial: \"SIM-0001\"", "serial: \"\"")), "sim_instrument.identity.serial");
  EXPECT_EQ(errorKey(replaced("  temperature_c: 38.0\n", "")), "sim_instrument.temperature_c");
  EXPECT_EQ(errorKey("other: 1\n"), "sim_instrument");
  EXPECT_EQ(errorKey("sim_instrument: [unclosed\n"), "file");
  EXPECT_EQ(errorKey(shipped() + "sim_motors: {}\n"), "sim_motors");  // nothing else beside sim_instrument
  EXPECT_EQ(errorKey(replaced("stop_answering: false", "stop_answering: false\n    stop_answer: true")),
            "sim_instrument.faults.stop_answer");
}
