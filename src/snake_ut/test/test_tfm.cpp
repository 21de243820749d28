// TFM engine: accuracy against the truth and against the naive reference, caching, threading, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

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

// Sample lookups the engine and the reference are compared in: the default (nearest on the x2 record), today's
// linear on the raw record, and linear on an upsampled one.
struct Lookup {
  TfmInterpolation interpolation;
  int upsample;
  std::string name() const {
    return std::string(interpolation == TfmInterpolation::kNearest ? "nearest" : "linear") + " x" +
           std::to_string(upsample);
  }
};
const std::vector<Lookup> kLookups = {
    {TfmInterpolation::kNearest, 2}, {TfmInterpolation::kLinear, 1}, {TfmInterpolation::kLinear, 2}};

// Engine vs naiveTfm. Against the reference with the engine's delay rounding (NaiveDelays::kEngineRounding): 1e-4
// for every lookup (float32 sums). Against exact pair delays, nearest: a pair whose exact delay lies within ~2^-16
// sample of a rounding boundary takes the neighbouring sample in the engine, whose two element delays are each
// rounded to 2^-16 sample: measured 46 and 38 of 3.5 million pairs in EngineEqualsNaiveReference (contact,
// wedge), 1.6e-4 and 4.6e-4 of the peak. A wrong index (off by one sample everywhere) costs ~0.1, so 1e-3 there
// still tells it apart.
constexpr double kTolerance = 1e-4;
double exactDelayTolerance(const Lookup& lookup) {
  return lookup.interpolation == TfmInterpolation::kNearest ? 1e-3 : kTolerance;
}

TfmOptions lookupOptions(const ImagingGrid& grid, const Lookup& lookup) {
  TfmOptions opt;
  opt.grid = grid;
  opt.interpolation = lookup.interpolation;
  opt.upsample = lookup.upsample;
  return opt;
}

TfmOptions engineOptions(const ImagingGrid& grid, MatrixMode matrix, int threads, bool portable, int tile,
                         const Lookup& lookup) {
  TfmOptions opt = lookupOptions(grid, lookup);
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
    for (const Lookup& lookup : kLookups) {
      const TfmImage exact = naiveTfm(fmc, setup, lookupOptions(grid, lookup));
      const TfmImage rounded = naiveTfm(fmc, setup, lookupOptions(grid, lookup), {}, NaiveDelays::kEngineRounding);
      for (MatrixMode matrix : {MatrixMode::kHalf, MatrixMode::kFull}) {
        for (int threads : {1, 2}) {
          for (bool portable : {false, true}) {
            TfmEngine engine(engineOptions(grid, matrix, threads, portable, 256, lookup));
            const TfmImage image = engine.form(fmc, setup);
            const std::string what = lookup.name() + " matrix " + (matrix == MatrixMode::kHalf ? "half" : "full") +
                                     " threads " + std::to_string(threads) + " kernel " + engine.kernelName();
            EXPECT_LT(maxRelativeDifference(image, rounded), kTolerance) << what;
            EXPECT_LT(maxRelativeDifference(image, exact), exactDelayTolerance(lookup)) << what;
          }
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
  for (const Lookup& lookup : kLookups) {
    const TfmImage ref = naiveTfm(fmc, setup, lookupOptions(grid, lookup), {}, NaiveDelays::kEngineRounding);
    for (int tile : {8, 24, 256, 2048}) {
      for (MatrixMode matrix : {MatrixMode::kHalf, MatrixMode::kFull}) {
        TfmImage images[2];
        for (bool portable : {false, true}) {
          TfmEngine engine(engineOptions(grid, matrix, 0, portable, tile, lookup));
          images[portable] = engine.form(fmc, setup);
          EXPECT_LT(maxRelativeDifference(images[portable], ref), kTolerance)
              << lookup.name() << " tile " << tile << " kernel " << engine.kernelName();
        }
        // Same summation order per pixel: the fast and the portable kernel agree far below the reference tolerance.
        EXPECT_LT(maxRelativeDifference(images[0], images[1]), 1e-5) << lookup.name() << " tile " << tile;
      }
    }
  }
}

// Contact as well as wedge, every tile shape, the default lookup: the fast nearest kernel against the portable one
// and the reference.
TEST(Tfm, NearestKernelsAgreeForContactAndWedge) {
  for (const AcousticSetup& setup : {test::contactSteel(), test::wedgeSteel()}) {
    const FmcData fmc =
        scattererFmc(setup, {{DefectType::kSideDrilledHole, {-0.001, 0.012}, 1e-3, 1e-3, 1.0}}, 5e-3, 12);
    const ImagingGrid grid = ImagingGrid::centred(-0.001, 0.012, 0.15e-3, 21, 11);
    const TfmImage ref = naiveTfm(fmc, setup, lookupOptions(grid, kLookups[0]), {}, NaiveDelays::kEngineRounding);
    for (int tile : {8, 40, 2048}) {
      TfmImage images[2];
      for (bool portable : {false, true}) {
        TfmEngine engine(engineOptions(grid, MatrixMode::kHalf, 2, portable, tile, kLookups[0]));
        EXPECT_NE(engine.kernelName().find("nearest"), std::string::npos) << engine.kernelName();
        images[portable] = engine.form(fmc, setup);
        EXPECT_LT(maxRelativeDifference(images[portable], ref), kTolerance)
            << "tile " << tile << " kernel " << engine.kernelName();
      }
      EXPECT_LT(maxRelativeDifference(images[0], images[1]), 1e-5) << "tile " << tile;
    }
  }
}

// Why the record is upsampled: against a finely upsampled (x16) linear reference, which is the band-limited image
// to within 1 - cos(pi f / (16 fs)) < 0.2 %, nearest on the x2 record is closer than linear on the raw record
// (linear loses up to 1 - cos(pi f / fs) of the amplitude between samples, nearest x2 only shifts each pair's
// phase by at most pi f / (2 fs), and those errors average out over the pairs). 16 elements, 1,024 samples
// (the x16 reference holds 16 x 16 x 16,384 complex doubles).
TEST(Tfm, NearestOnUpsampledRecordBeatsLinearOnRawRecord) {
  AcousticSetup setup = test::contactSteel();
  setup.probe.elements = 16;
  ForwardModelOptions fm;
  fm.front_wall = fm.back_wall = false;
  fm.noise_rms = 0.0;
  fm.bits = 0;
  fm.samples = 1024;
  const std::vector<Defect> defects = {{DefectType::kSideDrilledHole, {0.0008, 0.012}, 1e-3, 1e-3, 1.0},
                                       {DefectType::kPoint, {-0.003, 0.018}, 1e-3, 1e-3, 0.7}};
  const FmcData fmc = FmcSimulator(setup, fm).simulate(defects);
  const ImagingGrid grid = ImagingGrid::centred(-0.001, 0.015, 0.1e-3, 61, 81);
  const TfmImage fine = naiveTfm(fmc, setup, lookupOptions(grid, {TfmInterpolation::kLinear, 16}));
  const double err_nearest2 = maxRelativeDifference(naiveTfm(fmc, setup, lookupOptions(grid, kLookups[0])), fine);
  const double err_linear1 = maxRelativeDifference(naiveTfm(fmc, setup, lookupOptions(grid, kLookups[1])), fine);
  TfmEngine nearest(lookupOptions(grid, kLookups[0])), linear(lookupOptions(grid, kLookups[1]));
  const double engine_nearest2 = maxRelativeDifference(nearest.form(fmc, setup), fine);
  const double engine_linear1 = maxRelativeDifference(linear.form(fmc, setup), fine);
  std::cout << "max error re the x16 reference (fraction of its peak): nearest x2 " << err_nearest2
            << " (engine " << engine_nearest2 << "), linear x1 " << err_linear1 << " (engine " << engine_linear1
            << ")\n";
  RecordProperty("nearest_x2_error", std::to_string(err_nearest2));
  RecordProperty("linear_x1_error", std::to_string(err_linear1));
  EXPECT_LT(err_nearest2, err_linear1);
  EXPECT_LT(engine_nearest2, engine_linear1);
  // The peak itself: linear x1 reads it low, nearest x2 within a fraction of that.
  const ImagePeak pf = findPeak(fine);
  const double peak_nearest2 = findPeak(nearest.form(fmc, setup)).value / pf.value;
  const double peak_linear1 = findPeak(linear.form(fmc, setup)).value / pf.value;
  std::cout << "peak re the x16 reference: nearest x2 " << peak_nearest2 << ", linear x1 " << peak_linear1 << "\n";
  EXPECT_LT(std::fabs(peak_nearest2 - 1.0), std::fabs(peak_linear1 - 1.0));
}

TEST(Tfm, KernelNamesFollowTheOptions) {
  TfmOptions opt;
  opt.grid = ImagingGrid::centred(0.0, 0.01, 0.5e-3, 8, 8);
  const std::string fast = TfmEngine(opt).kernelName();
  EXPECT_TRUE(fast == "avx2-nearest" || fast == "generic-nearest") << fast;
  opt.portable_kernel = true;
  EXPECT_EQ(TfmEngine(opt).kernelName(), "generic-nearest");
  opt.interpolation = TfmInterpolation::kLinear;
  EXPECT_EQ(TfmEngine(opt).kernelName(), "generic");
  opt.portable_kernel = false;
  const std::string linear = TfmEngine(opt).kernelName();
  EXPECT_TRUE(linear == "avx2-fma" || linear == "generic") << linear;
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi") && !std::getenv("SNAKE_UT_KERNEL")) {
    EXPECT_EQ(fast, "avx2-nearest");
  }
#endif
}

// The nearest kernel adds two pixels' 16.16 delay sums in one 64-bit register and reads 16-bit sample indices:
// a grid whose delays span more than 65,536 samples of the upsampled record is refused, never wrapped.
TEST(Tfm, DelaySpanBeyondSixteenBitIndexIsDataError) {
  AcousticSetup setup = test::contactSteel();
  setup.probe.elements = 16;
  // Start 121 us after the pulse: the shallow pixel's sum lies ~58,000 samples (x8) before the record, the deep
  // one (0.418 m) ~10,000 after its start: each delay within the per-element limit, the span not.
  const FmcData fmc(16, 16, 512, 60e6, 121e-6, SampleFormat::kFloat32);
  TfmOptions opt;
  opt.grid.x_min = opt.grid.x_max = 0.0;
  opt.grid.nx = 1;
  opt.grid.z_min = 0.001;
  opt.grid.z_max = 0.418;
  opt.grid.nz = 2;
  opt.upsample = 8;
  for (TfmInterpolation interpolation : {TfmInterpolation::kNearest, TfmInterpolation::kLinear}) {
    opt.interpolation = interpolation;
    TfmEngine engine(opt);
    try {
      engine.form(fmc, setup);
      ADD_FAILURE() << "a delay span beyond 65,536 samples was accepted";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find("65536"), std::string::npos) << e.what();
    }
  }
  // Upsampled x2 instead, the same grid fits.
  opt.upsample = 2;
  TfmEngine engine(opt);
  EXPECT_NO_THROW(engine.form(fmc, setup));
}

// Only the samples the grid reads are kept per pair: a record longer than the 16-bit index reaches (34,000 samples,
// 68,000 upsampled x2) imaged near its start works and equals the reference.
TEST(Tfm, LongRecordImagedNearItsStart) {
  AcousticSetup setup = test::contactSteel();
  setup.probe.elements = 8;
  ForwardModelOptions fm;
  fm.front_wall = false;
  fm.back_wall = false;
  fm.noise_rms = 0.0;
  fm.gain_db = 20.0;
  fm.samples = 34000;
  const FmcData fmc = FmcSimulator(setup, fm).simulate({{DefectType::kSideDrilledHole, {0.0, 0.012}, 1e-3, 1e-3, 1.0}});
  ASSERT_EQ(fmc.sampleCount(), 34000);
  const ImagingGrid grid = ImagingGrid::centred(0.0, 0.0115, 0.2e-3, 15, 11);
  for (const Lookup& lookup : {kLookups[0], kLookups[1]}) {
    TfmEngine engine(lookupOptions(grid, lookup));
    const TfmImage image = engine.form(fmc, setup);
    const TfmImage ref = naiveTfm(fmc, setup, lookupOptions(grid, lookup), {}, NaiveDelays::kEngineRounding);
    EXPECT_LT(maxRelativeDifference(image, ref), kTolerance) << lookup.name();
    const ImagePeak peak = findPeak(image);
    EXPECT_NEAR(peak.z, 0.0115, 0.3e-3) << lookup.name();  // the hole's top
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
  EXPECT_THROW(TfmEngine{opt}, snake_common::OptionsError);
  opt.tile_pixels = 64;
  opt.grid.nx = 0;
  EXPECT_THROW(TfmEngine{opt}, snake_common::OptionsError);
  opt.grid.nx = 8;
  opt.upsample = 9;
  EXPECT_THROW(TfmEngine{opt}, snake_common::OptionsError);
  opt.upsample = 0;
  EXPECT_THROW(TfmEngine{opt}, snake_common::OptionsError);
}
