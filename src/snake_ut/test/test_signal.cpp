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
