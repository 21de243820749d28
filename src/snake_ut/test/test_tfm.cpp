// TFM engine: accuracy against the truth and against the naive reference, caching, threading, errors.
#include <gtest/gtest.h>

#include <cmath>

#include "snake_ut/errors.h"
#include "snake_ut/forward_model.h"
#include "snake_ut/image_analysis.h"
#include "snake_ut/tfm.h"
#include "test_helpers.h"

using namespace snake_ut;

namespace {

FmcData scattererFmc(const AcousticSetup& setup, const std::vector<Defect>& defects, double noise, int bits) {
  ForwardModelOptions fm;
  fm.front_wall = false;
  fm.back_wall = false;
  fm.noise_rms = noise;
  fm.bits = bits;
  fm.gain_db = 20.0;
  return FmcSimulator(setup, fm).simulate(defects);
}

double maxRelativeDifference(const TfmImage& a, const TfmImage& b) {
  double peak = 0, diff = 0;
  for (std::size_t i = 0; i < a.amplitude.size(); ++i) {
    peak = std::max(peak, static_cast<double>(b.amplitude[i]));
    diff = std::max(diff, std::fabs(static_cast<double>(a.amplitude[i]) - b.amplitude[i]));
  }
  return diff / peak;
}

TfmOptions engineOptions(const ImagingGrid& grid, MatrixMode matrix, int threads, bool portable, int tile) {
  TfmOptions opt;
  opt.grid = grid;
  opt.matrix = matrix;
  opt.threads = threads;
  opt.portable_kernel = portable;
  opt.tile_pixels = tile;
  return opt;
}

}  // namespace

// Theoretical lateral resolution used here: a TFM image of a point is the product of the transmit and the
// receive focal patterns, each spanning lateral wavenumbers |k_x| <= k sin(theta_max), so the two-way PSF is
// sinc^2(k sin(theta_max) x) and its -6 dB full width is
//     w = 2 * 1.3916 / (k sin(theta_max)) = 0.443 lambda / sin(theta_max),
// with sin(theta_max) = (D / 2) / sqrt((D / 2)^2 + z^2), D the active aperture, z the depth.
TEST(Tfm, SingleScattererPeakAndResolution) {
  const AcousticSetup setup = test::contactSteel();
  const Point2 truth{0.73e-3, 18.27e-3};
  const FmcData fmc = scattererFmc(setup, {{DefectType::kPoint, truth, 1e-3, 1e-3, 1.0}}, 0.0, 0);
  TfmOptions opt;
  opt.grid = ImagingGrid::centred(0.0, 0.018, 0.05e-3, 121, 121);
  TfmEngine engine(opt);
  const TfmImage image = engine.form(fmc, setup);
  const ImagePeak peak = findPeak(image);
  EXPECT_NEAR(peak.x, truth.x, 0.1e-3);
  EXPECT_NEAR(peak.z, truth.z, 0.1e-3);
  const double lambda = setup.specimen.c_l / setup.probe.centre_frequency;
  const double half_aperture = 0.5 * setup.probe.aperture();
  const double sin_max = half_aperture / std::hypot(half_aperture, truth.z);
  const double theory = 0.443 * lambda / sin_max;
  const double lateral = widthAt(image, peak, true, -6.0);
  RecordProperty("lateral_width_mm", std::to_string(lateral * 1e3));
  RecordProperty("theory_mm", std::to_string(theory * 1e3));
  std::cout << "lateral -6 dB width " << lateral * 1e3 << " mm, theory " << theory * 1e3 << " mm, axial "
            << widthAt(image, peak, false, -6.0) * 1e3 << " mm\n";
  EXPECT_NEAR(lateral, theory, 0.2 * theory);
}

TEST(Tfm, EngineEqualsNaiveReference) {
  for (const AcousticSetup& setup : {test::contactSteel(), test::wedgeSteel()}) {
    const FmcData fmc = scattererFmc(setup,
                                     {{DefectType::kSideDrilledHole, {0.002, 0.015}, 1e-3, 1e-3, 1.0},
                                      {DefectType::kPoint, {-0.004, 0.017}, 1e-3, 1e-3, 0.5}},
                                     5e-3, 12);
    ImagingGrid grid = ImagingGrid::centred(-0.001, 0.016, 0.2e-3, 37, 23);  // 851 pixels: partial tiles too
    const TfmImage ref = naiveTfm(fmc, setup, grid, BandPassOptions{});
    for (MatrixMode matrix : {MatrixMode::kHalf, MatrixMode::kFull}) {
      for (int threads : {1, 2}) {
        for (bool portable : {false, true}) {
          TfmEngine engine(engineOptions(grid, matrix, threads, portable, 256));
          const double err = maxRelativeDifference(engine.form(fmc, setup), ref);
          EXPECT_LT(err, 1e-4) << "matrix " << (matrix == MatrixMode::kHalf ? "half" : "full") << " threads "
                               << threads << " kernel " << engine.kernelName();
        }
      }
    }
  }
}

// The delay table is laid out in blocks of 8 pixels per tile; tiles of one block, tiles larger than the grid and
// partial tiles (13 x 7 pixels) must all give the reference image, in both kernels, with both matrix modes.
TEST(Tfm, EveryTileShapeEqualsNaiveReference) {
  const AcousticSetup setup = test::wedgeSteel();
  const FmcData fmc = scattererFmc(setup, {{DefectType::kSideDrilledHole, {0.001, 0.014}, 1e-3, 1e-3, 1.0}}, 5e-3, 12);
  const ImagingGrid grid = ImagingGrid::centred(0.001, 0.014, 0.25e-3, 13, 7);
  const TfmImage ref = naiveTfm(fmc, setup, grid, BandPassOptions{});
  for (int tile : {8, 24, 256, 2048}) {
    for (MatrixMode matrix : {MatrixMode::kHalf, MatrixMode::kFull}) {
      TfmImage images[2];
      for (bool portable : {false, true}) {
        TfmEngine engine(engineOptions(grid, matrix, 0, portable, tile));
        images[portable] = engine.form(fmc, setup);
        EXPECT_LT(maxRelativeDifference(images[portable], ref), 1e-4)
            << "tile " << tile << " kernel " << engine.kernelName();
      }
      // Same summation order per pixel: the fast and the portable kernel agree far below the reference tolerance.
      EXPECT_LT(maxRelativeDifference(images[0], images[1]), 1e-5) << "tile " << tile;
    }
  }
}

TEST(Tfm, DelayTableSignature) {
  AcousticSetup setup = test::wedgeSteel();
  setup.couplant.x_offset = std::nan("");
  const FmcData fmc(64, 64, 512, 60e6, 1e-6, SampleFormat::kFloat32);
  const ImagingGrid grid = ImagingGrid::centred(0.0, 0.01, 0.5e-3, 16, 16);
  const std::vector<double> sig = delayTableSignature(setup, grid, fmc);
  EXPECT_TRUE(sameDelayTableSignature(sig, delayTableSignature(setup, grid, fmc)));  // NaN x_offset equals NaN
  AcousticSetup higher = setup;
  higher.couplant.height += 1e-4;
  EXPECT_FALSE(sameDelayTableSignature(sig, delayTableSignature(higher, grid, fmc)));
  ImagingGrid wider = grid;
  wider.nx += 1;
  EXPECT_FALSE(sameDelayTableSignature(sig, delayTableSignature(setup, wider, fmc)));
  const FmcData later(64, 64, 512, 60e6, 2e-6, SampleFormat::kFloat32);
  EXPECT_FALSE(sameDelayTableSignature(sig, delayTableSignature(setup, grid, later)));
  AcousticSetup curved = setup;
  curved.surface = FrontSurface::arc(0.1, -0.05, 0.05, 40);
  EXPECT_FALSE(sameDelayTableSignature(sig, delayTableSignature(curved, grid, fmc)));
  EXPECT_FALSE(sameDelayTableSignature(sig, std::vector<double>(sig.begin(), sig.end() - 1)));
}

TEST(Tfm, DelayTableCachedPerSetup) {
  AcousticSetup setup = test::wedgeSteel();
  FmcData fmc = scattererFmc(setup, {{DefectType::kPoint, {0.0, 0.01}, 1e-3, 1e-3, 1.0}}, 0.0, 12);
  TfmOptions opt;
  opt.grid = ImagingGrid::centred(0.0, 0.01, 0.5e-3, 16, 16);
  TfmEngine engine(opt);
  engine.form(fmc, setup);
  engine.form(fmc, setup);
  EXPECT_EQ(engine.delayTableBuilds(), 1);
  EXPECT_EQ(engine.lastTimings().delay_table < 0.05, true);
  setup.couplant.height += 1e-3;
  engine.form(fmc, setup);
  EXPECT_EQ(engine.delayTableBuilds(), 2);
  engine.form(fmc, setup);
  EXPECT_EQ(engine.delayTableBuilds(), 2);
  FmcData later(64, 64, fmc.sampleCount(), fmc.samplingRate(), 1e-6, SampleFormat::kFloat32);
  engine.form(later, setup);
  EXPECT_EQ(engine.delayTableBuilds(), 3);
  setup.surface = FrontSurface::arc(0.1, -0.05, 0.05, 40);
  engine.form(later, setup);
  EXPECT_EQ(engine.delayTableBuilds(), 4);
}

TEST(Tfm, StartTimeShiftsTheRecord) {
  // The same echoes recorded from a later start time image identically.
  const AcousticSetup setup = test::contactSteel();
  ForwardModelOptions fm;
  fm.front_wall = fm.back_wall = false;
  fm.noise_rms = 0.0;
  fm.bits = 0;
  fm.samples = 1024;
  const std::vector<Defect> d = {{DefectType::kPoint, {0.001, 0.02}, 1e-3, 1e-3, 1.0}};
  const FmcData a = FmcSimulator(setup, fm).simulate(d);
  fm.start_time = 3e-6;
  const FmcData b = FmcSimulator(setup, fm).simulate(d);
  TfmOptions opt;
  opt.grid = ImagingGrid::centred(0.001, 0.02, 0.1e-3, 21, 21);
  TfmEngine e1(opt), e2(opt);
  EXPECT_LT(maxRelativeDifference(e1.form(a, setup), e2.form(b, setup)), 1e-3);
}

TEST(Tfm, RejectsMismatchedData) {
  TfmOptions opt;
  opt.grid = ImagingGrid::centred(0.0, 0.01, 0.5e-3, 8, 8);
  TfmEngine engine(opt);
  FmcData small(32, 32, 512, 60e6, 0.0, SampleFormat::kFloat32);
  EXPECT_THROW(engine.form(small, test::contactSteel()), DataError);
  opt.tile_pixels = 7;
  EXPECT_THROW(TfmEngine{opt}, ConfigError);
  opt.tile_pixels = 64;
  opt.grid.nx = 0;
  EXPECT_THROW(TfmEngine{opt}, ConfigError);
}
