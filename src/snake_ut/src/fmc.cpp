#include "snake_ut/fmc.h"

#include <cmath>

#include "snake_ut/errors.h"

namespace snake_ut {

FmcData::FmcData(int n_tx, int n_rx, int n_t, double sampling_rate, double start_time, SampleFormat format,
                 double int16_scale)
    : n_tx_(n_tx), n_rx_(n_rx), n_t_(n_t), fs_(sampling_rate), t0_(start_time), scale_(int16_scale), format_(format) {
  if (n_tx <= 0 || n_rx <= 0 || n_t <= 0) throw DataError("FmcData: sizes must be positive");
  if (!(sampling_rate > 0) || !std::isfinite(sampling_rate)) throw DataError("FmcData: sampling rate must be > 0");
  if (!std::isfinite(start_time)) throw DataError("FmcData: start time must be finite");
  if (format == SampleFormat::kInt16 && !(int16_scale > 0)) throw DataError("FmcData: int16 scale must be > 0");
  if (format == SampleFormat::kFloat32) scale_ = 1.0;
  const std::size_t n = static_cast<std::size_t>(n_tx) * n_rx * n_t;
  if (format == SampleFormat::kFloat32) {
    f32_.assign(n, 0.0f);
  } else {
    i16_.assign(n, 0);
  }
}

void FmcData::ascan(int tx, int rx, float* out) const {
  if (tx < 0 || tx >= n_tx_ || rx < 0 || rx >= n_rx_) throw DataError("FmcData::ascan: index out of range");
  const std::size_t base = index(tx, rx, 0);
  if (format_ == SampleFormat::kFloat32) {
    for (int t = 0; t < n_t_; ++t) out[t] = f32_[base + t];
  } else {
    const float s = static_cast<float>(scale_);
    for (int t = 0; t < n_t_; ++t) out[t] = i16_[base + t] * s;
  }
}

float* FmcData::floatData() {
  if (format_ != SampleFormat::kFloat32) throw DataError("FmcData: samples are int16, not float");
  return f32_.data();
}
const float* FmcData::floatData() const {
  if (format_ != SampleFormat::kFloat32) throw DataError("FmcData: samples are int16, not float");
  return f32_.data();
}
int16_t* FmcData::int16Data() {
  if (format_ != SampleFormat::kInt16) throw DataError("FmcData: samples are float, not int16");
  return i16_.data();
}
const int16_t* FmcData::int16Data() const {
  if (format_ != SampleFormat::kInt16) throw DataError("FmcData: samples are float, not int16");
  return i16_.data();
}

}  // namespace snake_ut
