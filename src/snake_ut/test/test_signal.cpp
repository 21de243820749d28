// Band-pass, analytic signal, envelope and dB normalisation.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "snake_ut/errors.h"
#include "snake_ut/signal.h"

using namespace snake_ut;

namespace {

constexpr double kFs = 60e6;
constexpr int kN = 2048;

std::vector<double> burst(double t0, double sigma, double fc) {
  std::vector<double> x(kN);
  for (int i = 0; i < kN; ++i) {
    const double t = i / kFs - t0;
    x[i] = std::exp(-t * t / (2 * sigma * sigma)) * std::cos(2 * M_PI * fc * t);
  }
  return x;
}

}  // namespace

TEST(AnalyticSignal, EnvelopeOfGaussianBurst) {
  const double t0 = 10e-6, sigma = 0.125e-6;
  const std::vector<double> x = burst(t0, sigma, 5e6);
  BandPassOptions off;
  off.enabled = false;
  AnalyticSignal<double> h(kN, kFs, off);
  std::vector<std::complex<double>> z(kN);
  h.transform(x.data(), z.data());
  double worst_real = 0, worst_env = 0;
  for (int i = 0; i < kN; ++i) {
    const double t = i / kFs - t0;
    worst_real = std::max(worst_real, std::fabs(z[i].real() - x[i]));
    worst_env = std::max(worst_env, std::fabs(std::abs(z[i]) - std::exp(-t * t / (2 * sigma * sigma))));
  }
  EXPECT_LT(worst_real, 1e-9);  // the real part is the signal itself
  EXPECT_LT(worst_env, 1e-3);   // |z| is the Gaussian window
}

TEST(AnalyticSignal, HilbertOfCosineIsSine) {
  const int k = 100;  // whole number of periods in the record
  std::vector<float> x(kN);
  for (int i = 0; i < kN; ++i) x[i] = static_cast<float>(std::cos(2 * M_PI * k * i / kN));
  BandPassOptions off;
  off.enabled = false;
  AnalyticSignal<float> h(kN, kFs, off);
  std::vector<std::complex<float>> z(kN);
  h.transform(x.data(), z.data());
  double worst = 0;
  for (int i = 0; i < kN; ++i) worst = std::max(worst, std::fabs(z[i].imag() - std::sin(2 * M_PI * k * i / kN)));
  EXPECT_LT(worst, 1e-5);
}

TEST(AnalyticSignal, BandPassKeepsBandAndRejectsOutside) {
  BandPassOptions bp;  // 1.5 - 8.5 MHz, 1 MHz raised-cosine edges
  AnalyticSignal<double> h(kN, kFs, bp);
  auto gainAt = [&](double f) { return h.gain(static_cast<int>(std::lround(f * kN / kFs))) * kN / 2.0; };
  EXPECT_NEAR(gainAt(5e6), 1.0, 1e-12);
  EXPECT_NEAR(gainAt(20e6), 0.0, 1e-12);
  EXPECT_NEAR(gainAt(0.5e6), 0.0, 1e-12);
  EXPECT_NEAR(gainAt(8.5e6), 0.5, 0.02);  // -6 dB at the edges
  EXPECT_NEAR(gainAt(1.5e6), 0.5, 0.02);
  // A 20 MHz tone on top of the burst is removed, the burst kept.
  std::vector<double> x = burst(10e-6, 0.125e-6, 5e6), y = x;
  for (int i = 0; i < kN; ++i) y[i] += 0.5 * std::sin(2 * M_PI * 682 * i / kN);  // ~20 MHz, on a bin
  std::vector<std::complex<double>> zx(kN), zy(kN);
  h.transform(x.data(), zx.data());
  h.transform(y.data(), zy.data());
  double diff = 0;
  for (int i = 0; i < kN; ++i) diff = std::max(diff, std::abs(zx[i] - zy[i]));
  EXPECT_LT(diff, 1e-3);
}

TEST(AnalyticSignal, PlansAreReusedAndPrecisionsAgree) {
  AnalyticSignal<float> hf(kN, kFs);
  AnalyticSignal<double> hd(kN, kFs);
  const std::vector<double> a = burst(5e-6, 0.1e-6, 4e6), b = burst(20e-6, 0.2e-6, 6e6);
  std::vector<float> af(a.begin(), a.end()), bf(b.begin(), b.end());
  std::vector<std::complex<float>> z1(kN), z2(kN), z3(kN);
  hf.transform(af.data(), z1.data());
  hf.transform(bf.data(), z2.data());  // same plan, other data
  hf.transform(af.data(), z3.data());
  for (int i = 0; i < kN; ++i) ASSERT_EQ(z1[i], z3[i]);
  AnalyticSignal<float> fresh(kN, kFs);
  std::vector<std::complex<float>> z4(kN);
  fresh.transform(bf.data(), z4.data());
  std::vector<std::complex<double>> zd(kN);
  hd.transform(b.data(), zd.data());
  double worst = 0;
  for (int i = 0; i < kN; ++i) {
    ASSERT_EQ(z2[i], z4[i]);
    worst = std::max(worst, std::abs(std::complex<double>(z2[i]) - zd[i]));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_THROW(AnalyticSignal<float>(1, kFs), DataError);
}

// Upsampling by U zero-pads the one-sided spectrum: a sampled tone cos(2 pi k t / T) on a bin becomes
// exp(i 2 pi k t / T) at the instants t = m / (U fs) in between the samples too, with unchanged amplitude.
TEST(AnalyticSignal, UpsampledToneIsTheAnalyticToneInBetween) {
  const int k = 171;  // ~5 MHz, whole periods in the record
  std::vector<double> x(kN);
  for (int i = 0; i < kN; ++i) x[i] = 0.7 * std::cos(2 * M_PI * k * i / kN + 0.3);
  BandPassOptions off;
  off.enabled = false;
  for (int u : {2, 3, 8}) {
    AnalyticSignal<double> h(kN, kFs, off, u);
    ASSERT_EQ(h.outputLength(), kN * u);
    EXPECT_EQ(h.upsample(), u);
    std::vector<std::complex<double>> z(static_cast<std::size_t>(kN) * u);
    h.transform(x.data(), z.data());
    double worst = 0, worst_between = 0;
    for (int m = 0; m < kN * u; ++m) {
      const std::complex<double> truth = 0.7 * std::polar(1.0, 2 * M_PI * k * m / (kN * double(u)) + 0.3);
      const double e = std::abs(z[m] - truth);
      worst = std::max(worst, e);
      if (m % u != 0) worst_between = std::max(worst_between, e);
    }
    EXPECT_LT(worst, 1e-9) << "upsample " << u;
    EXPECT_LT(worst_between, 1e-9) << "upsample " << u;
  }
  // float: the same within float rounding.
  std::vector<float> xf(x.begin(), x.end());
  AnalyticSignal<float> hf(kN, kFs, off, 2);
  std::vector<std::complex<float>> zf(2 * kN);
  hf.transform(xf.data(), zf.data());
  double worst = 0;
  for (int m = 0; m < 2 * kN; ++m) {
    const std::complex<double> truth = 0.7 * std::polar(1.0, 2 * M_PI * k * m / (2.0 * kN) + 0.3);
    worst = std::max(worst, std::abs(std::complex<double>(zf[m]) - truth));
  }
  EXPECT_LT(worst, 1e-5);
}

// U = 1 is the plain transform, and the upsampled record holds it at every U-th sample (band-pass included).
TEST(AnalyticSignal, UpsamplingKeepsTheOriginalSamples) {
  const std::vector<double> x = burst(12e-6, 0.15e-6, 5e6);
  BandPassOptions bp;
  AnalyticSignal<double> plain(kN, kFs, bp), one(kN, kFs, bp, 1), four(kN, kFs, bp, 4);
  EXPECT_EQ(one.outputLength(), kN);
  std::vector<std::complex<double>> a(kN), b(kN), c(4 * kN);
  plain.transform(x.data(), a.data());
  one.transform(x.data(), b.data());
  four.transform(x.data(), c.data());
  double worst = 0;
  for (int i = 0; i < kN; ++i) {
    ASSERT_EQ(a[i], b[i]);
    worst = std::max(worst, std::abs(c[4 * i] - a[i]));
  }
  EXPECT_LT(worst, 1e-12);
  // In between, the burst's envelope peak is the same height (no interpolation loss).
  double peak1 = 0, peak4 = 0;
  for (int i = 0; i < kN; ++i) peak1 = std::max(peak1, std::abs(a[i]));
  for (int m = 0; m < 4 * kN; ++m) peak4 = std::max(peak4, std::abs(c[m]));
  EXPECT_NEAR(peak4, peak1, 0.02 * peak1);
  // A leading part only: the same samples, and nothing written past it.
  std::vector<std::complex<double>> part(4 * kN, std::complex<double>(7.0, 7.0));
  four.transform(x.data(), part.data(), 100);
  for (int m = 0; m < 100; ++m) ASSERT_EQ(part[m], c[m]) << m;
  for (int m = 100; m < 4 * kN; ++m) ASSERT_EQ(part[m], std::complex<double>(7.0, 7.0)) << m;
  std::fill(part.begin(), part.end(), std::complex<double>(7.0, 7.0));
  four.transform(x.data(), part.data(), 0);
  EXPECT_EQ(part[0], std::complex<double>(7.0, 7.0));  // count 0 writes nothing
  EXPECT_THROW(AnalyticSignal<double>(kN, kFs, bp, 0), DataError);
  EXPECT_THROW(AnalyticSignal<double>(kN, kFs, bp, 65), DataError);
}

TEST(Signal, EnvelopeAndDecibel) {
  const std::vector<std::complex<float>> z = {{3, 4}, {0, 1}, {0, 0}};
  const std::vector<float> e = envelope(z);
  EXPECT_FLOAT_EQ(e[0], 5.0f);
  EXPECT_FLOAT_EQ(e[1], 1.0f);
  std::vector<float> a = {2.0f, 1.0f, 0.0f, 2e-6f};
  toDecibel(a, -60.0f);
  EXPECT_FLOAT_EQ(a[0], 0.0f);
  EXPECT_NEAR(a[1], -6.0206f, 1e-3);
  EXPECT_FLOAT_EQ(a[2], -60.0f);
  EXPECT_FLOAT_EQ(a[3], -60.0f);
  std::vector<float> zero(3, 0.0f);
  toDecibel(zero, -40.0f);
  EXPECT_FLOAT_EQ(zero[1], -40.0f);
}
