// The ut_imaging node's ROS-free core: coupling gate per couplant path, FMC -> TFM with one cached delay table,
// the 8-bit dB view, one MFMC file per run with images and poses, the options file, the instrument session.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "snake_ut/forward_model.h"
#include "snake_ut/imaging_pipeline.h"
#include "test_helpers.h"

using namespace snake_ut;

namespace {

std::string tempDir(const std::string& name) {
  const std::string d = (testing::TempDir().empty() ? std::string("/tmp/") : testing::TempDir()) + name;
  std::filesystem::remove_all(d);
  return d;
}

// A 16-element version of the setup with a record long enough for the 40 mm back wall.
ForwardModelOptions shortRecord() {
  ForwardModelOptions fm;
  fm.samples = 1600;
  fm.noise_rms = 2e-3;
  fm.gain_db = 12.0;
  return fm;
}

AcousticSetup small(AcousticSetup s) {
  s.probe.elements = 16;
  return s;
}

AcousticSetup immersionSteel() {
  AcousticSetup s;
  s.couplant.type = CouplingType::kImmersion;
  s.couplant.velocity = 1480.0;
  s.couplant.density = 1000.0;
  s.couplant.height = 0.006;
  return small(s);
}

GateResult gate(const AcousticSetup& setup, ForwardModelOptions fm, const FrontWallGateOptions& g = {}) {
  return evaluateFrontWallGate(FmcSimulator(setup, fm).simulate({}), setup, g);
}

TfmConfig smallConfig(const AcousticSetup& setup) {
  TfmConfig c;
  c.setup = setup;
  c.tfm.grid = ImagingGrid::centred(0.0, 0.020, 0.2e-3, 41, 61);
  c.tfm.threads = 2;
  return c;
}

}  // namespace

TEST(FrontWallGate, WedgeSeesTheInterfaceAndThePart) {
  const AcousticSetup setup = small(test::wedgeSteel());
  const GateResult on = gate(setup, shortRecord());
  EXPECT_TRUE(on.coupled) << on.reason;
  // Centre element (index 8 of 16) 8 mm + 8 pitches x sin 10 deg above the steel.
  EXPECT_NEAR(on.interface_time, 2.0 * (0.008 + 8 * 0.6e-3 * std::sin(10.0 * M_PI / 180)) / 2330.0, 1e-9);
  EXPECT_GT(on.front_wall_db, -30.0);
  EXPECT_LE(on.front_wall_db, 0.5);
  EXPECT_GT(on.part_db, -35.0);
  // Dry wedge: the interface reflects everything, no sound enters the part.
  ForwardModelOptions dry = shortRecord();
  dry.coupling_loss = true;
  const GateResult off = gate(setup, dry);
  EXPECT_FALSE(off.coupled);
  EXPECT_NE(off.reason.find("no echo from the part"), std::string::npos) << off.reason;
  EXPECT_GE(off.front_wall_db, on.front_wall_db);  // total reflection: the interface echo is no weaker
  EXPECT_LT(off.part_db, -35.0);
  // A disabled gate reports but does not judge.
  FrontWallGateOptions disabled;
  disabled.enabled = false;
  EXPECT_TRUE(gate(setup, dry, disabled).coupled);
}

TEST(FrontWallGate, ImmersionNeedsTheWaterPath) {
  const AcousticSetup setup = immersionSteel();
  const GateResult on = gate(setup, shortRecord());
  EXPECT_TRUE(on.coupled) << on.reason;
  EXPECT_NEAR(on.interface_time, 2.0 * 0.006 / 1480.0, 1e-9);
  ForwardModelOptions no_water = shortRecord();
  no_water.front_wall = false;
  no_water.back_wall = false;
  const GateResult off = gate(setup, no_water);
  EXPECT_FALSE(off.coupled);
  EXPECT_NE(off.reason.find("no interface echo"), std::string::npos) << off.reason;
  EXPECT_LT(off.front_wall_db, -30.0);
}

TEST(FrontWallGate, ContactWatchesThePart) {
  const AcousticSetup setup = small(test::contactSteel());
  const GateResult on = gate(setup, shortRecord());
  EXPECT_TRUE(on.coupled) << on.reason;
  EXPECT_DOUBLE_EQ(on.interface_time, 0.0);
  ForwardModelOptions lifted = shortRecord();
  lifted.coupling_loss = true;
  const GateResult off = gate(setup, lifted);
  EXPECT_FALSE(off.coupled);
  EXPECT_NE(off.reason.find("no echo from the part"), std::string::npos) << off.reason;
}

TEST(FrontWallGate, RecordTooShortIsSaidSo) {
  const AcousticSetup setup = small(test::wedgeSteel());
  ForwardModelOptions fm = shortRecord();
  fm.start_time = 12e-6;  // starts after the interface echo
  const GateResult r = gate(setup, fm);
  EXPECT_FALSE(r.coupled);
  EXPECT_NE(r.reason.find("outside the record"), std::string::npos) << r.reason;
  FrontWallGateOptions bad;
  bad.width = 0.0;
  EXPECT_THROW(bad.validate(), snake_common::OptionsError);
  try {
    bad.validate();
  } catch (const snake_common::OptionsError& e) {
    EXPECT_EQ(e.keyPath(), "gate.width");
  }
}

TEST(DecibelView, MapsTheDynamicRangeOnto8Bits) {
  TfmImage image;
  image.grid = ImagingGrid::centred(0, 0.01, 1e-3, 4, 1);
  image.amplitude = {1.0f, 0.1f, 0.001f, 0.0f};  // 0, -20, -60 dB, nothing
  const std::vector<std::uint8_t> v = toDecibelView(image, 40.0);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0], 255);
  EXPECT_NEAR(v[1], 128, 1);  // half of 40 dB
  EXPECT_EQ(v[2], 0);
  EXPECT_EQ(v[3], 0);
  image.amplitude.assign(4, 0.0f);
  for (std::uint8_t b : toDecibelView(image, 40.0)) EXPECT_EQ(b, 0);
  EXPECT_THROW(toDecibelView(image, 0.0), DataError);
}

TEST(ImagingPipeline, ImagesAHoleWithOneDelayTable) {
  const AcousticSetup setup = small(test::wedgeSteel());
  ImagingPipeline pipeline(smallConfig(setup), FrontWallGateOptions{});
  Defect sdh;
  sdh.position = {0.002, 0.018};
  const FmcSimulator sim(setup, shortRecord());
  for (std::uint32_t frame = 0; frame < 2; ++frame) {
    const ImagingResult r = pipeline.process(sim.simulate({sdh}, frame));
    EXPECT_NEAR(r.peak.x, 0.002, 0.3e-3);
    EXPECT_NEAR(r.peak.z, 0.018 - 0.5e-3, 0.3e-3);  // the echo comes from the hole's top
    EXPECT_TRUE(r.gate.coupled) << r.gate.reason;
    EXPECT_EQ(r.image.amplitude.size(), 41u * 61u);
    EXPECT_GT(r.form_time, 0.0);
  }
  EXPECT_EQ(pipeline.engine().delayTableBuilds(), 1);
  const FmcData wrong(8, 8, 1600, 60e6, 0.0, SampleFormat::kFloat32);
  EXPECT_THROW(pipeline.process(wrong), DataError);
}

TEST(StorageSession, OneMfmcFilePerRunWithImagesAndPoses) {
  const AcousticSetup setup = small(test::wedgeSteel());
  ImagingPipeline pipeline(smallConfig(setup), FrontWallGateOptions{});
  StorageOptions so;
  so.directory = tempDir("snake_ut_storage");
  StorageSession session(so, setup);
  EXPECT_EQ(session.path(), "");
  const FmcSimulator sim(setup, shortRecord());
  std::vector<ImagingResult> results;
  for (std::uint32_t k = 0; k < 2; ++k) {
    const FmcData fmc = sim.simulate({}, k);
    results.push_back(pipeline.process(fmc));
    FrameRecord rec;
    rec.frame_index = 10 + k;
    rec.scan_point_index = 3 + k;
    rec.stamp = 1.7e9 + k;
    rec.pose_valid = k == 0;  // the second frame had no tf
    rec.pose.position = {{0.1, 0.2 + k, 0.3}};
    rec.pose.x_direction = {{0, 1, 0}};
    rec.pose.y_direction = {{-1, 0, 0}};
    session.store(fmc, results.back(), rec);
  }
  const std::string path = session.path();
  EXPECT_EQ(session.frames(), 2);
  EXPECT_NE(path.find("/ut_run_20231114T"), std::string::npos) << path;  // 1.7e9 s = 2023-11-14 22:13 UTC
  session.close();
  const MfmcReader reader(path);
  ASSERT_EQ(reader.sequences().size(), 1u);
  EXPECT_EQ(reader.sequences()[0].frames, 2);
  ProbePose pose;
  reader.readFmc(0, 0, &pose);
  EXPECT_DOUBLE_EQ(pose.position[1], 0.2);
  EXPECT_DOUBLE_EQ(pose.x_direction[1], 1.0);
  reader.readFmc(0, 1, &pose);
  EXPECT_DOUBLE_EQ(pose.position[1], 0.0);  // unknown pose stored as zeros
  ASSERT_EQ(reader.images(), 2);
  for (int k = 0; k < 2; ++k) {
    MfmcImageRecord rec;
    const TfmImage image = reader.readImage(k, &rec);
    EXPECT_EQ(rec.frame, k);
    EXPECT_EQ(rec.scan_point, 3u + k);
    EXPECT_DOUBLE_EQ(rec.stamp, 1.7e9 + k);
    EXPECT_EQ(rec.pose_valid, k == 0);
    EXPECT_EQ(rec.coupled, results[k].gate.coupled);
    EXPECT_DOUBLE_EQ(rec.front_wall_db, results[k].gate.front_wall_db);
    EXPECT_EQ(image.grid.nx, 41);
    EXPECT_EQ(image.grid.nz, 61);
    EXPECT_NEAR(image.grid.x_min, results[k].image.grid.x_min, 1e-12);
    EXPECT_NEAR(image.grid.z_max, results[k].image.grid.z_max, 1e-12);
    EXPECT_EQ(image.amplitude, results[k].image.amplitude);
  }
  EXPECT_THROW(reader.readImage(2), MfmcError);
  // A new run after close() goes to a new file.
  const FmcData fmc = sim.simulate({});
  FrameRecord rec;
  rec.stamp = 1.7e9;
  session.store(fmc, results[0], rec);
  EXPECT_NE(session.path(), path);
  so.enabled = false;
  StorageSession off(so, setup);
  EXPECT_THROW(off.store(fmc, results[0], rec), DataError);
}

TEST(ImagingNodeOptions, LoadsTheShippedFile) {
  const ImagingNodeOptions o = loadImagingNodeOptions(test::configPath("ut_imaging.yaml"));
  EXPECT_EQ(o.instrument.port, 5600);
  EXPECT_EQ(o.acquisition.elements, 64);
  EXPECT_EQ(o.tfm.setup.probe.elements, 64);
  EXPECT_EQ(o.tfm.setup.couplant.type, CouplingType::kWedge);
  EXPECT_EQ(o.probe_frame, "probe");
  EXPECT_EQ(o.reference_frame, "odom");
  EXPECT_DOUBLE_EQ(o.dynamic_range_db, 40.0);
  EXPECT_GT(o.reconnect.max_delay, o.reconnect.initial_delay);
  EXPECT_FALSE(o.stream_store);
}

TEST(ImagingNodeOptions, BadValuesNameTheirKey) {
  const std::string dir = tempDir("snake_ut_options");
  std::filesystem::create_directories(dir);
  const YAML::Node good = YAML::LoadFile(test::configPath("ut_imaging.yaml"));
  struct Case {
    const char* section;
    const char* key;
    std::string value;
    std::string expected_key;
  };
  const Case cases[] = {
      {"instrument", "port", "70000", "instrument.port"},
      {"instrument", "host", "", "instrument.host"},
      {"acquisition", "elements", "32", "acquisition.elements"},
      {"acquisition", "prf", "-1", "acquisition.prf"},
      {"gate", "widht", "1e-6", "gate.widht"},
      {"gate", "part_min_db", "abc", "gate.part_min_db"},
      {"display", "dynamic_range_db", "0", "display.dynamic_range_db"},
      {"stream", "rate", "50", "stream.rate"},
      {"stream", "store", "maybe", "stream.store"},
      {"frames", "probe", "sim/probe", "frames.probe"},
      {"storage", "file_prefix", "a/b", "storage.file_prefix"},
  };
  for (const Case& c : cases) {
    YAML::Node n = YAML::Clone(good);
    n[c.section][c.key] = YAML::Load(c.value.empty() ? "''" : c.value);
    n["setup"]["tfm"] = test::configPath("tfm.yaml");
    n["setup"]["probe"] = test::configPath("probe_5l64.yaml");
    const std::string path = dir + "/bad.yaml";
    std::ofstream(path) << n;
    try {
      loadImagingNodeOptions(path);
      ADD_FAILURE() << c.expected_key << " = " << c.value << " was accepted";
    } catch (const snake_common::OptionsError& e) {
      EXPECT_EQ(e.keyPath().rfind(c.expected_key, 0), 0u) << e.what();
    }
  }
  EXPECT_THROW(loadImagingNodeOptions(dir + "/missing.yaml"), snake_common::OptionsError);
  // What says where the instrument is, and the aperture it drives, must be in the file: never a default.
  for (const auto& [section, key] : {std::make_pair("instrument", "port"), std::make_pair("instrument", "host"),
                                     std::make_pair("acquisition", "elements"), std::make_pair("setup", "probe")}) {
    YAML::Node n = YAML::Clone(good);
    n["setup"]["tfm"] = test::configPath("tfm.yaml");
    n["setup"]["probe"] = test::configPath("probe_5l64.yaml");
    n[section].remove(key);
    const std::string path = dir + "/without.yaml";
    std::ofstream(path) << n;
    const std::string expected = std::string(section) + "." + key;
    try {
      loadImagingNodeOptions(path);
      ADD_FAILURE() << "a file without " << expected << " was accepted";
    } catch (const snake_common::OptionsError& e) {
      EXPECT_EQ(e.kind(), snake_common::OptionsErrorKind::kMissing) << e.what();
      EXPECT_EQ(e.keyPath(), expected) << e.what();
      EXPECT_EQ(std::string(e.what()), path + ": " + expected + ": missing key");
    }
  }
}

TEST(ImagingNodeOptions, StoredStreamNeedsStorage) {
  const std::string dir = tempDir("snake_ut_options_stream");
  std::filesystem::create_directories(dir);
  YAML::Node n = YAML::Clone(YAML::LoadFile(test::configPath("ut_imaging.yaml")));
  n["setup"]["tfm"] = test::configPath("tfm.yaml");
  n["setup"]["probe"] = test::configPath("probe_5l64.yaml");
  n["stream"]["store"] = true;
  n["storage"]["enabled"] = false;
  std::ofstream(dir + "/stream.yaml") << n;
  try {
    loadImagingNodeOptions(dir + "/stream.yaml");
    ADD_FAILURE() << "stream.store without storage was accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_EQ(e.keyPath(), "stream.store") << e.what();
  }
  n["storage"]["enabled"] = true;
  std::ofstream(dir + "/stream.yaml") << n;
  EXPECT_TRUE(loadImagingNodeOptions(dir + "/stream.yaml").stream_store);
}

TEST(InstrumentSession, FailsWithAMessageWhileNobodyListens) {
  InstrumentClient::Options client;
  client.port = 1;  // nothing listens on port 1 of the loopback
  client.connect_timeout = 0.2;
  ReconnectOptions rc;
  rc.initial_delay = 0.05;
  rc.max_delay = 0.1;
  InstrumentSession session(client, AcquisitionConfig{}, rc);
  FmcFrameMessage frame;
  std::string why;
  EXPECT_FALSE(session.acquire(&frame, &why));
  EXPECT_NE(why.find("not connected"), std::string::npos) << why;
  session.start();
  EXPECT_FALSE(session.waitConnected(0.5));
  const SessionState s = session.state();
  EXPECT_FALSE(s.connected);
  EXPECT_GE(s.failures, 2u);  // it keeps retrying
  EXPECT_NE(s.last_error.find("127.0.0.1:1"), std::string::npos) << s.last_error;
  EXPECT_FALSE(session.acquire(&frame, &why));
  EXPECT_NE(why.find("127.0.0.1:1"), std::string::npos) << why;
  session.stop();
  ReconnectOptions bad;
  bad.max_delay = 0.1;
  EXPECT_THROW(InstrumentSession(client, AcquisitionConfig{}, bad), snake_common::OptionsError);
}
