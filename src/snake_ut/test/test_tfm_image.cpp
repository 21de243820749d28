// tfm_image command-line program: synthetic SDH MFMC (peak, attributes, PNG), files written by h5py, bad inputs.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "snake_ut/forward_model.h"
#include "snake_ut/image_analysis.h"
#include "snake_ut/mfmc.h"
#include "test_helpers.h"

#include <unistd.h>

namespace snake_ut {
namespace {

std::string tempPath(const std::string& name) {
  // The process id in the name: two runs of the suite at once (a clean-clone CI beside a stress run) must not
  // share, and delete, each other's files.
  return (testing::TempDir().empty() ? std::string("/tmp/") : testing::TempDir()) + std::to_string(::getpid()) + "_" +
         name;
}

using RunResult = test::CommandResult;

// Runs tfm_image with the arguments; returns its exit code and output.
RunResult runTool(const std::string& args) {
  return test::runCommand(std::string(TFM_IMAGE_EXE) + " " + args, tempPath("tfm_image_test.log"));
}

struct H5Image {
  int nx = 0, nz = 0;
  std::vector<float> data;
  double x0 = 0, z0 = 0, dx = 0, dz = 0, velocity = 0;
  int frame = -1;
};

double readAttr(hid_t ds, const char* name) {
  double v = std::nan("");
  const hid_t a = H5Aopen(ds, name, H5P_DEFAULT);
  if (a >= 0) {
    H5Aread(a, H5T_NATIVE_DOUBLE, &v);
    H5Aclose(a);
  }
  return v;
}

bool readImage(const std::string& path, const char* dataset, H5Image* out) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return false;
  const hid_t ds = H5Dopen2(f, dataset, H5P_DEFAULT);
  bool ok = ds >= 0;
  if (ok) {
    const hid_t space = H5Dget_space(ds);
    hsize_t dims[2] = {0, 0};
    ok = H5Sget_simple_extent_ndims(space) == 2 && H5Sget_simple_extent_dims(space, dims, nullptr) == 2;
    H5Sclose(space);
    const hid_t type = H5Dget_type(ds);
    ok = ok && H5Tget_class(type) == H5T_FLOAT && H5Tget_size(type) == 4;
    H5Tclose(type);
    if (ok) {
      out->nz = static_cast<int>(dims[0]);
      out->nx = static_cast<int>(dims[1]);
      out->data.resize(dims[0] * dims[1]);
      ok = H5Dread(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, out->data.data()) >= 0;
      out->x0 = readAttr(ds, "x0");
      out->z0 = readAttr(ds, "z0");
      out->dx = readAttr(ds, "dx");
      out->dz = readAttr(ds, "dz");
      out->velocity = readAttr(ds, "velocity");
      out->frame = static_cast<int>(readAttr(ds, "frame"));
    }
    H5Dclose(ds);
  }
  H5Fclose(f);
  return ok;
}

// Width and height from the PNG header (0, 0 when the file is not a PNG).
std::array<int, 2> pngSize(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[24] = {0};
  in.read(reinterpret_cast<char*>(h), 24);
  if (!in || h[1] != 'P' || h[2] != 'N' || h[3] != 'G') return {0, 0};
  auto be = [&](int o) { return (h[o] << 24) | (h[o + 1] << 16) | (h[o + 2] << 8) | h[o + 3]; };
  return {be(16), be(20)};
}

// Exit code, stdout and stderr of one run, kept apart.
struct SplitResult {
  int code = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::remove(path.c_str());
  return s;
}

SplitResult runSplit(const std::string& args) {
  const std::string o = tempPath("tfm_image_split.out"), e = tempPath("tfm_image_split.err");
  const int status = std::system((std::string(TFM_IMAGE_EXE) + " " + args + " > " + o + " 2> " + e).c_str());
  SplitResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

// The last non-empty line of @p s.
std::string lastLine(const std::string& s) {
  std::size_t end = s.find_last_not_of('\n');
  if (end == std::string::npos) return "";
  const std::size_t begin = s.rfind('\n', end);
  return s.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

// String attribute @p name of dataset @p dataset ("" when absent or not a string).
std::string readStringAttr(const std::string& path, const char* dataset, const char* name) {
  std::string out;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return out;
  const hid_t ds = H5Dopen2(f, dataset, H5P_DEFAULT);
  const hid_t a = ds >= 0 ? H5Aopen(ds, name, H5P_DEFAULT) : -1;
  if (a >= 0) {
    const hid_t type = H5Aget_type(a);
    if (H5Tget_class(type) == H5T_STRING) {
      if (H5Tis_variable_str(type) > 0) {
        char* p = nullptr;
        if (H5Aread(a, type, &p) >= 0 && p) out = p;
        H5free_memory(p);
      } else {
        std::vector<char> buf(H5Tget_size(type) + 1, '\0');
        if (H5Aread(a, type, buf.data()) >= 0) out = buf.data();
      }
    }
    H5Tclose(type);
    H5Aclose(a);
  }
  if (ds >= 0) H5Dclose(ds);
  H5Fclose(f);
  return out;
}

// Copies MFMC file @p src to @p dst with each element position (PROBE<1>/ELEMENT_POSITION, N x 3, m) passed
// through @p edit(element index, xyz).
void copyWithPositions(const std::string& src, const std::string& dst, const std::function<void(int, double*)>& edit) {
  {
    std::ifstream in(src, std::ios::binary);
    std::ofstream(dst, std::ios::binary) << in.rdbuf();
  }
  const hid_t f = H5Fopen(dst.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0) << dst;
  const hid_t ds = H5Dopen2(f, "PROBE<1>/ELEMENT_POSITION", H5P_DEFAULT);
  ASSERT_GE(ds, 0);
  const hid_t space = H5Dget_space(ds);
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(space, dims, nullptr);
  H5Sclose(space);
  ASSERT_EQ(dims[1], 3u);
  std::vector<double> p(dims[0] * 3);
  ASSERT_GE(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), 0);
  for (hsize_t e = 0; e < dims[0]; ++e) edit(static_cast<int>(e), &p[e * 3]);
  ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), 0);
  H5Dclose(ds);
  H5Fclose(f);
}

TfmImage toImage(const H5Image& im) {
  TfmImage t;
  t.grid = ImagingGrid{im.x0, im.x0 + (im.nx - 1) * im.dx, im.z0, im.z0 + (im.nz - 1) * im.dz, im.nx, im.nz};
  t.amplitude = im.data;
  return t;
}

// Contact setup on steel, grid 10 x 10 mm around the hole (0.1 mm pixels).
const char kSetupYaml[] =
    "tfm:\n"
    "  grid: {x_min: -0.005, x_max: 0.005, z_min: 0.010, z_max: 0.020, nx: 101, nz: 101}\n"
    "  matrix: half\n"
    "  band_pass: {enabled: true, low: 1.5e6, high: 8.5e6, taper: 1.0e6}\n"
    "wave_mode: longitudinal\n"
    "couplant: {type: contact}\n"
    "specimen: {c_l: 5900.0, c_s: 3230.0, thickness: 0.040}\n";

class TfmImageTool : public testing::Test {
 protected:
  void SetUp() override {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    yaml_ = tempPath("tfm_image_setup.yaml");
    std::ofstream(yaml_) << kSetupYaml;
    mfmc_ = tempPath("tfm_image_sdh.mfmc");
    setup_ = test::contactSteel();
    setup_.probe.elements = 32;
    ForwardModelOptions fm;
    fm.samples = 1024;
    fm.noise_rms = 1e-3;
    const FmcSimulator sim(setup_, fm);
    MfmcWriter w(mfmc_, setup_, fm.sampling_rate, fm.start_time, fm.samples, SampleFormat::kInt16);
    for (int f = 0; f < 2; ++f)
      w.append(sim.simulate({{DefectType::kSideDrilledHole, {hole_x_[f], hole_z_}, 1e-3, 1e-3, 1.0}}, f), ProbePose{});
  }
  void TearDown() override {
    std::remove(yaml_.c_str());
    std::remove(mfmc_.c_str());
  }
  std::string yaml_, mfmc_;
  AcousticSetup setup_;
  const double hole_x_[2] = {0.001, -0.002};
  const double hole_z_ = 0.015;
};

TEST_F(TfmImageTool, SyntheticHoleImagedWithAttributesAndPng) {
  const std::string out = tempPath("tfm_image_sdh");
  const RunResult r = runTool("--mfmc " + mfmc_ + " --frame 1 --setup " + yaml_ + " --out " + out + " --db-range 40");
  ASSERT_EQ(r.code, 0) << r.output;
  H5Image im;
  ASSERT_TRUE(readImage(out + ".h5", "tfm", &im));
  EXPECT_EQ(im.nx, 101);
  EXPECT_EQ(im.nz, 101);
  EXPECT_NEAR(im.x0, -0.005, 1e-12);
  EXPECT_NEAR(im.z0, 0.010, 1e-12);
  EXPECT_NEAR(im.dx, 1e-4, 1e-12);
  EXPECT_NEAR(im.dz, 1e-4, 1e-12);
  EXPECT_DOUBLE_EQ(im.velocity, 5900.0);
  EXPECT_EQ(im.frame, 1);
  TfmImage t;
  t.grid.x_min = im.x0;
  t.grid.x_max = im.x0 + (im.nx - 1) * im.dx;
  t.grid.z_min = im.z0;
  t.grid.z_max = im.z0 + (im.nz - 1) * im.dz;
  t.grid.nx = im.nx;
  t.grid.nz = im.nz;
  t.amplitude = im.data;
  const ImagePeak p = findPeak(t);
  const double err = std::hypot(p.x - hole_x_[1], p.z - (hole_z_ - 0.5e-3));  // the hole's near face
  std::cout << "tfm_image SDH peak (" << p.x * 1e3 << ", " << p.z * 1e3 << ") mm, error " << err * 1e3 << " mm\n";
  EXPECT_LT(err, 0.2e-3);
  const std::array<int, 2> size = pngSize(out + ".png");
  // 600 x 600 plot plus margins (80 left, 110 right, 40 top, 70 bottom).
  EXPECT_EQ(size[0], 600 + 190);
  EXPECT_EQ(size[1], 600 + 110);
  std::remove((out + ".h5").c_str());
  std::remove((out + ".png").c_str());
}

TEST_F(TfmImageTool, AllFramesGiveOneDatasetEach) {
  const std::string out = tempPath("tfm_image_all");
  const RunResult r = runTool("--mfmc " + mfmc_ + " --all --setup " + yaml_ + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  for (int f = 0; f < 2; ++f) {
    char name[16];
    std::snprintf(name, sizeof name, "tfm_%04d", f);
    H5Image im;
    ASSERT_TRUE(readImage(out + ".h5", name, &im)) << name;
    EXPECT_EQ(im.frame, f);
    TfmImage t;
    t.grid = ImagingGrid{im.x0, im.x0 + (im.nx - 1) * im.dx, im.z0, im.z0 + (im.nz - 1) * im.dz, im.nx, im.nz};
    t.amplitude = im.data;
    EXPECT_NEAR(findPeak(t).x, hole_x_[f], 0.2e-3) << name;
    const std::string png = out + std::string(name).substr(3) + ".png";
    EXPECT_GT(pngSize(png)[0], 0) << png;
    std::remove(png.c_str());
  }
  std::remove((out + ".h5").c_str());
}

// Point-reflector files written by h5py (test/mfmc_h5py.py, independent of MfmcWriter): the plane-wave layout of
// Bristol's example file (one transmit law firing every element with steering DELAYs, int8 samples) goes through
// the transmit-law delay-and-sum, the FMC layout (receiver-major A-scans, float indices) through TfmEngine; both put
// the peak on the reflector of the requested frame with the file's SPECIMEN_VELOCITY.
TEST_F(TfmImageTool, FilesWrittenByH5pyImageTheReflector) {
  const double x_frame1 = 0.001 + 0.001, z = 0.012;  // --reflector 0.001,0.012, --reflector-step 0.001
  for (const std::string layout : {"plane", "fmc"}) {
    const std::string path = test::dataPath("h5py_" + layout + "_echo.mfmc");
    const test::CommandResult w =
        test::runMfmcH5py("write " + path + " --layout " + layout + " --content echo --elements 16 --pitch 0.6e-3" +
                          " --frames 2 --samples 1000 --time-step 1e-8 --c-l 6000 --c-s 3000 --steer-deg 30" +
                          " --reflector 0.001,0.012 --reflector-step 0.001");
    ASSERT_EQ(w.code, 0) << w.output;
    const std::string out = test::dataPath("tfm_image_h5py_" + layout);
    if (layout == "plane") {
      // The 5L64 probe file does not match the file's 16 elements: refused with a message.
      const RunResult r = runTool("--mfmc " + path + " --frame 1 --setup " + yaml_ + " --probe " +
                                  test::configPath("probe_5l64.yaml") + " --out " + out);
      EXPECT_EQ(r.code, 2) << r.output;
      EXPECT_NE(r.output.find("elements"), std::string::npos) << r.output;
    }
    const RunResult ok =
        runTool("--mfmc " + path + " --frame 1 --setup " + yaml_ + " --out " + out + " --velocity-from-file");
    ASSERT_EQ(ok.code, 0) << ok.output;
    std::cout << ok.output;
    EXPECT_NE(ok.output.find(layout == "fmc" ? "FMC (TfmEngine)" : "transmit-law delay-and-sum"), std::string::npos)
        << ok.output;
    H5Image im;
    ASSERT_TRUE(readImage(out + ".h5", "tfm", &im));
    EXPECT_DOUBLE_EQ(im.velocity, 6000.0);  // SPECIMEN_VELOCITY = [shear, longitudinal]
    EXPECT_EQ(im.frame, 1);
    TfmImage t;
    t.grid = ImagingGrid{im.x0, im.x0 + (im.nx - 1) * im.dx, im.z0, im.z0 + (im.nz - 1) * im.dz, im.nx, im.nz};
    t.amplitude = im.data;
    for (float v : im.data) ASSERT_TRUE(std::isfinite(v));
    const ImagePeak p = findPeak(t);
    const double err = std::hypot(p.x - x_frame1, p.z - z);
    std::cout << layout << ": peak (" << p.x * 1e3 << ", " << p.z * 1e3 << ") mm, error " << err * 1e3 << " mm\n";
    EXPECT_LT(err, 0.1e-3) << layout;  // without the DELAYs or with the YAML's 5900 m/s: 0.2-0.3 mm
    EXPECT_GT(pngSize(out + ".png")[0], 0);
    std::remove((out + ".h5").c_str());
    std::remove((out + ".png").c_str());
    std::remove(path.c_str());
  }
}

// A half-matrix capture (N (N + 1) / 2 A-scans, what instruments record to halve the data) takes the fast engine
// through reciprocity and gives the full matrix's image; so does a spec-valid file with nested groups, laws in a
// group of their own and no root TYPE. Before the reader's fix the half matrix went silently to the slow
// delay-and-sum and the nested file was refused ("has no SEQUENCE group").
TEST_F(TfmImageTool, HalfMatrixAndNestedFilesImageLikeTheFullMatrix) {
  const std::string common =
      " --content echo --elements 16 --pitch 0.6e-3 --frames 1 --samples 1000 --time-step 1e-8 --c-l 6000"
      " --c-s 3000 --reflector 0.001,0.012";
  std::vector<float> reference;
  for (const std::string variant : {"--layout fmc", "--layout half", "--layout half --nested --no-root-type"}) {
    const std::string path = test::dataPath("h5py_matrix.mfmc");
    const test::CommandResult w = test::runMfmcH5py("write " + path + " " + variant + common);
    ASSERT_EQ(w.code, 0) << w.output;
    const std::string out = test::dataPath("tfm_image_matrix");
    const SplitResult r = runSplit("--mfmc " + path + " --setup " + yaml_ + " --out " + out + " --velocity-from-file");
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    const std::string summary = lastLine(r.out);
    EXPECT_NE(summary.find("FMC (TfmEngine)"), std::string::npos) << variant << ": " << summary;
    const bool half = variant.find("half") != std::string::npos;
    EXPECT_NE(summary.find(half ? "half matrix (16 x (16 + 1) / 2 A-scans, completed by reciprocity"
                                : "full matrix (16 x 16 A-scans)"),
              std::string::npos)
        << variant << ": " << summary;
    H5Image im;
    ASSERT_TRUE(readImage(out + ".h5", "tfm", &im));
    if (reference.empty()) {
      reference = im.data;
      const ImagePeak p = findPeak(toImage(im));
      EXPECT_LT(std::hypot(p.x - 0.001, p.z - 0.012), 0.1e-3);
    } else {
      ASSERT_EQ(im.data.size(), reference.size());
      float peak = 0.0f, diff = 0.0f;
      for (std::size_t k = 0; k < reference.size(); ++k) {
        peak = std::max(peak, reference[k]);
        diff = std::max(diff, std::fabs(im.data[k] - reference[k]));
      }
      EXPECT_LT(diff, 1e-5f * peak) << variant << ": differs from the full matrix's image by " << diff / peak;
    }
    std::remove((out + ".h5").c_str());
    std::remove((out + ".png").c_str());
    std::remove(path.c_str());
  }
}

// The end-to-end benchmark (make bench-tfm-image) runs and reports its figures: kept working by the suite, its
// timings are not judged here.
TEST(TfmImageBench, RunsAndReportsItsFigures) {
  const std::string json = test::dataPath("bench_tfm_image_smoke.json");
  const test::CommandResult r =
      test::runCommand(std::string(SNAKE_UT_PYTHON) + " " + SNAKE_UT_BENCH_TFM_IMAGE + " --tfm-image " + TFM_IMAGE_EXE +
                           " --elements 8 --samples 400" + " --frames 2 --repeats 1 --out " + json,
                       test::dataPath("bench_tfm_image_smoke.log"));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string text = slurp(json);
  for (const char* k : {"\"full_fixed_cost_s\"", "\"full_per_frame_s\"", "\"half_fixed_cost_s\"",
                        "\"half_per_frame_s\"", "\"half_over_full_per_frame\""})
    EXPECT_NE(text.find(k), std::string::npos) << k << " missing in\n" << text;
  EXPECT_NE(text.find("half matrix"), std::string::npos) << text;
  std::remove(json.c_str());
}

TEST_F(TfmImageTool, BadInputsExitWithCodeTwoAndAMessage) {
  const std::string out = tempPath("tfm_image_bad");
  struct Case {
    std::string args, expect;
  };
  const std::string bad_key = tempPath("tfm_image_bad_key.yaml");
  std::ofstream(bad_key) << "tfm:\n  grid: {x_min: -0.005, x_max: 0.005, z_min: 0.01, z_max: 0.02, nx: 11, nz: 11}\n"
                            "  thread: 2\n";
  const std::string bad_value = tempPath("tfm_image_bad_value.yaml");
  std::ofstream(bad_value) << "tfm:\n  grid: {nx: -3}\n";
  const std::string not_yaml = tempPath("tfm_image_not_yaml.yaml");
  std::ofstream(not_yaml) << "tfm: [unclosed\n";
  const std::string not_mfmc = tempPath("tfm_image_not.mfmc");
  std::ofstream(not_mfmc) << "not an HDF5 file";
  // An MFMC whose sequence lost its TRANSMIT_LAW / RECEIVE_LAW datasets.
  const std::string no_laws = tempPath("tfm_image_no_laws.mfmc");
  {
    std::ifstream src(mfmc_, std::ios::binary);
    std::ofstream(no_laws, std::ios::binary) << src.rdbuf();
    const hid_t f = H5Fopen(no_laws.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    bool deleted = false;
    H5Literate(
        f, H5_INDEX_NAME, H5_ITER_NATIVE, nullptr,
        [](hid_t g, const char* name, const H5L_info_t*, void* op) -> herr_t {
          const std::string seq = std::string(name) + "/TRANSMIT_LAW";
          if (H5Lexists(g, seq.c_str(), H5P_DEFAULT) > 0) {
            H5Ldelete(g, seq.c_str(), H5P_DEFAULT);
            H5Ldelete(g, (std::string(name) + "/RECEIVE_LAW").c_str(), H5P_DEFAULT);
            *static_cast<bool*>(op) = true;
          }
          return 0;
        },
        &deleted);
    H5Fclose(f);
    ASSERT_TRUE(deleted);
  }
  const std::string base = " --setup " + yaml_ + " --out " + out;
  const std::vector<Case> cases = {
      {"--mfmc /nonexistent/x.mfmc" + base, "not found"},
      {"--mfmc " + mfmc_ + " --frame 2" + base, "out of range"},
      {"--mfmc " + mfmc_ + " --frame -1" + base, "--frame"},
      {"--mfmc " + mfmc_ + " --frame abc" + base, "not a number"},
      {"--mfmc " + mfmc_ + " --setup " + bad_key + " --out " + out, "tfm.thread"},
      {"--mfmc " + mfmc_ + " --setup " + bad_value + " --out " + out, "tfm.grid"},
      {"--mfmc " + mfmc_ + " --setup " + not_yaml + " --out " + out, "YAML"},
      {"--mfmc " + mfmc_ + " --setup /nonexistent.yaml --out " + out, "not found"},
      {"--mfmc " + not_mfmc + base, "MFMC"},
      {"--mfmc " + no_laws + base, "LAW"},
      {"--mfmc " + mfmc_ + base + " --grid 1,2,3", "--grid"},
      {"--mfmc " + mfmc_ + base + " --db-range 0", "--db-range"},
      {"--mfmc " + mfmc_ + base + " --grid -0.005,0.005,0.010,0.020,8000,8000", "pixel limit"},
      {"--mfmc " + mfmc_ + base + " --bogus", "unknown option"},
      {"--mfmc " + mfmc_ + " --setup " + yaml_, "--out"},
      {"--mfmc " + mfmc_ + base + " --probe /nonexistent.yaml", "not found"},
      {"--mfmc " + mfmc_ + " --setup " + yaml_ + " --out /nonexistent/dir/img", "cannot create"},
  };
  for (const Case& c : cases) {
    const RunResult r = runTool(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
  }
  for (const std::string& p : {bad_key, bad_value, not_yaml, not_mfmc, no_laws}) std::remove(p.c_str());
}

// --help / -h: the usage with a description on stdout, exit 0.
TEST_F(TfmImageTool, HelpPrintsTheUsageOnStdoutAndExitsZero) {
  for (const std::string flag : {"--help", "-h"}) {
    const SplitResult r = runSplit(flag);
    EXPECT_EQ(r.code, 0) << flag << "\n" << r.out << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    for (const char* s : {"usage: tfm_image", "--threads", "--interpolation", "--upsample", "--velocity", "metres",
                          "required", "optional", "tfm_contact.yaml"})
      EXPECT_NE(r.out.find(s), std::string::npos) << flag << ": no '" << s << "' in\n" << r.out;
  }
}

// The usage follows a command-line error only; a file, data or setup problem prints just its message.
TEST_F(TfmImageTool, OnlyCommandLineErrorsPrintTheUsage) {
  const std::string out = tempPath("tfm_image_usage");
  const std::string base = " --setup " + yaml_ + " --out " + out;
  for (const std::string& args : {"--mfmc /nonexistent/x.mfmc" + base, "--mfmc " + mfmc_ + " --frame 2" + base,
                                  "--mfmc " + mfmc_ + " --setup /nonexistent.yaml --out " + out}) {
    const SplitResult r = runSplit(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err.find("usage:"), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(r.err.empty());
  }
  for (const std::string& args : {"--mfmc " + mfmc_ + base + " --bogus", "--mfmc " + mfmc_ + base + " --frame abc",
                                  "--mfmc " + mfmc_ + " --setup " + yaml_, "--mfmc " + mfmc_ + base + " --threads"}) {
    const SplitResult r = runSplit(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.err.find("usage:"), std::string::npos) << args << "\n" << r.err;
  }
}

// --threads, --interpolation, --upsample, --velocity reach the engine and the summary; bad values name the option.
TEST_F(TfmImageTool, EngineOptionsAndVelocityFromTheCommandLine) {
  const std::string out = tempPath("tfm_image_opts");
  const std::string base = "--mfmc " + mfmc_ + " --frame 1 --setup " + yaml_ + " --out " + out;
  SplitResult r = runSplit(base + " --threads 2 --interpolation linear --upsample 1");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::string summary = lastLine(r.out);
  for (const char* s : {"threads 2", "interpolation linear", "upsample x1", "5900 m/s (setup)"})
    EXPECT_NE(summary.find(s), std::string::npos) << "no '" << s << "' in " << summary;
  H5Image im;
  ASSERT_TRUE(readImage(out + ".h5", "tfm", &im));
  ImagePeak p = findPeak(toImage(im));
  EXPECT_LT(std::hypot(p.x - hole_x_[1], p.z - (hole_z_ - 0.5e-3)), 0.2e-3);
  r = runSplit(base + " --velocity 6200 --upsample 4 --threads 1");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  summary = lastLine(r.out);
  for (const char* s : {"threads 1", "interpolation nearest", "upsample x4", "6200 m/s (--velocity)"})
    EXPECT_NE(summary.find(s), std::string::npos) << "no '" << s << "' in " << summary;
  ASSERT_TRUE(readImage(out + ".h5", "tfm", &im));
  EXPECT_DOUBLE_EQ(im.velocity, 6200.0);
  EXPECT_EQ(readStringAttr(out + ".h5", "tfm", "velocity_source"), "--velocity");
  // A faster part: the hole's echo is imaged deeper by the velocity ratio.
  p = findPeak(toImage(im));
  EXPECT_NEAR(p.z, (hole_z_ - 0.5e-3) * 6200.0 / 5900.0, 0.3e-3);
  struct Case {
    std::string args, expect;
  };
  for (const Case& c : std::vector<Case>{{" --threads -1", "--threads"},
                                         {" --threads two", "--threads"},
                                         {" --threads 100000", "--threads"},
                                         {" --interpolation cubic", "--interpolation"},
                                         {" --upsample 0", "--upsample"},
                                         {" --upsample 9", "--upsample"},
                                         {" --upsample 1.5", "--upsample"},
                                         {" --velocity 0", "--velocity"},
                                         {" --velocity -5900", "--velocity"},
                                         {" --velocity 1e7", "--velocity"},
                                         {" --velocity fast", "--velocity"},
                                         {" --velocity 5900 --velocity-from-file", "--velocity"}}) {
    r = runSplit(base + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
  }
  std::remove((out + ".h5").c_str());
  std::remove((out + ".png").c_str());
}

// --grid is in metres like the YAML and the HDF5 attributes; values that look like millimetres are refused.
TEST_F(TfmImageTool, GridIsInMetres) {
  const std::string out = tempPath("tfm_image_grid");
  const std::string base = "--mfmc " + mfmc_ + " --frame 1 --setup " + yaml_ + " --out " + out;
  SplitResult r = runSplit(base + " --grid -0.004,0.004,0.011,0.019,81,81");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  H5Image im;
  ASSERT_TRUE(readImage(out + ".h5", "tfm", &im));
  EXPECT_NEAR(im.x0, -0.004, 1e-12);
  EXPECT_NEAR(im.z0, 0.011, 1e-12);
  EXPECT_NEAR(im.dx, 1e-4, 1e-12);
  EXPECT_EQ(im.nx, 81);
  const ImagePeak p = findPeak(toImage(im));
  EXPECT_LT(std::hypot(p.x - hole_x_[1], p.z - (hole_z_ - 0.5e-3)), 0.2e-3);
  EXPECT_NE(lastLine(r.out).find("-0.004..0.004 m"), std::string::npos) << r.out;
  r = runSplit(base + " --grid -5,5,10,20,101,101");  // an old millimetre invocation
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--grid"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("metres"), std::string::npos) << r.err;
  std::remove((out + ".h5").c_str());
  std::remove((out + ".png").c_str());
}

// A setup without `tfm:` uses the engine's defaults (grid from --grid, else the engine's default grid).
TEST_F(TfmImageTool, SetupWithoutTfmMapUsesEngineDefaults) {
  const std::string yaml = tempPath("tfm_image_no_tfm.yaml");
  std::ofstream(yaml) << "wave_mode: longitudinal\ncouplant: {type: contact}\nspecimen: {c_l: 5900.0, c_s: 3230.0}\n";
  const std::string out = tempPath("tfm_image_no_tfm");
  const std::string base = "--mfmc " + mfmc_ + " --frame 1 --setup " + yaml + " --out " + out;
  SplitResult r = runSplit(base + " --grid -0.005,0.005,0.010,0.020,101,101");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  H5Image im;
  ASSERT_TRUE(readImage(out + ".h5", "tfm", &im));
  const ImagePeak p = findPeak(toImage(im));
  EXPECT_LT(std::hypot(p.x - hole_x_[1], p.z - (hole_z_ - 0.5e-3)), 0.2e-3);
  r = runSplit(base);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  ASSERT_TRUE(readImage(out + ".h5", "tfm", &im));
  EXPECT_EQ(im.nx, ImagingGrid{}.nx);
  EXPECT_EQ(im.nz, ImagingGrid{}.nz);
  std::remove(yaml.c_str());
  std::remove((out + ".h5").c_str());
  std::remove((out + ".png").c_str());
}

// An unknown setup key is named with the valid keys of its map.
TEST_F(TfmImageTool, UnknownSetupKeyListsTheValidKeys) {
  const std::string yaml = tempPath("tfm_image_unknown.yaml");
  const std::string base = "--mfmc " + mfmc_ + " --setup " + yaml + " --out " + tempPath("tfm_image_unknown");
  std::ofstream(yaml) << "tfm: {thread: 2}\ncouplant: {type: contact}\n";
  SplitResult r = runSplit(base);
  EXPECT_EQ(r.code, 2);
  for (const char* s : {"tfm.thread", "threads", "upsample", "interpolation", "grid"})
    EXPECT_NE(r.err.find(s), std::string::npos) << "no '" << s << "' in " << r.err;
  std::ofstream(yaml) << "couplnt: {type: contact}\n";
  r = runSplit(base);
  EXPECT_EQ(r.code, 2);
  for (const char* s : {"couplnt", "couplant", "specimen", "front_surface", "wave_mode", "tfm"})
    EXPECT_NE(r.err.find(s), std::string::npos) << "no '" << s << "' in " << r.err;
  std::remove(yaml.c_str());
}

// The shipped contact template images contact data; a wedge or immersion setup on contact data (elements flat at
// z = 0), or a contact setup on elements above the surface, is imaged with a WARNING on stderr.
TEST_F(TfmImageTool, ContactTemplateImagesContactDataAndMismatchesWarn) {
  const std::string out = tempPath("tfm_image_template");
  const std::string base = "--mfmc " + mfmc_ + " --frame 1 --out " + out;
  SplitResult r = runSplit(base + " --setup " + test::configPath("tfm_contact.yaml"));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(r.err.find("WARNING"), std::string::npos) << r.err;
  EXPECT_NE(lastLine(r.out).find("path contact"), std::string::npos) << r.out;
  H5Image im;
  ASSERT_TRUE(readImage(out + ".h5", "tfm", &im));
  EXPECT_EQ(im.nx, 401);  // the template's grid: x -20..20 mm, z 2..42 mm, 0.1 mm pixels
  EXPECT_NEAR(im.x0, -0.020, 1e-12);
  EXPECT_NEAR(im.z0, 0.002, 1e-12);
  // Above the fixture's 40 mm back wall (its echo is the brightest part of the template's grid).
  TfmImage above = toImage(im);
  const int rows = static_cast<int>(std::lround((0.030 - above.grid.z_min) / above.grid.dz())) + 1;
  above.amplitude.resize(static_cast<std::size_t>(rows) * above.grid.nx);
  above.grid.z_max = above.grid.z_min + (rows - 1) * above.grid.dz();
  above.grid.nz = rows;
  const ImagePeak p = findPeak(above);
  const double err = std::hypot(p.x - hole_x_[1], p.z - (hole_z_ - 0.5e-3));
  std::cout << "tfm_contact.yaml: peak (" << p.x * 1e3 << ", " << p.z * 1e3 << ") mm, error " << err * 1e3 << " mm\n";
  EXPECT_LT(err, 0.2e-3);
  for (const std::string t : {"wedge", "immersion"}) {
    r = runSplit(base + " --setup " + test::configPath("tfm_" + t + ".yaml"));
    EXPECT_EQ(r.code, 0) << t << "\n" << r.err;
    EXPECT_NE(r.err.find("WARNING"), std::string::npos) << t << "\n" << r.err;
    EXPECT_NE(r.err.find(t), std::string::npos) << t << "\n" << r.err;
    EXPECT_NE(lastLine(r.out).find("path " + t), std::string::npos) << r.out;
  }
  const std::string raised = tempPath("tfm_image_raised.mfmc");
  copyWithPositions(mfmc_, raised, [](int, double* p) { p[2] = -0.008; });
  r = runSplit("--mfmc " + raised + " --frame 1 --out " + out + " --setup " + yaml_);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("WARNING"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("contact"), std::string::npos) << r.err;
  std::remove(raised.c_str());
  std::remove((out + ".h5").c_str());
  std::remove((out + ".png").c_str());
}

// The summary line names path model, wave mode, velocity and its source, matrix, interpolation, upsample,
// threads, grid (m) and time.
TEST_F(TfmImageTool, SummaryLineNamesTheImagingChoices) {
  const std::string out = tempPath("tfm_image_summary");
  const SplitResult r = runSplit("--mfmc " + mfmc_ + " --setup " + yaml_ + " --out " + out + " --threads 2");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const std::string s = lastLine(r.out);
  std::cout << s << "\n";
  for (const char* k : {"FMC (TfmEngine)", "path contact", "longitudinal", "5900 m/s (setup)", "full matrix",
                        "interpolation nearest", "upsample x2", "threads 2", "x -0.005..0.005 m", "z 0.01..0.02 m",
                        "101 x 101", "(per file: setup ", "; frames: read ", " s) -> "})
    EXPECT_NE(s.find(k), std::string::npos) << "no '" << k << "' in " << s;
  std::remove((out + ".h5").c_str());
  std::remove((out + ".png").c_str());
}

// Contact mode images where the file puts the elements: all shifted by +5 mm, the reflector moves by 5 mm. Positions
// that are no uniform straight row along x are refused with the element and its deviation.
TEST_F(TfmImageTool, ElementPositionsOfTheFileAreHonoured) {
  const std::string out = tempPath("tfm_image_shift");
  const std::string shifted = tempPath("tfm_image_shifted.mfmc");
  copyWithPositions(mfmc_, shifted, [](int, double* p) { p[0] += 0.005; });
  SplitResult r = runSplit("--mfmc " + mfmc_ + " --frame 1 --setup " + yaml_ + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  H5Image im;
  ASSERT_TRUE(readImage(out + ".h5", "tfm", &im));
  const ImagePeak p0 = findPeak(toImage(im));
  r = runSplit("--mfmc " + shifted + " --frame 1 --setup " + yaml_ + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(readImage(out + ".h5", "tfm", &im));
  const ImagePeak p1 = findPeak(toImage(im));
  std::cout << "peak x " << p0.x * 1e3 << " mm, elements +5 mm: " << p1.x * 1e3 << " mm\n";
  EXPECT_NEAR(p1.x - p0.x, 0.005, im.dx + 1e-9);
  EXPECT_NEAR(p1.z, p0.z, im.dz + 1e-9);
  const double pitch = setup_.probe.pitch;
  struct Case {
    std::function<void(int, double*)> edit;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {[&](int e, double* p) { p[0] += e == 5 ? 0.1 * pitch : 0.0; }, "element 5"},
      {[&](int e, double* p) { p[1] += e == 3 ? 0.1e-3 : 0.0; }, "element 3"},
      {[&](int e, double* p) { p[2] += e == 7 ? 0.1e-3 : 0.0; }, "element 7"},
      {[&](int, double* p) { p[0] = -p[0]; }, "-x"},
  };
  const std::string bent = tempPath("tfm_image_bent.mfmc");
  for (const Case& c : cases) {
    copyWithPositions(mfmc_, bent, c.edit);
    r = runSplit("--mfmc " + bent + " --frame 1 --setup " + yaml_ + " --out " + out);
    EXPECT_EQ(r.code, 2) << c.expect << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("ELEMENT_POSITION"), std::string::npos) << r.err;
  }
  // Within 1 % of the pitch: imaged.
  copyWithPositions(mfmc_, bent, [&](int e, double* p) { p[0] += e == 5 ? 0.005 * pitch : 0.0; });
  r = runSplit("--mfmc " + bent + " --frame 1 --setup " + yaml_ + " --out " + out);
  EXPECT_EQ(r.code, 0) << r.err;
  for (const std::string& f : {shifted, bent, out + ".h5", out + ".png"}) std::remove(f.c_str());
}

// The HDF5 output says its units, axis order and what the amplitude is, and how it was imaged.
TEST_F(TfmImageTool, HdfOutputCarriesUnitsAndAxisOrder) {
  const std::string out = tempPath("tfm_image_attrs");
  for (const bool all : {false, true}) {
    const SplitResult r =
        runSplit("--mfmc " + mfmc_ + (all ? " --all" : " --frame 0") + " --setup " + yaml_ + " --out " + out);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string h5 = out + ".h5";
    for (const char* ds : all ? std::vector<const char*>{"tfm_0000", "tfm_0001"} : std::vector<const char*>{"tfm"}) {
      SCOPED_TRACE(ds);
      EXPECT_EQ(readStringAttr(h5, ds, "units_x0_z0_dx_dz"), "m");
      EXPECT_EQ(readStringAttr(h5, ds, "units_velocity"), "m/s");
      EXPECT_EQ(readStringAttr(h5, ds, "axis_order"), "z,x");
      EXPECT_EQ(readStringAttr(h5, ds, "amplitude"), "linear envelope magnitude, arbitrary units");
      EXPECT_EQ(readStringAttr(h5, ds, "path_model"), "contact");
      EXPECT_EQ(readStringAttr(h5, ds, "wave_mode"), "longitudinal");
      EXPECT_EQ(readStringAttr(h5, ds, "velocity_source"), "setup");
      EXPECT_EQ(readStringAttr(h5, ds, "method"), "fmc-tfm");
      EXPECT_EQ(readStringAttr(h5, ds, "matrix"), "full matrix (32 x 32 A-scans)");
      EXPECT_EQ(readStringAttr(h5, ds, "interpolation"), "nearest");
    }
    std::remove(h5.c_str());
  }
  for (const char* png : {".png", "_0000.png", "_0001.png"}) std::remove((out + png).c_str());
}

}  // namespace
}  // namespace snake_ut
