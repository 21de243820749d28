#include "snake_ut/signal.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>

#include "fftw_lock.h"
#include "options_util.h"
#include "snake_ut/errors.h"

namespace snake_ut {

using detail::joinKey;
using detail::require;

void BandPassOptions::validate(const std::string& p) const {
  if (!enabled) return;
  require(std::isfinite(low) && low >= 0, joinKey(p, "low"), "must be >= 0 Hz");
  require(std::isfinite(high) && high > low, joinKey(p, "high"), "must exceed low");
  require(std::isfinite(taper) && taper >= 0 && taper <= 2 * (high - low), joinKey(p, "taper"),
          "must be in [0, 2 (high - low)] Hz");
}

BandPassOptions loadBandPass(const snake_common::OptionsReader& r) {
  BandPassOptions b;
  b.enabled = r.get<bool>("enabled", b.enabled);
  b.low = r.get<double>("low", b.low);
  b.high = r.get<double>("high", b.high);
  b.taper = r.get<double>("taper", b.taper);
  detail::validateIn(r, [&] { b.validate(r.path()); });
  return b;
}

namespace detail {
// The FFTW planner keeps global state and is not thread-safe; execution of distinct plans is.
std::mutex& fftwPlannerMutex() {
  static std::mutex m;
  return m;
}
}  // namespace detail

namespace {
using detail::fftwPlannerMutex;
std::mutex& plannerMutex() { return fftwPlannerMutex(); }

template <typename Real>
struct Fftw;

template <>
struct Fftw<float> {
  using Complex = fftwf_complex;
  using Plan = fftwf_plan;
  static void* alloc(std::size_t bytes) { return fftwf_malloc(bytes); }
  static void release(void* p) { fftwf_free(p); }
  static Plan r2c(int n, float* in, Complex* out) { return fftwf_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE); }
  static Plan c2c(int n, Complex* in, Complex* out) {
    return fftwf_plan_dft_1d(n, in, out, FFTW_BACKWARD, FFTW_ESTIMATE);
  }
  static void execute(void* p) { fftwf_execute(static_cast<Plan>(p)); }
  static void destroy(void* p) { fftwf_destroy_plan(static_cast<Plan>(p)); }
};

template <>
struct Fftw<double> {
  using Complex = fftw_complex;
  using Plan = fftw_plan;
  static void* alloc(std::size_t bytes) { return fftw_malloc(bytes); }
  static void release(void* p) { fftw_free(p); }
  static Plan r2c(int n, double* in, Complex* out) { return fftw_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE); }
  static Plan c2c(int n, Complex* in, Complex* out) {
    return fftw_plan_dft_1d(n, in, out, FFTW_BACKWARD, FFTW_ESTIMATE);
  }
  static void execute(void* p) { fftw_execute(static_cast<Plan>(p)); }
  static void destroy(void* p) { fftw_destroy_plan(static_cast<Plan>(p)); }
};

double bandGain(const BandPassOptions& b, double f) {
  if (!b.enabled) return 1.0;
  auto edge = [&](double x, double centre) {  // 0 below, 1 above, 0.5 at centre
    if (b.taper <= 0) return x >= centre ? 1.0 : 0.0;
    const double u = (x - (centre - 0.5 * b.taper)) / b.taper;
    if (u <= 0) return 0.0;
    if (u >= 1) return 1.0;
    return 0.5 * (1.0 - std::cos(M_PI * u));
  };
  return edge(f, b.low) * (1.0 - edge(f, b.high));
}

}  // namespace

template <typename Real>
AnalyticSignal<Real>::AnalyticSignal(int n, double fs, const BandPassOptions& band_pass, int upsample)
    : n_(n), upsample_(upsample) {
  if (n < 2) throw DataError("AnalyticSignal: length must be >= 2");
  if (!(fs > 0)) throw DataError("AnalyticSignal: sampling rate must be > 0");
  if (upsample < 1 || upsample > 64) throw DataError("AnalyticSignal: upsampling factor must be in [1, 64]");
  if (n > (1 << 30) / upsample) throw DataError("AnalyticSignal: length x upsampling factor is too large");
  band_pass.validate();
  using F = Fftw<Real>;
  const int half = n / 2;
  gain_.assign(half + 1, 0);
  for (int k = 0; k <= half; ++k) {
    // One-sided spectrum doubled except DC and Nyquist, and 1/n for the unnormalised FFTW inverse (1/n, not
    // 1/(n U), also when upsampling: the zero-padded inverse sums the same bins, so amplitudes are unchanged).
    const double one_sided = (k == 0 || (n % 2 == 0 && k == half)) ? 1.0 : 2.0;
    gain_[k] = static_cast<Real>(one_sided * bandGain(band_pass, k * fs / n) / n);
  }
  const int m = n * upsample;
  real_buf_ = F::alloc(sizeof(Real) * n);
  spec_buf_ = F::alloc(sizeof(typename F::Complex) * m);
  out_buf_ = F::alloc(sizeof(typename F::Complex) * m);
  std::lock_guard<std::mutex> lock(plannerMutex());
  forward_ = F::r2c(n, static_cast<Real*>(real_buf_), static_cast<typename F::Complex*>(spec_buf_));
  inverse_ = F::c2c(m, static_cast<typename F::Complex*>(spec_buf_), static_cast<typename F::Complex*>(out_buf_));
}

template <typename Real>
AnalyticSignal<Real>::~AnalyticSignal() {
  using F = Fftw<Real>;
  {
    std::lock_guard<std::mutex> lock(plannerMutex());
    F::destroy(forward_);
    F::destroy(inverse_);
  }
  F::release(real_buf_);
  F::release(spec_buf_);
  F::release(out_buf_);
}

template <typename Real>
void AnalyticSignal<Real>::transform(const Real* in, std::complex<Real>* out, int count) {
  using F = Fftw<Real>;
  std::memcpy(real_buf_, in, sizeof(Real) * n_);
  F::execute(forward_);
  Real* spec = static_cast<Real*>(spec_buf_);
  const int half = n_ / 2;
  for (int k = 0; k <= half; ++k) {
    spec[2 * k] *= gain_[k];
    spec[2 * k + 1] *= gain_[k];
  }
  // Negative frequencies zeroed (analytic), and with upsampling the bins above n / 2 of the longer inverse too.
  const int m = n_ * upsample_;
  std::fill(spec + 2 * (half + 1), spec + 2 * m, Real(0));
  F::execute(inverse_);
  const int written = count < 0 ? m : std::min(count, m);
  std::memcpy(out, out_buf_, sizeof(std::complex<Real>) * written);
}

template class AnalyticSignal<float>;
template class AnalyticSignal<double>;

std::vector<float> envelope(const std::vector<std::complex<float>>& analytic) {
  std::vector<float> e(analytic.size());
  for (std::size_t i = 0; i < analytic.size(); ++i) e[i] = std::abs(analytic[i]);
  return e;
}

void toDecibel(std::vector<float>& a, float floor_db) {
  float peak = 0.0f;
  for (float v : a) peak = std::max(peak, v);
  for (float& v : a) {
    v = (peak > 0.0f && v > 0.0f) ? std::max(floor_db, 20.0f * std::log10(v / peak)) : floor_db;
  }
}

}  // namespace snake_ut
