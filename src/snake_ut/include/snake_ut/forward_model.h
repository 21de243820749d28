/**
 * @file forward_model.h
 * @brief Synthetic FMC for the instrument emulator and the tests.
 *
 * Each echo is built in the frequency domain, so sub-sample delays and frequency-dependent attenuation
 * are exact: S_ij(f) = P(f) sum_echo A_echo exp(-alpha(f) L_part) exp(-i 2 pi f t_echo), with
 * - P(f): a Gaussian-windowed cosine pulse at the probe's centre frequency whose -6 dB fractional bandwidth
 *   is the probe's bandwidth;
 * - A_echo = scattering strength x D_tx D_rx x T_tx T_rx x spreading, where D(theta) = sinc(pi w sin theta /
 *   lambda_1) is the element directivity (w the element width, lambda_1 the couplant wavelength at the centre
 *   frequency), T the plane-wave pressure transmission coefficients across the front surface (0 past the
 *   critical angle), and spreading 1 / sqrt(r_eff) per leg (2-D cylindrical spreading; through an
 *   interface r_eff = r1 + r2 (c2 / c1) cos^2(theta1) / cos^2(theta2));
 * - alpha(f) = specimen attenuation law, L_part the path length in the part.
 * Then white Gaussian noise, gain and quantisation to `bits` (12) at the sampling rate (60 MHz).
 */
#pragma once

#include <snake_common/options.h>

#include <cstdint>
#include <string>
#include <vector>

#include "snake_ut/fmc.h"
#include "snake_ut/models.h"
#include "snake_ut/ray_tracing.h"

namespace YAML {
class Node;
}

namespace snake_ut {

/** @brief Kinds of reflector. */
enum class DefectType {
  kPoint,            ///< ideal omnidirectional point scatterer of unit strength
  kSideDrilledHole,  ///< cylinder along the elevation axis: omnidirectional, strength sqrt(radius / 2)
  kFlatBottomHole,   ///< flat face of `diameter` facing the probe (normal -z): specular, strip directivity
  kNotch,            ///< vertical planar notch of `height` rising from `position`: corner + tip echoes
};

/** @brief A reflector in the part. */
struct Defect {
  DefectType type = DefectType::kSideDrilledHole;  ///< kind
  Point2 position;           ///< SDH/point: centre; FBH: centre of the flat face; notch: foot (on the back wall)
  double diameter = 1.0e-3;  ///< SDH / FBH diameter (m)
  double height = 1.0e-3;    ///< notch height (m)
  double amplitude = 1.0;    ///< extra strength factor
};

/** @brief Forward-model options. */
struct ForwardModelOptions {
  double sampling_rate = 60e6;   ///< Hz (the module's A/D)
  int samples = 2048;            ///< per A-scan
  double start_time = 0.0;       ///< s, time of the first sample
  bool front_wall = true;        ///< couplant/part interface echo (wedge, immersion)
  bool back_wall = true;         ///< back-wall echo (planar back wall at specimen.thickness)
  bool coupling_loss = false;    ///< couplant lost: no energy enters the part, the interface reflects fully
  double noise_rms = 1e-3;       ///< white noise rms (fraction of full scale), before quantisation
  double gain_db = 0.0;          ///< receiver gain applied to echoes and noise alike
  int bits = 12;                 ///< A/D resolution; 0: keep float samples
  std::uint32_t seed = 1;        ///< noise seed (deterministic)
  double reference_distance = 1e-3;  ///< m, spreading normalisation (1/sqrt(r / reference_distance))

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "forward_model") const;
};

/** @brief ForwardModelOptions of a `forward_model:` map (every key optional). @param map reader of the map
 *  @throws snake_common::OptionsError naming the key path */
ForwardModelOptions loadForwardModelOptions(const snake_common::OptionsReader& map);
/**
 * @brief The same from an already parsed YAML map (kept for callers that hold a node); unknown keys are refused.
 * @param node the map (absent or null: OptionsError kMissing) @param prefix its key path in errors
 */
ForwardModelOptions loadForwardModelOptions(const YAML::Node& node, const std::string& prefix = "forward_model");
/** @brief The `forward_model:` map of a config/tfm.yaml style file (other top-level keys are not read).
 *  @param path YAML file @throws snake_common::OptionsError naming the file and the key path */
ForwardModelOptions loadForwardModelFile(const std::string& path);

/** @brief The defects listed under @p key of @p parent (a list of maps: `type` sdh | fbh | notch | point, default
 *  sdh; `x`, `z` required; `diameter`, `height`, `amplitude` optional); none when the key is absent.
 *  @param parent reader of the map holding the list @param key its key @throws snake_common::OptionsError */
std::vector<Defect> loadDefects(const snake_common::OptionsReader& parent, const std::string& key = "defects");

/** @brief Synthesises FMC frames for one setup. */
class FmcSimulator {
 public:
  /** @brief Validates (snake_common::OptionsError) and precomputes the pulse spectrum.
   *  @param setup acoustics @param options model */
  FmcSimulator(const AcousticSetup& setup, const ForwardModelOptions& options);

  /** @brief One FMC frame (int16 when bits > 0, float otherwise). @param defects reflectors @param frame noise
   *  realisation index (seed + frame) */
  FmcData simulate(const std::vector<Defect>& defects, std::uint32_t frame = 0) const;

  /** @brief Noise-free float amplitude of one echo path for tests: tx/rx element, point scatterer of unit
   *  strength at p. @param tx element @param rx element @param p point @return linear amplitude */
  double pointEchoAmplitude(int tx, int rx, const Point2& p) const;

  /** @brief Pulse standard deviation of the Gaussian window (s). */
  double pulseSigma() const { return sigma_t_; }

 private:
  struct Echo {
    double time, amplitude, part_length;
  };
  struct Leg {
    double time = 0, part_length = 0;  // s, m
    double directivity = 1, transmission = 1, r_eff = 1;  // D, T, effective cylindrical spreading distance (m)
    double sin_at_point = 0;  // x component of the unit direction at the point towards the element
    double factor(double ref) const;  // D T / sqrt(r_eff / ref)
  };
  Leg leg(const Point2& e, const Point2& p) const;
  void addScatterer(int tx, int rx, const Defect& d, std::vector<Echo>* echoes) const;
  void addWalls(int tx, int rx, std::vector<Echo>* echoes) const;

  AcousticSetup setup_;
  RaySolver solver_;
  ForwardModelOptions options_;
  std::vector<Point2> elements_;
  double sigma_t_;
  int n_fft_;
};

}  // namespace snake_ut
