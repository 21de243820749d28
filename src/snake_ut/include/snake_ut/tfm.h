/**
 * @file tfm.h
 * @brief Total focusing method: I(r) = |sum_i sum_j h_ij(tau_i(r) + tau_j(r))| with h the analytic signal.
 *
 * TfmEngine is the fast CPU engine (float32, fixed-point delay tables cached per setup, reciprocity,
 * pixel tiles x transmitters cache blocking, a std::thread pool). naiveTfm() is the straightforward
 * double-precision reference the engine is tested against.
 */
#pragma once

#include <atomic>
#include <complex>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <snake_common/options.h>

#include "snake_ut/fmc.h"
#include "snake_ut/models.h"
#include "snake_ut/signal.h"

namespace snake_ut {

/** @brief Rectangular image grid in the part: nx columns from x_min to x_max, nz rows from z_min to z_max. */
struct ImagingGrid {
  double x_min = -0.019;  ///< m, first column centre
  double x_max = 0.019;   ///< m, last column centre
  double z_min = 0.002;   ///< m, first row centre
  double z_max = 0.042;   ///< m, last row centre
  int nx = 191;           ///< columns (>= 1)
  int nz = 201;           ///< rows (>= 1)

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "grid") const;
  /** @brief Column spacing (m); 0 for one column. */
  double dx() const { return nx > 1 ? (x_max - x_min) / (nx - 1) : 0.0; }
  /** @brief Row spacing (m); 0 for one row. */
  double dz() const { return nz > 1 ? (z_max - z_min) / (nz - 1) : 0.0; }
  /** @brief x of column ix. @param ix column */
  double x(int ix) const { return x_min + ix * dx(); }
  /** @brief z of row iz. @param iz row */
  double z(int iz) const { return z_min + iz * dz(); }
  /** @brief Number of pixels. */
  std::size_t pixels() const { return static_cast<std::size_t>(nx) * nz; }
  /** @brief Grid of nx x nz pixels centred on (xc, zc) with spacing d. @param xc @param zc @param d m
   *  @param nx columns @param nz rows */
  static ImagingGrid centred(double xc, double zc, double d, int nx, int nz);
};

/** @brief Full matrix: all N^2 A-scans; half: h_ij + h_ji summed once (same image for FMC, half the work). */
enum class MatrixMode { kFull, kHalf };

/**
 * @brief How a pair's sample at the delay tau_i + tau_j is read from its (upsampled) analytic record.
 *
 * kNearest: the nearest sample, round half up (one load and one add per pair-pixel); on a record upsampled
 * by U the time error is at most 1 / (2 U fs), a phase error of at most pi f / (U fs) (0.13 rad at 5 MHz for
 * fs = 60 MHz, U = 2) and no amplitude loss. kLinear: linear interpolation between the two neighbouring
 * samples, which loses up to 1 - cos(pi f / (U fs)) of the amplitude between samples (3.4 % at 5 MHz, 8.6 % at
 * 8 MHz for U = 1).
 */
enum class TfmInterpolation { kNearest, kLinear };

/** @brief Engine options. */
struct TfmOptions {
  ImagingGrid grid;                       ///< pixels
  MatrixMode matrix = MatrixMode::kHalf;  ///< reciprocity
  int threads = 0;                        ///< worker threads, 0: hardware concurrency
  int tile_pixels = 1024;                 ///< pixels per cache tile (multiple of 8)
  bool portable_kernel = false;           ///< true: always the generic C++ inner loop (tests, comparisons)
  BandPassOptions band_pass;              ///< applied with the analytic transform
  /// YAML `interpolation: nearest | linear`; nearest on the x2 record is faster and more accurate than linear
  /// on the raw one (src/snake_ut/README.md "TFM engine (CPU)").
  TfmInterpolation interpolation = TfmInterpolation::kNearest;
  /// YAML `upsample`: the analytic record is upsampled by this integer factor (1..8, band-limited: zero-padded
  /// spectrum) before the delay-and-sum; applies to both interpolations. Memory grows with it (pairs x samples x U).
  int upsample = 2;

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "tfm") const;
};

/** @brief Everything config/tfm.yaml describes: engine options and the acoustic setup without the probe. */
struct TfmConfig {
  TfmOptions tfm;       ///< `tfm:` map
  AcousticSetup setup;  ///< `couplant:`, `front_surface:`, `specimen:`, `wave_mode` (probe from its own file)
};

/** @brief What a config/tfm.yaml style file gives, with what it leaves to the caller (tfm_image fills the gaps
 *  from the MFMC file it images). */
struct TfmSetupFile {
  TfmOptions tfm;                  ///< `tfm:` map
  AcousticSetup setup;             ///< `couplant:`, `front_surface:`, `specimen:`, `wave_mode` (default probe)
  bool couplant_x_offset = false;  ///< the file fixes couplant.x_offset
  bool specimen_velocity = false;  ///< the file gives the part velocity of the chosen wave mode (c_l or c_s)
  bool has_tfm = false;            ///< the file has a `tfm:` map (else `tfm` holds the engine's defaults)
};

/// @name Loaders
/// Through snake_common::OptionsReader; each validates what it read and throws snake_common::OptionsError naming
/// the file and the key path (the reader's path is the prefix).
/// @{
/** @brief TfmOptions of a `tfm:` map (every key optional). @param map reader of the map */
TfmOptions loadTfmOptions(const snake_common::OptionsReader& map);
/** @brief An ImagingGrid of a `grid:` map (every key optional). @param map reader of the map */
ImagingGrid loadImagingGrid(const snake_common::OptionsReader& map);
/** @brief The top-level `wave_mode` key: longitudinal (default) or shear. @param root reader of the file */
WaveMode loadWaveMode(const snake_common::OptionsReader& root);
/**
 * @brief A whole config/tfm.yaml style document: `tfm:` (required unless @p require_tfm is false: then absent means
 *        the engine's defaults), `couplant:`, `front_surface:`, `specimen:`, `wave_mode` (optional);
 *        `forward_model:` is left to loadForwardModelFile(); any other key is refused.
 * @param root reader of the document (its finish() is called)
 * @param require_tfm true (every caller but tfm_image): a document without `tfm:` is refused
 */
TfmSetupFile loadTfmSetup(const snake_common::OptionsReader& root, bool require_tfm = true);
/**
 * @brief Loads config/tfm.yaml style files and a probe file into one validated TfmConfig.
 * @param tfm_path file for loadTfmSetup() @param probe_path file for loadProbeFile()
 */
TfmConfig loadTfmConfigFiles(const std::string& tfm_path, const std::string& probe_path);
/// @}

/** @brief A TFM amplitude image, row-major: value(ix, iz) = amplitude[iz * nx + ix]. */
struct TfmImage {
  ImagingGrid grid;              ///< where the pixels are
  std::vector<float> amplitude;  ///< |sum| per pixel

  /** @brief Amplitude at column ix, row iz. */
  float at(int ix, int iz) const { return amplitude[static_cast<std::size_t>(iz) * grid.nx + ix]; }
};

/** @brief Per-frame timings of the last TfmEngine::form call (s). */
struct TfmTimings {
  double delay_table = 0.0;  ///< 0 when the cached table was reused
  double preprocess = 0.0;   ///< symmetrise + band-pass + analytic signal
  double sum = 0.0;          ///< delay-and-sum kernel
};

/**
 * @brief Fast multi-threaded CPU TFM engine.
 *
 * Delays tau_e(r) * fs are kept per element and pixel as 16.16 fixed-point integers, per tile in blocks of
 * 8 pixels x all elements so that the receivers of one block stream contiguously past the kernel;
 * the table is rebuilt only when delayTableSignature() or the tile size changes.
 * Delays are in units of the upsampled record's samples (TfmOptions::upsample). The analytic A-scans are
 * upsampled and zero-padded so that every delay sum of the grid indexes valid memory, which keeps the inner
 * loop free of branches; the padded record must stay within 65,536 samples (16-bit sample indices, DataError
 * otherwise). Nearest sample (index (d_i + d_j + 2^15) >> 16) or linear interpolation (TfmOptions::interpolation).
 */
class TfmEngine {
 public:
  /** @brief Validates options (snake_common::OptionsError) and starts no threads yet. @param options engine options */
  explicit TfmEngine(const TfmOptions& options);
  ~TfmEngine();

  /**
   * @brief Forms the image of one frame. Throws DataError when the FMC does not match the probe.
   * @param fmc N x N FMC frame @param setup acoustic setup (validated)
   */
  TfmImage form(const FmcData& fmc, const AcousticSetup& setup);

  /** @brief Options in force. */
  const TfmOptions& options() const { return options_; }
  /** @brief Worker threads used. */
  int threads() const { return threads_; }
  /** @brief How many times the delay table has been (re)built. */
  int delayTableBuilds() const { return builds_; }
  /** @brief Timings of the last form() call. */
  const TfmTimings& lastTimings() const { return timings_; }
  /**
   * @brief Inner loop in use: "avx2-nearest" / "avx2-fma" (linear), chosen at run time when the CPU has
   *        AVX2 (+ BMI1 / FMA), else "generic-nearest" / "generic".
   */
  std::string kernelName() const;

 private:
  struct Cache;
  void buildDelays(const AcousticSetup& setup, const FmcData& fmc);
  void preprocess(const FmcData& fmc);
  template <typename F>
  void parallelFor(int count, F&& body);

  TfmOptions options_;
  int threads_;
  int builds_ = 0;
  TfmTimings timings_;
  std::unique_ptr<Cache> cache_;
};

/**
 * @brief Everything a TFM delay table depends on (probe, couplant, specimen, wave mode, surface, grid, sampling
 *        rate, start time, A-scan length) as numbers: TfmEngine rebuilds its table when this changes.
 * @param setup acoustic setup @param grid pixels @param fmc frame (only its timing and size are used)
 */
std::vector<double> delayTableSignature(const AcousticSetup& setup, const ImagingGrid& grid, const FmcData& fmc);
/** @brief True when two delayTableSignature() results are equal (NaN equals NaN). @param a @param b signatures */
bool sameDelayTableSignature(const std::vector<double>& a, const std::vector<double>& b);

/**
 * @brief Straightforward double-precision reference TFM: full matrix, delays traced per pixel and element, on
 *        the analytic record upsampled by options.upsample (AnalyticSignal<double>); nearest sample (round half
 *        up of the exact delay) or linear interpolation as options.interpolation says; zero outside the record.
 * @param fmc frame @param setup acoustic setup
 * @param options grid, band_pass, interpolation and upsample (here 1..64, finer references allowed) as for the
 *        engine (matrix, threads, tiles unused)
 * @param pixel_subset if non-empty, only these flat pixel indices are computed (others are 0)
 * @param delays kExact: the pair delay tau_i + tau_j in double; kEngineRounding: each element's delay first
 *        rounded to 2^-16 sample as TfmEngine stores it (16.16 fixed point).  The nearest lookup of the two differs
 *        only where the exact pair delay lies within 2^-16 sample of a rounding boundary (about 1 pair in 10^5):
 *        there the engine takes the neighbouring sample, a few 1e-4 of the peak.
 */
enum class NaiveDelays { kExact, kEngineRounding };
TfmImage naiveTfm(const FmcData& fmc, const AcousticSetup& setup, const TfmOptions& options,
                  const std::vector<std::size_t>& pixel_subset = {}, NaiveDelays delays = NaiveDelays::kExact);

}  // namespace snake_ut
