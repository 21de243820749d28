// MFMC reader on the Bristol example file, and writer/reader round trips of FMC frames with probe poses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "snake_ut/forward_model.h"
#include "snake_ut/mfmc.h"
#include "test_helpers.h"

using namespace snake_ut;

namespace {

std::string tempPath(const std::string& name) {
  return (testing::TempDir().empty() ? std::string("/tmp/") : testing::TempDir()) + name;
}

}  // namespace

TEST(Mfmc, ReadsBristolExample) {
  const std::string path = SNAKE_UT_MFMC_EXAMPLE;
  if (!std::ifstream(path).good()) GTEST_SKIP() << "example file not found at " << path;
  const MfmcReader r(path);
  EXPECT_EQ(r.version(), "2.0.0");
  ASSERT_EQ(r.probes().size(), 1u);
  const MfmcProbe& p = r.probes()[0];
  EXPECT_DOUBLE_EQ(p.centre_frequency, 5e6);
  ASSERT_EQ(p.element_position.size(), 8u);
  EXPECT_DOUBLE_EQ(p.element_position[0][0], -0.0035);
  EXPECT_DOUBLE_EQ(p.element_position[3][0], -0.0005);
  EXPECT_DOUBLE_EQ(p.element_major[1][1], 0.005);
  EXPECT_DOUBLE_EQ(p.element_minor[2][0], 0.0004);
  ASSERT_EQ(r.sequences().size(), 1u);
  const MfmcSequence& s = r.sequences()[0];
  EXPECT_DOUBLE_EQ(s.time_step, 1e-8);
  EXPECT_DOUBLE_EQ(s.start_time, 0.0);
  EXPECT_DOUBLE_EQ(s.shear_velocity, 3000.0);
  EXPECT_DOUBLE_EQ(s.longitudinal_velocity, 6000.0);
  EXPECT_EQ(s.frames, 2);
  EXPECT_EQ(s.ascans, 8);
  EXPECT_EQ(s.samples, 100000);
  ASSERT_EQ(s.laws.size(), 9u);
  // One transmit law firing all 8 elements, one receive law per element.
  const MfmcLaw& tx = s.laws[s.transmit_law[0]];
  EXPECT_EQ(tx.element.size(), 8u);
  for (int a = 0; a < 8; ++a) {
    const MfmcLaw& rx = s.laws[s.receive_law[a]];
    ASSERT_EQ(rx.element.size(), 1u);
    EXPECT_EQ(rx.element[0], a + 1);
    EXPECT_EQ(rx.probe[0], 0);
  }
  ASSERT_EQ(s.placements.size(), 2u);
  EXPECT_DOUBLE_EQ(s.placements[1][0].position[0], 0.003);
  EXPECT_DOUBLE_EQ(s.placements[1][0].x_direction[0], 1.0);
  EXPECT_DOUBLE_EQ(s.placements[1][0].y_direction[1], 1.0);
  ASSERT_EQ(s.placement_index.size(), 16u);
  EXPECT_EQ(s.placement_index[8], 1);
  // int8 samples of frame 2, A-scan 3, first 12 samples, as h5dump shows them.
  const std::vector<float> frame = r.readFrame(0, 1);
  const float expected[] = {38, -7, -60, -77, 40, -102, 10, 126, 94, -39, -37, -102};
  for (int t = 0; t < 12; ++t) EXPECT_EQ(frame[2 * 100000 + t], expected[t]) << "sample " << t;
  EXPECT_THROW(r.readFmc(0, 0), MfmcError);  // a plane-wave transmit law is not FMC
  EXPECT_THROW(r.readFrame(0, 2), MfmcError);
}

TEST(Mfmc, RoundTripsFmcFramesWithPoses) {
  AcousticSetup setup = test::wedgeSteel();
  setup.probe.elements = 16;
  ForwardModelOptions fm;
  fm.samples = 512;
  fm.start_time = 2e-6;
  const FmcSimulator sim(setup, fm);
  const std::string path = tempPath("snake_ut_roundtrip.mfmc");
  std::vector<FmcData> frames;
  std::vector<ProbePose> poses;
  {
    MfmcWriter w(path, setup, fm.sampling_rate, fm.start_time, fm.samples, SampleFormat::kInt16);
    for (int f = 0; f < 3; ++f) {
      frames.push_back(sim.simulate({{DefectType::kSideDrilledHole, {0.001 * f, 0.01}, 1e-3, 1e-3, 1.0}}, f));
      ProbePose pose;
      pose.position = {0.1 + 0.01 * f, -0.2, 0.5};
      pose.x_direction = {0.0, 1.0, 0.0};
      pose.y_direction = {-1.0, 0.0, 0.0};
      poses.push_back(pose);
      w.append(frames.back(), pose);
    }
    EXPECT_EQ(w.frames(), 3);
    FmcData wrong(16, 16, 256, fm.sampling_rate, fm.start_time, SampleFormat::kInt16, frames[0].int16Scale());
    EXPECT_THROW(w.append(wrong, poses[0]), MfmcError);
  }
  const MfmcReader r(path);
  ASSERT_EQ(r.sequences().size(), 1u);
  const MfmcSequence& s = r.sequences()[0];
  EXPECT_EQ(s.frames, 3);
  EXPECT_EQ(s.ascans, 256);
  EXPECT_EQ(s.samples, 512);
  EXPECT_DOUBLE_EQ(s.longitudinal_velocity, 5900.0);
  EXPECT_DOUBLE_EQ(s.shear_velocity, 3230.0);
  ASSERT_EQ(r.probes().size(), 1u);
  EXPECT_DOUBLE_EQ(r.probes()[0].centre_frequency, 5e6);
  const std::vector<Point2> e = setup.elementPositions();
  EXPECT_DOUBLE_EQ(r.probes()[0].element_position[5][0], e[5].x);
  EXPECT_DOUBLE_EQ(r.probes()[0].element_position[5][2], e[5].z);
  for (int f = 0; f < 3; ++f) {
    ProbePose pose;
    const FmcData back = r.readFmc(0, f, &pose);
    ASSERT_EQ(back.txCount(), 16);
    EXPECT_DOUBLE_EQ(back.samplingRate(), fm.sampling_rate);
    EXPECT_DOUBLE_EQ(back.startTime(), fm.start_time);
    for (int tx = 0; tx < 16; tx += 5)
      for (int rx = 0; rx < 16; rx += 3)
        for (int t = 0; t < 512; t += 7) ASSERT_FLOAT_EQ(back.sample(tx, rx, t), frames[f].sample(tx, rx, t));
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(pose.position[k], poses[f].position[k]);
      EXPECT_DOUBLE_EQ(pose.x_direction[k], poses[f].x_direction[k]);
      EXPECT_DOUBLE_EQ(pose.y_direction[k], poses[f].y_direction[k]);
    }
  }
  std::remove(path.c_str());
}

TEST(Mfmc, FloatFramesAndErrors) {
  AcousticSetup setup = test::contactSteel();
  setup.probe.elements = 4;
  const std::string path = tempPath("snake_ut_float.mfmc");
  FmcData f(4, 4, 32, 50e6, 0.0, SampleFormat::kFloat32);
  for (int i = 0; i < 4 * 4 * 32; ++i) f.floatData()[i] = 0.25f * i - 3.0f;
  {
    MfmcWriter w(path, setup, 50e6, 0.0, 32, SampleFormat::kFloat32);
    w.append(f, ProbePose{});
  }
  const MfmcReader r(path);
  const FmcData back = r.readFmc(0, 0);
  for (int i = 0; i < 4 * 4 * 32; ++i) ASSERT_EQ(back.floatData()[i], f.floatData()[i]);
  std::remove(path.c_str());
  EXPECT_THROW(MfmcReader("/nonexistent/file.mfmc"), MfmcError);
  const std::string not_mfmc = tempPath("snake_ut_not.mfmc");
  std::ofstream(not_mfmc) << "plain text";
  EXPECT_THROW(MfmcReader{not_mfmc}, MfmcError);
  std::remove(not_mfmc.c_str());
}
