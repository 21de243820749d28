/**
 * @file tfm_cuda.h
 * @brief Optional CUDA backend of the TFM engine: the TfmEngine::form contract with the delay-and-sum on a GPU.
 *
 * Built with CUDA only where CMake finds a CUDA compiler (cmake/cuda.cmake, which then defines
 * SNAKE_UT_HAVE_CUDA); elsewhere the same class exists, available() is false and form() throws CudaError, so
 * callers and tests compile everywhere.
 */
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "snake_ut/fmc.h"
#include "snake_ut/models.h"
#include "snake_ut/tfm.h"

namespace snake_ut {

/** @brief The CUDA backend cannot run: built without CUDA, no usable device, or a CUDA call failed. */
class CudaError : public std::runtime_error {
 public:
  /** @brief Builds the error. @param what what failed and why */
  explicit CudaError(const std::string& what) : std::runtime_error(what) {}
};

/**
 * @brief TFM on a CUDA GPU with the same form(fmc, setup) -> TfmImage contract as TfmEngine.
 *
 * Delays tau_e(r) * fs U (U = options.upsample) are traced on the CPU by RaySolver (options.threads workers),
 * stored as 16.16 fixed-point integers per element and pixel exactly as TfmEngine rounds them (at most 15000
 * upsampled samples per element, DataError beyond), cached per setup (rebuilt when delayTableSignature()
 * changes, as TfmEngine) and uploaded once. Each frame the analytic signal (band-pass included, upsampled x U)
 * is formed on the CPU with AnalyticSignal<float>, half or full matrix as TfmEngine does (half: h_ij + h_ji
 * summed once); the pairs are uploaded in chunks from pinned memory while the CPU works on the next chunk, and
 * the GPU sums each chunk into a complex accumulator per pixel (options.interpolation: nearest sample, round
 * half up, or linear interpolation; zero outside the record), then takes |.|.
 * The constructor never touches the GPU: a missing device is reported by form() (CudaError).
 * Not thread-safe: one object per thread.
 */
class TfmEngineCuda {
 public:
  /**
   * @brief Validates options (snake_common::OptionsError). tile_pixels and portable_kernel do not apply here.
   * @param options engine options (grid, matrix, threads for the CPU part, band_pass)
   * @param device CUDA device ordinal (>= 0)
   */
  explicit TfmEngineCuda(const TfmOptions& options, int device = 0);
  ~TfmEngineCuda();
  TfmEngineCuda(const TfmEngineCuda&) = delete;
  TfmEngineCuda& operator=(const TfmEngineCuda&) = delete;

  /**
   * @brief Forms the image of one frame. Throws DataError when the FMC does not match the probe and
   *        CudaError when the GPU cannot be used (built without CUDA, no device, a CUDA call failed).
   * @param fmc N x N FMC frame @param setup acoustic setup (validated)
   */
  TfmImage form(const FmcData& fmc, const AcousticSetup& setup);

  /** @brief Options in force. */
  const TfmOptions& options() const { return options_; }
  /** @brief CPU worker threads used for delay tables and the analytic signal. */
  int threads() const { return threads_; }
  /** @brief How many times the delay table has been (re)built and uploaded. */
  int delayTableBuilds() const { return builds_; }
  /**
   * @brief Timings of the last form() call: delay_table (0 when cached), preprocess (until the CPU has
   *        formed every analytic A-scan; uploads and sums of earlier chunks overlap it), sum (the rest:
   *        the last chunks' upload and sum, |.| and the image download).
   */
  const TfmTimings& lastTimings() const { return timings_; }
  /** @brief Name of the device in use ("" before the first successful form()). */
  const std::string& deviceName() const { return device_name_; }

  /** @brief True when built with CUDA and at least one usable device is present. */
  static bool available();
  /** @brief Why available() is false ("" when it is true). */
  static std::string unavailableReason();

 private:
  struct Impl;
  TfmOptions options_;
  int device_;
  int threads_;
  int builds_ = 0;
  TfmTimings timings_;
  std::string device_name_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace snake_ut
