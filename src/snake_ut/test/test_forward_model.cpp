// FMC forward model: echo times, amplitudes (reflection, directivity, spreading, attenuation), pulse,
// noise and 12-bit quantisation.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <complex>
#include <fftw3.h>

#include "snake_ut/errors.h"
#include "snake_ut/forward_model.h"
#include "snake_ut/signal.h"
#include "test_helpers.h"

using namespace snake_ut;

namespace {

struct EchoPeak {
  double time = 0, amplitude = 0, real_at_peak = 0;
};

// Envelope maximum of one A-scan within [t0, t1].
EchoPeak envelopePeak(const FmcData& f, int tx, int rx, double t0 = 0, double t1 = 1) {
  const int n = f.sampleCount();
  std::vector<float> a(n);
  f.ascan(tx, rx, a.data());
  std::vector<double> x(a.begin(), a.end());
  BandPassOptions off;
  off.enabled = false;
  AnalyticSignal<double> h(n, f.samplingRate(), off);
  std::vector<std::complex<double>> z(n);
  h.transform(x.data(), z.data());
  EchoPeak p;
  int best = -1;
  for (int i = 0; i < n; ++i) {
    const double t = f.startTime() + i / f.samplingRate();
    if (t < t0 || t > t1) continue;
    if (best < 0 || std::abs(z[i]) > std::abs(z[best])) best = i;
  }
  // Parabolic refinement of the envelope maximum.
  const double ym = std::abs(z[best - 1]), y0 = std::abs(z[best]), yp = std::abs(z[best + 1]);
  const double off_s = 0.5 * (ym - yp) / (ym - 2 * y0 + yp);
  p.time = f.startTime() + (best + off_s) / f.samplingRate();
  p.amplitude = y0 - 0.25 * (ym - yp) * off_s;
  p.real_at_peak = x[best];
  return p;
}

ForwardModelOptions quiet() {
  ForwardModelOptions o;
  o.noise_rms = 0.0;
  o.bits = 0;
  o.front_wall = false;
  o.back_wall = false;
  return o;
}

// Amplitude spectrum of one A-scan: centroid and -6 dB fractional bandwidth.
void spectrum(const FmcData& f, int tx, int rx, double* centre, double* fractional_bw) {
  const int n = f.sampleCount();
  std::vector<float> a(n);
  f.ascan(tx, rx, a.data());
  std::vector<double> x(a.begin(), a.end());
  std::vector<std::complex<double>> s(n / 2 + 1);
  fftw_plan p = fftw_plan_dft_r2c_1d(n, x.data(), reinterpret_cast<fftw_complex*>(s.data()), FFTW_ESTIMATE);
  fftw_execute(p);
  fftw_destroy_plan(p);
  double peak = 0, num = 0, den = 0;
  int kmax = 0;
  for (int k = 0; k <= n / 2; ++k) {
    if (std::abs(s[k]) > peak) {
      peak = std::abs(s[k]);
      kmax = k;
    }
    num += k * std::abs(s[k]);
    den += std::abs(s[k]);
  }
  const double df = f.samplingRate() / n;
  *centre = num / den * df;
  int lo = kmax, hi = kmax;
  while (lo > 0 && std::abs(s[lo]) > 0.5 * peak) --lo;
  while (hi < n / 2 && std::abs(s[hi]) > 0.5 * peak) ++hi;
  *fractional_bw = (hi - lo) * df / (kmax * df);
}

}  // namespace

TEST(ForwardModel, BackWallEchoTimesInContact) {
  const AcousticSetup s = test::contactSteel();
  ForwardModelOptions o = quiet();
  o.back_wall = true;
  const FmcData f = FmcSimulator(s, o).simulate({});
  const double dt = 1.0 / o.sampling_rate;
  EXPECT_NEAR(envelopePeak(f, 31, 31).time, 2 * 0.040 / 5900.0, 0.1 * dt);
  const double half = 0.5 * 63 * 0.6e-3;
  EXPECT_NEAR(envelopePeak(f, 0, 63).time, 2 * std::hypot(half, 0.040) / 5900.0, 0.1 * dt);
  EXPECT_NEAR(envelopePeak(f, 0, 63).time, envelopePeak(f, 63, 0).time, 1e-12);  // reciprocity
  // Steel/air wall: R = -1; normal incidence, image-source spreading 1 / sqrt(2 T / r_ref).
  const EchoPeak p = envelopePeak(f, 31, 31);
  EXPECT_NEAR(p.amplitude, 1.0 / std::sqrt(0.080 / 1e-3) * std::exp(-2.0 * 0.080 + 0.5 * std::pow(2.0 * 0.080 / 5e6 * 1.2739e6, 2)),
              0.01 * p.amplitude);
  EXPECT_LT(p.real_at_peak, 0.0);
}

TEST(ForwardModel, FrontWallAndCouplingLoss) {
  AcousticSetup s = test::wedgeSteel();
  s.couplant.angle = 0.0;  // delay line: every element 8 mm above the part
  ForwardModelOptions o = quiet();
  o.front_wall = true;
  o.back_wall = true;
  const FmcData f = FmcSimulator(s, o).simulate({});
  const double t_fw = 2 * 0.008 / 2330.0;
  const EchoPeak fw = envelopePeak(f, 10, 10, 0.0, t_fw + 1e-6);
  EXPECT_NEAR(fw.time, t_fw, 1e-9);
  const double z1 = 1180.0 * 2330.0, z2 = 7850.0 * 5900.0;
  EXPECT_NEAR(fw.amplitude, (z2 - z1) / (z2 + z1) / std::sqrt(0.016 / 1e-3), 0.01 * fw.amplitude);
  EXPECT_GT(fw.real_at_peak, 0.0);
  const double t_bw = t_fw + 2 * 0.040 / 5900.0;
  EXPECT_NEAR(envelopePeak(f, 10, 10, t_fw + 2e-6, 1.0).time, t_bw, 2e-9);

  o.coupling_loss = true;
  const FmcData lost = FmcSimulator(s, o).simulate({{DefectType::kSideDrilledHole, {0.0, 0.02}, 1e-3, 1e-3, 1.0}});
  const EchoPeak fl = envelopePeak(lost, 10, 10, 0.0, t_fw + 1e-6);
  EXPECT_NEAR(fl.amplitude, 1.0 / std::sqrt(0.016 / 1e-3), 0.01 * fl.amplitude);  // R = -1 against air
  EXPECT_LT(fl.real_at_peak, 0.0);
  // Nothing comes back from the part: what is left is the analytic transform's tail of the wall echo.
  EXPECT_LT(envelopePeak(lost, 10, 10, t_fw + 2e-6, 1.0).amplitude, 1e-4 * fl.amplitude);
}

TEST(ForwardModel, FrequencyDependentAttenuation) {
  AcousticSetup s = test::contactSteel();
  s.specimen.attenuation = 0.0;
  ForwardModelOptions o = quiet();
  o.back_wall = true;
  const FmcData clean = FmcSimulator(s, o).simulate({});
  s.specimen.attenuation = 20.0;  // Np/m at 5 MHz, linear in f
  const FmcData lossy = FmcSimulator(s, o).simulate({});
  // Gaussian spectrum (sigma_f) times exp(-beta f): peak falls by exp(-beta fc + beta^2 sigma_f^2 / 2) and the
  // centre moves down by beta sigma_f^2, with beta = alpha L / fc.
  const double sigma_f = 0.6 * 5e6 / (2 * std::sqrt(2 * std::log(2.0)));
  const double beta = 20.0 * 0.080 / 5e6;
  const double ratio = envelopePeak(lossy, 31, 31).amplitude / envelopePeak(clean, 31, 31).amplitude;
  EXPECT_NEAR(ratio, std::exp(-beta * 5e6 + 0.5 * beta * beta * sigma_f * sigma_f), 0.01 * ratio);
  double c0, c1, bw0, bw1;
  spectrum(clean, 31, 31, &c0, &bw0);
  spectrum(lossy, 31, 31, &c1, &bw1);
  EXPECT_NEAR(c0, 5e6, 0.05e6);
  EXPECT_NEAR(c0 - c1, beta * sigma_f * sigma_f, 0.05e6);
  EXPECT_NEAR(bw0, 0.6, 0.03);  // the probe's ~60 % bandwidth
}

TEST(ForwardModel, DirectivityAndSpreading) {
  const AcousticSetup s = test::contactSteel();
  const FmcSimulator sim(s, quiet());
  const std::vector<Point2> e = s.elementPositions();
  // Straight below an element: D = 1, two legs of 1 / sqrt(r / r_ref).
  EXPECT_NEAR(sim.pointEchoAmplitude(20, 20, {e[20].x, 0.010}), 1.0 / 10.0, 1e-12);
  EXPECT_NEAR(sim.pointEchoAmplitude(20, 20, {e[20].x, 0.020}), 1.0 / 20.0, 1e-12);
  // 30 deg off the element normal: D = sinc(pi w sin(30) / lambda) per leg.
  const double r = 0.015;
  const Point2 p{e[5].x + r * 0.5, r * std::cos(M_PI / 6)};
  const double u = M_PI * 0.5e-3 * 0.5 / (5900.0 / 5e6);
  const double d = std::sin(u) / u;
  EXPECT_NEAR(sim.pointEchoAmplitude(5, 5, p), d * d / (r / 1e-3), 1e-9);
  // Reciprocity of the amplitude between any two elements.
  EXPECT_NEAR(sim.pointEchoAmplitude(3, 60, {0.004, 0.012}), sim.pointEchoAmplitude(60, 3, {0.004, 0.012}), 1e-15);
  // Through the wedge the wave still loses amplitude with angle and distance, never gains past contact.
  const FmcSimulator wedge(test::wedgeSteel(), quiet());
  EXPECT_GT(wedge.pointEchoAmplitude(32, 32, {0.0, 0.01}), wedge.pointEchoAmplitude(32, 32, {0.0, 0.03}));
  EXPECT_GT(wedge.pointEchoAmplitude(32, 32, {0.0, 0.02}), wedge.pointEchoAmplitude(32, 32, {0.03, 0.02}));
}

TEST(ForwardModel, DefectEchoes) {
  const AcousticSetup s = test::contactSteel();
  const FmcSimulator sim(s, quiet());
  const std::vector<Point2> e = s.elementPositions();
  // FBH under element 32 facing the probe: specular. Pairs symmetric about it (32-32, 12-52) see it; a pair on
  // one side (12-20) is off the specular direction and sees much less.
  const FmcData fbh = sim.simulate({{DefectType::kFlatBottomHole, {e[32].x, 0.02}, 2e-3, 1e-3, 1.0}});
  EXPECT_GT(envelopePeak(fbh, 32, 32).amplitude, 3.0 * envelopePeak(fbh, 12, 20).amplitude);
  EXPECT_GT(envelopePeak(fbh, 12, 52).amplitude, 3.0 * envelopePeak(fbh, 12, 20).amplitude);
  EXPECT_NEAR(envelopePeak(fbh, 32, 32).time, 2 * 0.02 / 5900.0, 2e-9);
  // SDH: the echo comes from the near face, one radius above the centre.
  const FmcData sdh = sim.simulate({{DefectType::kSideDrilledHole, {e[32].x, 0.02}, 2e-3, 1e-3, 1.0}});
  EXPECT_NEAR(envelopePeak(sdh, 32, 32).time, 2 * 0.019 / 5900.0, 2e-9);
  // Notch rising 3 mm from the back wall: strong corner echo, weak tip echo 3 mm higher.
  const FmcData notch = sim.simulate({{DefectType::kNotch, {e[32].x, 0.04}, 1e-3, 3e-3, 1.0}});
  const EchoPeak corner = envelopePeak(notch, 32, 32, 2 * 0.0385 / 5900.0, 1.0);
  const EchoPeak tip = envelopePeak(notch, 32, 32, 0.0, 2 * 0.0385 / 5900.0);
  EXPECT_NEAR(corner.time, 2 * 0.040 / 5900.0, 2e-9);
  EXPECT_NEAR(tip.time, 2 * 0.037 / 5900.0, 2e-9);
  EXPECT_GT(corner.amplitude, 5.0 * tip.amplitude);
}

TEST(ForwardModel, NoiseAndQuantisation) {
  const AcousticSetup s = test::contactSteel();
  ForwardModelOptions o = quiet();
  o.noise_rms = 0.01;
  const FmcData n1 = FmcSimulator(s, o).simulate({});
  double sum = 0;
  const std::size_t count = static_cast<std::size_t>(64) * 64 * o.samples;
  for (std::size_t i = 0; i < count; ++i) sum += static_cast<double>(n1.floatData()[i]) * n1.floatData()[i];
  EXPECT_NEAR(std::sqrt(sum / count), 0.01, 2e-4);
  const FmcData n2 = FmcSimulator(s, o).simulate({}, 0);
  const FmcData n3 = FmcSimulator(s, o).simulate({}, 1);
  EXPECT_EQ(n1.floatData()[12345], n2.floatData()[12345]);  // deterministic per frame
  EXPECT_NE(n1.floatData()[12345], n3.floatData()[12345]);

  // 12 bit: float samples rounded to the nearest LSB of 1 / 2047, clipped to [-2048, 2047].
  ForwardModelOptions fo = quiet();
  fo.back_wall = true;
  fo.gain_db = 6.0;
  ForwardModelOptions qo = fo;
  qo.bits = 12;
  const std::vector<Defect> d = {{DefectType::kSideDrilledHole, {0.0, 0.02}, 1e-3, 1e-3, 1.0}};
  const FmcData f = FmcSimulator(s, fo).simulate(d);
  const FmcData q = FmcSimulator(s, qo).simulate(d);
  ASSERT_EQ(q.format(), SampleFormat::kInt16);
  EXPECT_DOUBLE_EQ(q.int16Scale(), 1.0 / 2047.0);
  double worst = 0;
  for (std::size_t i = 0; i < count; ++i) worst = std::max(worst, std::fabs(q.int16Data()[i] / 2047.0 - f.floatData()[i]));
  EXPECT_LE(worst, 0.5 / 2047.0 + 1e-7);
  qo.gain_db = 60.0;
  const FmcData clipped = FmcSimulator(s, qo).simulate(d);
  int lo = 0, hi = 0;
  for (std::size_t i = 0; i < count; ++i) {
    lo = std::min<int>(lo, clipped.int16Data()[i]);
    hi = std::max<int>(hi, clipped.int16Data()[i]);
  }
  EXPECT_EQ(hi, 2047);
  EXPECT_EQ(lo, -2048);
}

TEST(ForwardModel, LoadsDefectsAndOptions) {
  const snake_common::OptionsReader scene = snake_common::OptionsReader::fromString(
      "defects: [{type: sdh, x: 0.001, z: 0.02, diameter: 1.0e-3}, {type: fbh, x: 0.0, z: 0.03, diameter: 2.0e-3},"
      " {type: notch, x: -0.005, z: 0.04, height: 2.0e-3}]",
      "scene.yaml");
  const std::vector<Defect> d = loadDefects(scene);
  scene.finish();
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[1].type, DefectType::kFlatBottomHole);
  EXPECT_DOUBLE_EQ(d[2].height, 2e-3);
  EXPECT_THROW(loadForwardModelOptions(YAML::Load("{samples: 4}")), snake_common::OptionsError);
  // The node overload refuses what the reader refuses, and an absent map.
  EXPECT_THROW(loadForwardModelOptions(YAML::Load("{sample: 4}")), snake_common::OptionsError);
  EXPECT_THROW(loadForwardModelOptions(YAML::Node()), snake_common::OptionsError);
  ForwardModelOptions bad;
  bad.samples = 4;
  EXPECT_THROW(FmcSimulator(test::contactSteel(), bad), snake_common::OptionsError);
}
