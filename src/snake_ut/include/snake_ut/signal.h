/**
 * @file signal.h
 * @brief Band-pass filtering and analytic signal through FFTW (plans made once per length), envelope, dB.
 */
#pragma once

#include <snake_common/options.h>

#include <complex>
#include <string>
#include <vector>

namespace snake_ut {

/** @brief Frequency-domain band-pass with raised-cosine edges, applied with the analytic transform. */
struct BandPassOptions {
  bool enabled = true;  ///< false: analytic signal only
  double low = 1.5e6;   ///< lower -6 dB edge (Hz)
  double high = 8.5e6;  ///< upper -6 dB edge (Hz)
  double taper = 1.0e6; ///< width of each raised-cosine edge (Hz)

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "band_pass") const;
};

/** @brief Loads BandPassOptions (every key optional). @param map e.g. `tfm.band_pass`
 *  @throws snake_common::OptionsError */
BandPassOptions loadBandPass(const snake_common::OptionsReader& map);

/**
 * @brief Analytic signal x + i H{x} of real sequences of one length, optionally band-passed and upsampled.
 *
 * Plans are created in the constructor (FFTW_ESTIMATE, under a process-wide lock since the FFTW planner is
 * not thread-safe) and reused by every transform() call. One object per thread. Real = float or double.
 * With an upsampling factor U > 1 the one-sided spectrum is zero-padded to n U bins before the inverse
 * transform (band-limited interpolation, exact for a band-limited record): output sample m is the analytic
 * signal at time m / (U fs), with the same amplitudes as for U = 1, whose samples it holds at m = U k.
 */
template <typename Real>
class AnalyticSignal {
 public:
  /**
   * @brief Plans the transforms.
   * @param n samples per sequence (>= 2) @param sampling_rate Hz @param band_pass filter applied in the same pass
   * @param upsample output samples per input sample, 1..64 (DataError otherwise)
   */
  AnalyticSignal(int n, double sampling_rate, const BandPassOptions& band_pass = BandPassOptions{},
                 int upsample = 1);
  ~AnalyticSignal();
  AnalyticSignal(const AnalyticSignal&) = delete;
  AnalyticSignal& operator=(const AnalyticSignal&) = delete;

  /**
   * @brief in[0..n) real -> out[0..n U) analytic (band-passed, upsampled). @param in real samples
   * @param out analytic, outputLength() values (or @p count)
   * @param count how many leading output samples to write, clamped to [0, outputLength()]; -1: all
   */
  void transform(const Real* in, std::complex<Real>* out, int count = -1);
  /** @brief Input sequence length n. */
  int length() const { return n_; }
  /** @brief Upsampling factor U. */
  int upsample() const { return upsample_; }
  /** @brief Output samples per transform: n U. */
  int outputLength() const { return n_ * upsample_; }
  /** @brief Frequency-domain gain applied to bin k (0..n/2) (band-pass times analytic factor). @param k bin */
  Real gain(int k) const { return gain_[k]; }

 private:
  int n_;
  int upsample_;
  std::vector<Real> gain_;
  void* real_buf_;
  void* spec_buf_;
  void* out_buf_;
  void* forward_;
  void* inverse_;
};

/** @brief |z| for each element. @param analytic complex samples @return envelope */
std::vector<float> envelope(const std::vector<std::complex<float>>& analytic);

/**
 * @brief 20 log10(a / max a) in place, floored at floor_db; all-zero input gives floor_db everywhere.
 * @param amplitude non-negative amplitudes, replaced by dB @param floor_db lowest value (e.g. -60)
 */
void toDecibel(std::vector<float>& amplitude, float floor_db = -60.0f);

}  // namespace snake_ut
