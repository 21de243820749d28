/**
 * @file fmc.h
 * @brief Full-matrix-capture container: N_tx x N_rx A-scans of N_t samples, int16 or float.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace snake_ut {

/** @brief Storage type of the FMC samples. */
enum class SampleFormat { kInt16, kFloat32 };

/**
 * @brief FMC data in transmitter-major order: sample (tx, rx, t) at index (tx * N_rx + rx) * N_t + t.
 *
 * int16 data carry a scale (physical units per LSB) so sample() returns physical amplitudes in both formats.
 * Time of sample t is start_time + t / sampling_rate.
 */
class FmcData {
 public:
  FmcData() = default;
  /**
   * @brief Allocates zeroed data; throws DataError on non-positive sizes or rate.
   * @param n_tx transmitters @param n_rx receivers @param n_t samples per A-scan
   * @param sampling_rate Hz @param start_time s, time of sample 0 after the transmit trigger
   * @param format int16 or float storage @param int16_scale physical units per LSB (int16 only)
   */
  FmcData(int n_tx, int n_rx, int n_t, double sampling_rate, double start_time, SampleFormat format,
          double int16_scale = 1.0);

  /** @brief Number of transmitters. */
  int txCount() const { return n_tx_; }
  /** @brief Number of receivers. */
  int rxCount() const { return n_rx_; }
  /** @brief Samples per A-scan. */
  int sampleCount() const { return n_t_; }
  /** @brief Sampling rate (Hz). */
  double samplingRate() const { return fs_; }
  /** @brief Time of sample 0 (s). */
  double startTime() const { return t0_; }
  /** @brief Storage format. */
  SampleFormat format() const { return format_; }
  /** @brief Physical units per LSB for int16 data (1 for float data). */
  double int16Scale() const { return scale_; }

  /** @brief Flat index of (tx, rx, t). */
  std::size_t index(int tx, int rx, int t) const { return (static_cast<std::size_t>(tx) * n_rx_ + rx) * n_t_ + t; }
  /** @brief Sample in physical units. @param tx transmitter @param rx receiver @param t sample */
  float sample(int tx, int rx, int t) const {
    return format_ == SampleFormat::kFloat32 ? f32_[index(tx, rx, t)]
                                             : static_cast<float>(i16_[index(tx, rx, t)] * scale_);
  }
  /** @brief Copies one A-scan, in physical units, into out[0..N_t). @param tx @param rx @param out */
  void ascan(int tx, int rx, float* out) const;

  /** @brief Mutable float samples; throws DataError for int16 data. */
  float* floatData();
  /** @brief Float samples; throws DataError for int16 data. */
  const float* floatData() const;
  /** @brief Mutable int16 samples; throws DataError for float data. */
  int16_t* int16Data();
  /** @brief int16 samples; throws DataError for float data. */
  const int16_t* int16Data() const;

 private:
  int n_tx_ = 0, n_rx_ = 0, n_t_ = 0;
  double fs_ = 0.0, t0_ = 0.0, scale_ = 1.0;
  SampleFormat format_ = SampleFormat::kFloat32;
  std::vector<float> f32_;
  std::vector<int16_t> i16_;
};

}  // namespace snake_ut
