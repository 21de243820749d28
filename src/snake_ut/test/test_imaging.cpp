// Imaging performance on synthetic FMC: detection SNR, resolution of two holes, location through a wedge and
// a curved water-coupled surface, and ASME V amplitude fidelity on the configured grid.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "snake_ut/forward_model.h"
#include "snake_ut/image_analysis.h"
#include "snake_ut/tfm.h"
#include "test_helpers.h"

using namespace snake_ut;

namespace {

TfmConfig shippedConfig() {
  return loadTfmConfigFiles(test::configPath("tfm.yaml"), test::configPath("probe_5l64.yaml"));
}

ForwardModelOptions shippedForwardModel() { return loadForwardModelFile(test::configPath("tfm.yaml")); }

Defect sdh(double x, double z, double d = 1e-3) { return {DefectType::kSideDrilledHole, {x, z}, d, 1e-3, 1.0}; }

// Grid of n x n pixels with the configured grid's spacing, its nodes on the configured grid's nodes.
ImagingGrid localGrid(const ImagingGrid& g, double xc, double zc, int n) {
  const double x = g.x_min + std::round((xc - g.x_min) / g.dx()) * g.dx();
  const double z = g.z_min + std::round((zc - g.z_min) / g.dz()) * g.dz();
  return ImagingGrid::centred(x, z, g.dx(), n, n);
}

}  // namespace

// SNR = 20 log10(peak / rms of the image) over a 16 x 12 mm box around the hole, excluding 2 mm around the
// peak. Electronic noise of 0.02 full scale buries the hole echo in every single A-scan (the best pair sees
// about the noise rms), so the dB come from the coherent TFM sum; without the hole the same box stays below
// the threshold, which shows the criterion discriminates.
TEST(Imaging, SideDrilledHoleDetectedWithSnr) {
  const AcousticSetup setup = test::contactSteel();
  ForwardModelOptions fm = shippedForwardModel();
  fm.gain_db = 0.0;
  fm.noise_rms = 0.02;
  fm.front_wall = fm.back_wall = false;
  TfmOptions opt;
  opt.grid = ImagingGrid::centred(0.0, 0.020, 0.1e-3, 161, 121);
  TfmEngine engine(opt);
  const FmcData with_hole = FmcSimulator(setup, fm).simulate({sdh(0.0, 0.020)});
  const FmcData without = FmcSimulator(setup, fm).simulate({});
  const TfmImage a = engine.form(with_hole, setup);
  const ImagePeak pa = findPeak(a);
  EXPECT_NEAR(pa.x, 0.0, 0.2e-3);
  EXPECT_NEAR(pa.z, 0.0195, 0.2e-3);  // near face of the hole
  const double snr = snrDb(a, pa, 2e-3, -0.008, 0.008, 0.014, 0.026);
  const TfmImage b = engine.form(without, setup);
  const double snr_none = snrDb(b, findPeak(b), 2e-3, -0.008, 0.008, 0.014, 0.026);
  std::cout << "SDH SNR " << snr << " dB; noise-only peak " << snr_none << " dB\n";
  EXPECT_GE(snr, 12.0);
  EXPECT_LT(snr_none, 12.0);
}

// Resolved: along the line joining the two peaks the image dips at least 6 dB below the smaller peak.
TEST(Imaging, TwoHoles2mmApartResolved) {
  const AcousticSetup setup = test::contactSteel();
  ForwardModelOptions fm = shippedForwardModel();
  fm.front_wall = fm.back_wall = false;
  const FmcData fmc = FmcSimulator(setup, fm).simulate({sdh(-0.001, 0.020), sdh(0.001, 0.020)});
  TfmOptions opt;
  opt.grid = ImagingGrid::centred(0.0, 0.0195, 0.05e-3, 121, 61);
  TfmEngine engine(opt);
  const TfmImage im = engine.form(fmc, setup);
  const ImagePeak left = findPeak(im, -1.0, 0.0), right = findPeak(im, 0.0, 1.0);
  EXPECT_NEAR(left.x, -0.001, 0.15e-3);
  EXPECT_NEAR(right.x, 0.001, 0.15e-3);
  const std::vector<float> line = profile(im, {left.x, left.z}, {right.x, right.z}, 201);
  const float dip = *std::min_element(line.begin(), line.end());
  const double dip_db = 20.0 * std::log10(dip / std::min(left.value, right.value));
  std::cout << "dip between holes " << dip_db << " dB\n";
  EXPECT_LE(dip_db, -6.0);
}

TEST(Imaging, HoleLocatedThroughWedge) {
  const TfmConfig cfg = shippedConfig();  // 10 deg Rexolite wedge on steel
  ForwardModelOptions fm = shippedForwardModel();
  fm.back_wall = false;
  const Point2 hole{0.004, 0.015};
  const FmcData fmc = FmcSimulator(cfg.setup, fm).simulate({sdh(hole.x, hole.z)});
  TfmOptions opt = cfg.tfm;  // the configured 0.1 mm grid over the whole region
  TfmEngine engine(opt);
  const TfmImage im = engine.form(fmc, cfg.setup);
  const ImagePeak p = findPeak(im, -1.0, 1.0, 0.004, 0.035);  // below the front-wall ringing
  std::cout << "wedge: peak at (" << p.x * 1e3 << ", " << p.z * 1e3 << ") mm\n";
  EXPECT_NEAR(p.x, hole.x, 0.3e-3);
  EXPECT_NEAR(p.z + 0.5e-3, hole.z, 0.3e-3);  // the indication is the hole's near face
}

TEST(Imaging, HoleLocatedThroughCurvedWaterPath) {
  AcousticSetup setup = test::contactSteel();
  setup.couplant.type = CouplingType::kImmersion;
  setup.couplant.velocity = 1480.0;
  setup.couplant.density = 1000.0;
  setup.couplant.height = 0.010;
  setup.surface = FrontSurface::arc(0.060, -0.045, 0.045, 90);  // convex pipe-like surface, R = 60 mm
  ForwardModelOptions fm = shippedForwardModel();
  fm.back_wall = false;
  fm.samples = 2560;
  const Point2 hole{-0.003, 0.012};
  const FmcData fmc = FmcSimulator(setup, fm).simulate({sdh(hole.x, hole.z)});
  TfmOptions opt;
  opt.grid = ImagingGrid::centred(hole.x, hole.z, 0.1e-3, 81, 81);
  TfmEngine engine(opt);
  const ImagePeak p = findPeak(engine.form(fmc, setup));
  std::cout << "curved: peak at (" << p.x * 1e3 << ", " << p.z * 1e3 << ") mm\n";
  EXPECT_NEAR(p.x, hole.x, 0.3e-3);
  EXPECT_NEAR(p.z + 0.5e-3, hole.z, 0.3e-3);
  // Imaging the same data as if the surface were flat misplaces the hole: the curvature matters.
  AcousticSetup flat = setup;
  flat.surface = FrontSurface{};
  TfmEngine wrong(opt);
  const ImagePeak q = findPeak(wrong.form(fmc, flat));
  EXPECT_GT(std::hypot(q.x - p.x, q.z - p.z), 0.3e-3);
}

// ASME V amplitude fidelity: a scatterer moved in sub-pixel steps across one cell of the grid; the peak pixel
// amplitude must vary by at most 2 dB. The configured 0.1 mm grid passes; a lambda/2 grid does not.
TEST(Imaging, AmplitudeFidelityAcrossGridCell) {
  const TfmConfig cfg = shippedConfig();
  ForwardModelOptions fm = shippedForwardModel();
  fm.noise_rms = 0.0;
  fm.front_wall = fm.back_wall = false;
  const FmcSimulator sim(cfg.setup, fm);
  const ImagingGrid& g = cfg.tfm.grid;
  ImagingGrid coarse = g;
  coarse.nx = (g.nx - 1) / 6 + 1;  // 0.6 mm
  coarse.nz = (g.nz - 1) / 6 + 1;
  const Point2 base = {g.x_min + 200 * g.dx(), g.z_min + 130 * g.dz()};  // a pixel centre near (0, 15 mm)
  const int steps = 3;
  std::vector<double> fine_peaks, coarse_peaks;
  for (int ix = 0; ix < steps; ++ix) {
    for (int iz = 0; iz < steps; ++iz) {
      const Point2 p{base.x + g.dx() * ix / steps, base.z + g.dz() * iz / steps};
      const FmcData fmc = sim.simulate({{DefectType::kPoint, p, 1e-3, 1e-3, 1.0}});
      TfmOptions a = cfg.tfm;
      a.grid = localGrid(g, base.x, base.z, 15);
      fine_peaks.push_back(findPeak(TfmEngine(a).form(fmc, cfg.setup)).value);
      // The coarse grid's cell is 6 fine cells; sweep it with 6x larger steps.
      const Point2 pc{base.x + coarse.dx() * ix / steps, base.z + coarse.dz() * iz / steps};
      const FmcData fc = sim.simulate({{DefectType::kPoint, pc, 1e-3, 1e-3, 1.0}});
      a.grid = localGrid(coarse, base.x, base.z, 7);
      coarse_peaks.push_back(findPeak(TfmEngine(a).form(fc, cfg.setup)).value);
    }
  }
  auto spreadDb = [](const std::vector<double>& v) {
    return 20.0 * std::log10(*std::max_element(v.begin(), v.end()) / *std::min_element(v.begin(), v.end()));
  };
  const double fine = spreadDb(fine_peaks), rough = spreadDb(coarse_peaks);
  std::cout << "amplitude fidelity: " << fine << " dB on the " << g.dx() * 1e3 << " mm grid, " << rough
            << " dB on a " << coarse.dx() * 1e3 << " mm grid\n";
  EXPECT_LE(fine, 2.0);
  EXPECT_GT(rough, 2.0);
}
