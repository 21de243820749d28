// MFMC reader on files written by h5py (test/mfmc_h5py.py), h5py reading our writer's files, and writer/reader
// round trips of FMC frames with probe poses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "snake_ut/forward_model.h"
#include "snake_ut/mfmc.h"
#include "test_helpers.h"

using namespace snake_ut;

namespace {

std::string tempPath(const std::string& name) {
  return (testing::TempDir().empty() ? std::string("/tmp/") : testing::TempDir()) + name;
}

// The test contract of test/mfmc_h5py.py (its docstring): raw sample of frame f, transmit element i, receive
// element j, time sample t; and probe placement b.
int h5pyPattern(int f, int i, int j, int t) { return (31 * f + 7 * i + 3 * j + t) % 201 - 100; }

ProbePose h5pyPlacement(int b) {
  const double a = 0.1 * b;
  ProbePose p;
  p.position = {0.01 * b, -0.02, 0.3 + 0.001 * b};
  p.x_direction = {std::cos(a), std::sin(a), 0.0};
  p.y_direction = {-std::sin(a), std::cos(a), 0.0};
  return p;
}

void expectPose(const ProbePose& got, const ProbePose& want, const std::string& what) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(got.position[k], want.position[k], 1e-15) << what;
    EXPECT_NEAR(got.x_direction[k], want.x_direction[k], 1e-15) << what;
    EXPECT_NEAR(got.y_direction[k], want.y_direction[k], 1e-15) << what;
  }
}

}  // namespace

// Files written by h5py (test/mfmc_h5py.py) follow the layout of Bristol's example file: (1,) attributes, float
// placement indices and element shapes, variable-length strings, scalar ELEMENT datasets in one-element laws,
// gzip-compressed int8 samples, USER_ items and an untyped group beside the MFMC groups.
TEST(Mfmc, ReadsPlaneWaveFileWrittenByH5py) {
  const std::string path = test::dataPath("h5py_plane.mfmc");
  const int n = 8, nt = 2000;
  const double pitch = 1e-3, c_l = 6000.0, steer = 10.0 * M_PI / 180.0;
  const test::CommandResult w = test::runMfmcH5py(
      "write " + path +
      " --layout plane --content pattern --elements 8 --pitch 1e-3 --width 0.8e-3 --frames 2 --samples 2000"
      " --time-step 1e-8 --c-l 6000 --c-s 3000 --steer-deg 10");
  ASSERT_EQ(w.code, 0) << w.output;
  const MfmcReader r(path);
  EXPECT_EQ(r.version(), "2.0.0");
  ASSERT_EQ(r.probes().size(), 1u);
  const MfmcProbe& p = r.probes()[0];
  EXPECT_DOUBLE_EQ(p.centre_frequency, 5e6);
  ASSERT_EQ(p.element_position.size(), 8u);
  ASSERT_EQ(p.element_major.size(), 8u);
  ASSERT_EQ(p.element_minor.size(), 8u);
  ASSERT_EQ(p.element_shape.size(), 8u);
  for (int e = 0; e < n; ++e) {
    EXPECT_NEAR(p.element_position[e][0], (e - 3.5) * pitch, 1e-15) << e;
    EXPECT_DOUBLE_EQ(p.element_major[e][1], 0.005);
    EXPECT_DOUBLE_EQ(p.element_minor[e][0], 0.0004);
    EXPECT_EQ(p.element_shape[e], 1.0);
  }
  ASSERT_EQ(r.sequences().size(), 1u);
  const MfmcSequence& s = r.sequences()[0];
  EXPECT_DOUBLE_EQ(s.time_step, 1e-8);
  EXPECT_DOUBLE_EQ(s.start_time, 0.0);
  EXPECT_DOUBLE_EQ(s.shear_velocity, 3000.0);
  EXPECT_DOUBLE_EQ(s.longitudinal_velocity, c_l);
  EXPECT_EQ(s.frames, 2);
  EXPECT_EQ(s.ascans, n);
  EXPECT_EQ(s.samples, nt);
  ASSERT_EQ(s.laws.size(), 9u);
  // One transmit law firing all 8 elements with plane-wave delays, one receive law per element.
  const MfmcLaw& tx = s.laws[s.transmit_law[0]];
  ASSERT_EQ(tx.element.size(), 8u);
  ASSERT_EQ(tx.probe.size(), 8u);
  ASSERT_EQ(tx.delay.size(), 8u);
  for (int k = 0; k < n; ++k) {
    EXPECT_EQ(tx.element[k], k + 1);
    EXPECT_EQ(tx.probe[k], 0);
    EXPECT_NEAR(tx.delay[k], (k - 3.5) * pitch * std::sin(steer) / c_l, 1e-20);
  }
  for (int a = 0; a < n; ++a) {
    EXPECT_EQ(s.transmit_law[a], s.transmit_law[0]);
    const MfmcLaw& rx = s.laws[s.receive_law[a]];
    ASSERT_EQ(rx.element.size(), 1u);
    EXPECT_EQ(rx.element[0], a + 1);
    ASSERT_EQ(rx.probe.size(), 1u);
    EXPECT_EQ(rx.probe[0], 0);
    EXPECT_TRUE(rx.delay.empty());
  }
  EXPECT_EQ(s.probe_list, std::vector<int>{0});
  ASSERT_EQ(s.placements.size(), 2u);
  for (int b = 0; b < 2; ++b) {
    ASSERT_EQ(s.placements[b].size(), 1u);
    expectPose(s.placements[b][0], h5pyPlacement(b), "placement " + std::to_string(b));
  }
  ASSERT_EQ(s.placement_index.size(), 16u);
  for (int a = 0; a < 16; ++a) EXPECT_EQ(s.placement_index[a], a / n) << a;
  for (int f = 0; f < 2; ++f) {
    const std::vector<float> frame = r.readFrame(0, f);
    ASSERT_EQ(frame.size(), static_cast<std::size_t>(n) * nt);
    for (int a = 0; a < n; ++a)
      for (int t = 0; t < nt; ++t)
        ASSERT_EQ(frame[static_cast<std::size_t>(a) * nt + t], h5pyPattern(f, 0, a, t)) << f << " " << a << " " << t;
  }
  EXPECT_THROW(r.readFmc(0, 0), MfmcError);  // a plane-wave transmit law is not FMC
  EXPECT_THROW(r.readFrame(0, 2), MfmcError);
  std::remove(path.c_str());
}

// FMC written by h5py in the other A-scan order (receiver-major), with float ELEMENT indices, fixed-length LAW
// TYPE strings, int16 samples and frame f at placement N_F - 1 - f: readFmc follows the laws and the placement
// index, not the storage order.
TEST(Mfmc, ReadsFmcFileWrittenByH5py) {
  const std::string path = test::dataPath("h5py_fmc.mfmc");
  const int n = 6, nf = 3, nt = 64;
  const test::CommandResult w = test::runMfmcH5py("write " + path + " --layout fmc --content pattern --elements 6" +
                                                  " --frames 3 --samples 64 --time-step 2e-8 --start-time 1e-6");
  ASSERT_EQ(w.code, 0) << w.output;
  const MfmcReader r(path);
  ASSERT_EQ(r.sequences().size(), 1u);
  const MfmcSequence& s = r.sequences()[0];
  EXPECT_EQ(s.ascans, n * n);
  EXPECT_EQ(s.laws.size(), static_cast<std::size_t>(n));
  ASSERT_EQ(s.placements.size(), static_cast<std::size_t>(nf));
  for (int f = 0; f < nf; ++f) {
    ProbePose pose;
    const FmcData back = r.readFmc(0, f, &pose);
    ASSERT_EQ(back.txCount(), n);
    ASSERT_EQ(back.rxCount(), n);
    ASSERT_EQ(back.sampleCount(), nt);
    EXPECT_DOUBLE_EQ(back.samplingRate(), 5e7);
    EXPECT_DOUBLE_EQ(back.startTime(), 1e-6);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int t = 0; t < nt; ++t)
          ASSERT_EQ(back.sample(i, j, t), h5pyPattern(f, i, j, t)) << f << " " << i << " " << j << " " << t;
    expectPose(pose, h5pyPlacement(nf - 1 - f), "frame " + std::to_string(f));
  }
  std::remove(path.c_str());
}

// Every way of writing an MFMC file that the specification (2.0.0b) allows or that real writers use, written by
// h5py (an independent writer), is read with the same content: the pattern of each (transmitter, receiver) pair
// and each frame's placement. Before the reader searched the whole file by TYPE, nested groups, laws outside the
// sequence and a root without TYPE were refused; before it read fixed-length strings unconverted, a
// null-terminated TYPE that fills its size (MATLAB, C writers) read one character short; a half matrix was
// refused as "not N x N" and imaged by the slow general path.
struct MfmcVariant {
  const char* name;     ///< test name suffix
  const char* options;  ///< mfmc_h5py.py write options beyond the common ones
  bool half;            ///< half-matrix layout
};

class MfmcH5pyVariant : public testing::TestWithParam<MfmcVariant> {};

TEST_P(MfmcH5pyVariant, ReadsTheSameContent) {
  const MfmcVariant v = GetParam();
  const std::string path = test::dataPath(std::string("h5py_variant_") + v.name + ".mfmc");
  const int n = 5, nf = 2, nt = 48;
  const test::CommandResult w = test::runMfmcH5py("write " + path + " --content pattern --elements 5 --frames 2" +
                                                  " --samples 48 --time-step 2e-8 " + v.options);
  ASSERT_EQ(w.code, 0) << w.output;
  const MfmcReader r(path);
  ASSERT_EQ(r.probes().size(), 1u);
  ASSERT_EQ(r.sequences().size(), 1u);
  EXPECT_EQ(r.version(), "2.0.0");
  const MfmcSequence& s = r.sequences()[0];
  EXPECT_EQ(s.ascans, v.half ? n * (n + 1) / 2 : n * n);
  EXPECT_EQ(s.laws.size(), static_cast<std::size_t>(n));
  EXPECT_DOUBLE_EQ(s.time_step, 2e-8);
  EXPECT_DOUBLE_EQ(s.longitudinal_velocity, 6000.0);
  EXPECT_DOUBLE_EQ(r.probes()[0].centre_frequency, 5e6);
  const MfmcFmcLayout& layout = r.fmcLayout(0);
  EXPECT_EQ(layout.matrix, v.half ? FmcMatrix::kHalf : FmcMatrix::kFull) << layout.describe();
  EXPECT_EQ(layout.elements, n);
  // The stored (transmitter, receiver) of each A-scan, from the script's layout (its docstring).
  std::vector<std::pair<int, int>> stored;
  if (v.half) {
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j)
        stored.emplace_back(stored.size() % 2 == 0 ? std::make_pair(i, j) : std::make_pair(j, i));
  }
  for (int f = 0; f < nf; ++f) {
    ProbePose pose;
    const FmcData back = r.readFmc(0, f, &pose);
    ASSERT_EQ(back.txCount(), n);
    ASSERT_EQ(back.rxCount(), n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        // Full: the pattern of (i, j). Half: the pattern of the one A-scan that holds {i, j}, as stored.
        int ti = i, tj = j;
        if (v.half) {
          for (const auto& [a, b] : stored)
            if ((a == i && b == j) || (a == j && b == i)) ti = a, tj = b;
        }
        for (int t = 0; t < nt; ++t)
          ASSERT_EQ(back.sample(i, j, t), h5pyPattern(f, ti, tj, t)) << v.name << " " << f << " " << i << " " << j;
      }
    expectPose(pose, h5pyPlacement(nf - 1 - f), "frame " + std::to_string(f));
  }
  std::remove(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, MfmcH5pyVariant,
    testing::Values(MfmcVariant{"vlen_strings", "--layout fmc --strings vlen", false},
                    MfmcVariant{"nullpad_strings", "--layout fmc --strings fixed-nullpad", false},
                    MfmcVariant{"nullterm_strings", "--layout fmc --strings fixed-nullterm", false},
                    MfmcVariant{"spacepad_strings", "--layout fmc --strings fixed-spacepad", false},
                    MfmcVariant{"scalar_attributes_integer_indices", "--layout fmc --scalar-attrs --int-indices",
                                false},
                    MfmcVariant{"float_indices", "--layout fmc", false},
                    MfmcVariant{"nested_groups_separate_laws", "--layout fmc --nested", false},
                    MfmcVariant{"no_root_type", "--layout fmc --no-root-type", false},
                    MfmcVariant{"everything_at_once",
                                "--layout half --nested --no-root-type --strings fixed-nullterm --scalar-attrs", true},
                    MfmcVariant{"half_matrix", "--layout half", true},
                    MfmcVariant{"half_matrix_nested", "--layout half --nested --int-indices", true}),
    [](const testing::TestParamInfo<MfmcVariant>& info) { return std::string(info.param.name); });

// Laws that do not form a matrix are named, not mis-imaged; a reference to a group of the wrong TYPE is refused
// naming it; the root's TYPE, when present, must be MFMC.
TEST(Mfmc, RefusesWhatIsNotFmcNamingWhy) {
  const std::string path = test::dataPath("h5py_broken.mfmc");
  const auto write = [&](const std::string& options, const std::string& edit) {
    test::CommandResult w =
        test::runMfmcH5py("write " + path + " --content pattern --elements 4 --frames 1" + " --samples 16 " + options);
    if (w.code != 0 || edit.empty()) return w;
    const std::string script = path + ".edit.py";  // the edit, by h5py, on the file just written
    std::ofstream(script) << "import sys\nimport h5py\nh = h5py.File(sys.argv[1], 'r+')\n" << edit << "\nh.close()\n";
    w = test::runCommand(std::string(SNAKE_UT_PYTHON) + " " + script + " " + path, path + ".edit.log");
    std::remove(script.c_str());
    return w;
  };
  // A-scan 1 (transmitter 2, receiver 1; receiver-major) given receiver 2: (2, 2) twice, (2, 1) missing.
  ASSERT_EQ(write("--layout fmc",
                  "s = h['SEQUENCE<1>']\nr = s['RECEIVE_LAW'][()]\nr[1] = r[4]\ndel s['RECEIVE_LAW']\n"
                  "s.create_dataset('RECEIVE_LAW', data=r, dtype=h5py.ref_dtype)")
                .code,
            0);
  {
    const MfmcReader r(path);
    EXPECT_EQ(r.fmcLayout(0).matrix, FmcMatrix::kNone);
    EXPECT_NE(r.fmcLayout(0).reason.find("both hold"), std::string::npos) << r.fmcLayout(0).reason;
    try {
      r.readFmc(0, 0);
      ADD_FAILURE() << "a repeated pair read as FMC";
    } catch (const MfmcError& e) {
      EXPECT_NE(std::string(e.what()).find("not FMC"), std::string::npos) << e.what();
    }
  }
  // A law reference that points to the PROBE group.
  ASSERT_EQ(write("--layout fmc",
                  "s = h['SEQUENCE<1>']\nr = s['TRANSMIT_LAW'][()]\nr[3] = h['PROBE<1>'].ref\n"
                  "del s['TRANSMIT_LAW']\ns.create_dataset('TRANSMIT_LAW', data=r, dtype=h5py.ref_dtype)")
                .code,
            0);
  try {
    const MfmcReader r(path);
    ADD_FAILURE() << "a law reference to a PROBE group was taken";
  } catch (const MfmcError& e) {
    EXPECT_NE(std::string(e.what()).find("TRANSMIT_LAW[3] points to /PROBE<1> of TYPE 'PROBE', expected a LAW"),
              std::string::npos)
        << e.what();
  }
  // Some A-scans left out: neither a full nor a half matrix.
  ASSERT_EQ(write("--layout fmc",
                  "s = h['SEQUENCE<1>']\nfor k in ('TRANSMIT_LAW', 'RECEIVE_LAW'):\n  r = s[k][()][:12]\n  del s[k]\n"
                  "  s.create_dataset(k, data=r, dtype=h5py.ref_dtype)\nd = s['MFMC_DATA'][()][:, :12, :]\n"
                  "del s['MFMC_DATA']\ns['MFMC_DATA'] = d")
                .code,
            0);
  {
    const MfmcReader r(path);
    EXPECT_NE(r.fmcLayout(0).reason.find("12 A-scans for 4 elements: neither a full (16) nor a half (10) matrix"),
              std::string::npos)
        << r.fmcLayout(0).reason;
  }
  // A root TYPE that is not MFMC.
  ASSERT_EQ(write("--layout fmc", "h.attrs['TYPE'] = 'SOMETHING'").code, 0);
  try {
    const MfmcReader r(path);
    ADD_FAILURE() << "a root TYPE other than MFMC was taken";
  } catch (const MfmcError& e) {
    EXPECT_NE(std::string(e.what()).find("the root's TYPE is 'SOMETHING'"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

// Our writer's files read by h5py: test/mfmc_h5py.py checks the layout against the specification and the samples,
// poses and TFM images against the test pattern.
TEST(Mfmc, H5pyReadsFilesOfOurWriter) {
  AcousticSetup setup = test::contactSteel();
  setup.probe.elements = 4;
  const int nt = 40;
  const double fs = 50e6, t0 = 2e-6;
  const auto write = [&](const std::string& path, const std::vector<int>& frame_order) {
    MfmcWriter w(path, setup, fs, t0, nt, SampleFormat::kInt16);
    for (int f : frame_order) {
      FmcData d(4, 4, nt, fs, t0, SampleFormat::kInt16, 1e-3);
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
          for (int t = 0; t < nt; ++t) d.int16Data()[d.index(i, j, t)] = static_cast<int16_t>(h5pyPattern(f, i, j, t));
      w.append(d, h5pyPlacement(f));
    }
    for (int k = 0; k < 2; ++k) {
      TfmImage image;
      image.grid = ImagingGrid{-0.002, 0.003, 0.010, 0.014, 6, 5};
      image.amplitude.resize(image.grid.pixels());
      for (int iz = 0; iz < 5; ++iz)
        for (int ix = 0; ix < 6; ++ix) image.amplitude[iz * 6 + ix] = static_cast<float>(k + 0.01 * iz + 0.001 * ix);
      MfmcImageRecord record;
      record.frame = k;
      record.scan_point = 10 + k;
      record.stamp = 1.7e9 + k;
      record.pose_valid = k % 2 == 0;
      record.pose = h5pyPlacement(k);
      record.coupled = true;
      record.front_wall_db = -3.0;
      w.appendImage(image, record, 5900.0, "contact", "LL");
    }
  };
  const std::string expected = " --elements 4 --pitch 0.6e-3 --frames 3 --samples 40 --time-step 2e-8" +  // 3 frames
                               std::string(" --start-time 2e-6 --frequency 5e6 --c-l 5900 --c-s 3230") +
                               " --images 2 --image-size 5,6";
  const std::string path = test::dataPath("ours_for_h5py.mfmc");
  write(path, {0, 1, 2});
  const test::CommandResult ok = test::runMfmcH5py("check " + path + expected);
  std::cout << ok.output;
  EXPECT_EQ(ok.code, 0) << ok.output;
  // The check can fail: with frames 1 and 2 stored in each other's place the samples and poses are wrong.
  const std::string swapped = test::dataPath("ours_for_h5py_swapped.mfmc");
  write(swapped, {0, 2, 1});
  const test::CommandResult bad = test::runMfmcH5py("check " + swapped + expected);
  EXPECT_EQ(bad.code, 1) << bad.output;
  EXPECT_NE(bad.output.find("MFMC_DATA frame 1"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("PROBE_POSITION of frame 1"), std::string::npos) << bad.output;
  std::remove(path.c_str());
  std::remove(swapped.c_str());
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
