// TfmEngineCuda: equal to the CPU engine and to the naive reference where a CUDA device is present (64 and 128
// elements, contact and wedge, half and full matrix, nearest x2 / linear x1 / linear x2); without CUDA or a device,
// the typed error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "snake_ut/errors.h"
#include "snake_ut/forward_model.h"
#include "snake_ut/tfm.h"
#include "snake_ut/tfm_cuda.h"
#include "test_helpers.h"

using namespace snake_ut;

namespace {

AcousticSetup withElements(AcousticSetup setup, int elements) {
  setup.probe.elements = elements;
  return setup;
}

FmcData holesFmc(const AcousticSetup& setup) {
  ForwardModelOptions fm;
  fm.front_wall = false;
  fm.back_wall = false;
  fm.noise_rms = 5e-3;
  fm.gain_db = 20.0;
  return FmcSimulator(setup, fm).simulate({{DefectType::kSideDrilledHole, {0.002, 0.015}, 1e-3, 1e-3, 1.0},
                                           {DefectType::kPoint, {-0.004, 0.017}, 1e-3, 1e-3, 0.5}});
}

// max |a - b| over the image / max b.
double relativeError(const TfmImage& a, const TfmImage& b) {
  EXPECT_EQ(a.amplitude.size(), b.amplitude.size());
  double peak = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < std::min(a.amplitude.size(), b.amplitude.size()); ++i) {
    peak = std::max(peak, std::fabs(static_cast<double>(b.amplitude[i])));
    worst = std::max(worst, std::fabs(static_cast<double>(a.amplitude[i]) - b.amplitude[i]));
  }
  return peak > 0.0 ? worst / peak : worst;
}

TfmOptions smallOptions() {
  TfmOptions opt;
  opt.grid = ImagingGrid::centred(-0.001, 0.016, 0.2e-3, 37, 23);  // 851 pixels: a partial last block too
  return opt;
}

}  // namespace

TEST(TfmCuda, OptionsValidatedWithOrWithoutCuda) {
  TfmOptions opt = smallOptions();
  EXPECT_THROW(TfmEngineCuda(opt, -1), snake_common::OptionsError);
  opt.grid.nx = 0;
  EXPECT_THROW(TfmEngineCuda{opt}, snake_common::OptionsError);
}

#ifndef SNAKE_UT_HAVE_CUDA
TEST(TfmCuda, BuiltWithoutCudaIsUnavailable) {
  EXPECT_FALSE(TfmEngineCuda::available());
  const std::string reason = TfmEngineCuda::unavailableReason();
  EXPECT_NE(reason.find("without CUDA"), std::string::npos) << reason;
  TfmEngineCuda engine(smallOptions());
  const AcousticSetup setup = test::contactSteel();
  const FmcData fmc(64, 64, 256, 60e6, 0.0, SampleFormat::kFloat32);
  try {
    engine.form(fmc, setup);
    ADD_FAILURE() << "form() returned without CUDA";
  } catch (const CudaError& e) {
    EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
  }
}
#endif

TEST(TfmCuda, NoDeviceGivesCudaError) {
  if (TfmEngineCuda::available()) GTEST_SKIP() << "a CUDA device is present (EqualsCpuEngineAndReference runs)";
  const std::string reason = TfmEngineCuda::unavailableReason();
  EXPECT_FALSE(reason.empty());
  std::cout << "CUDA backend unavailable: " << reason << "\n";
  TfmEngineCuda engine(smallOptions());
  const FmcData fmc(64, 64, 256, 60e6, 0.0, SampleFormat::kFloat32);
  EXPECT_THROW(engine.form(fmc, test::contactSteel()), CudaError);
  EXPECT_THROW(engine.form(fmc, test::contactSteel()), CudaError);  // and again: nothing half-initialised
}

TEST(TfmCuda, EqualsCpuEngineAndReference) {
  if (!TfmEngineCuda::available()) GTEST_SKIP() << "no CUDA device: " << TfmEngineCuda::unavailableReason();
  for (int elements : {64, 128}) {
    for (bool wedge : {false, true}) {
      const AcousticSetup setup = withElements(wedge ? test::wedgeSteel() : test::contactSteel(), elements);
      const FmcData fmc = holesFmc(setup);
      // The default (nearest on the x2 record), linear on the raw record and linear on the x2 record.
      for (const auto& lookup : {std::make_pair(TfmInterpolation::kNearest, 2),
                                 std::make_pair(TfmInterpolation::kLinear, 1),
                                 std::make_pair(TfmInterpolation::kLinear, 2)}) {
        TfmOptions base = smallOptions();
        base.interpolation = lookup.first;
        base.upsample = lookup.second;
        const TfmImage ref = naiveTfm(fmc, setup, base);
        const TfmImage rounded = naiveTfm(fmc, setup, base, {}, NaiveDelays::kEngineRounding);
        for (MatrixMode matrix : {MatrixMode::kHalf, MatrixMode::kFull}) {
          TfmOptions opt = base;
          opt.matrix = matrix;
          TfmEngineCuda gpu(opt);
          TfmEngine cpu(opt);
          const TfmImage image = gpu.form(fmc, setup);
          const std::string what =
              std::to_string(elements) + (wedge ? " elements, wedge, " : " elements, contact, ") +
              (matrix == MatrixMode::kHalf ? "half" : "full") + " matrix, " +
              (lookup.first == TfmInterpolation::kNearest ? "nearest x" : "linear x") + std::to_string(lookup.second) +
              " on " + gpu.deviceName();
          // Nearest against exact delays: the engines round each element's delay to 16.16 (see test_tfm.cpp: a few
          // pairs in 10^5 take the neighbouring sample, up to ~5e-4 of the peak); the GPU rounds as the CPU does.
          const double ref_tolerance = lookup.first == TfmInterpolation::kNearest ? 1e-3 : 1e-4;
          EXPECT_LT(relativeError(image, rounded), 1e-4) << what << " vs naiveTfm with the engine's delay rounding";
          EXPECT_LT(relativeError(image, ref), ref_tolerance) << what << " vs naiveTfm";
          EXPECT_LT(relativeError(image, cpu.form(fmc, setup)), 1e-4) << what << " vs TfmEngine";
          EXPECT_LT(relativeError(gpu.form(fmc, setup), image), 1e-6) << what << ": second frame (cached table)";
          EXPECT_EQ(gpu.delayTableBuilds(), 1);
        }
      }
    }
  }
}

TEST(TfmCuda, DelayTableCachedPerSetupAndDataChecked) {
  if (!TfmEngineCuda::available()) GTEST_SKIP() << "no CUDA device: " << TfmEngineCuda::unavailableReason();
  AcousticSetup setup = test::wedgeSteel();
  const FmcData fmc = holesFmc(setup);
  TfmEngineCuda engine(smallOptions());
  engine.form(fmc, setup);
  engine.form(fmc, setup);
  EXPECT_EQ(engine.delayTableBuilds(), 1);
  EXPECT_EQ(engine.lastTimings().delay_table < 0.05, true);
  setup.couplant.height += 1e-3;
  const TfmImage moved = engine.form(fmc, setup);
  EXPECT_EQ(engine.delayTableBuilds(), 2);
  TfmEngine cpu(smallOptions());
  EXPECT_LT(relativeError(moved, cpu.form(fmc, setup)), 1e-4);
  const FmcData small(32, 32, 512, 60e6, 0.0, SampleFormat::kFloat32);
  EXPECT_THROW(engine.form(small, setup), DataError);
  TfmEngineCuda absent(smallOptions(), 4096);
  EXPECT_THROW(absent.form(fmc, setup), CudaError);
}
