/**
 * @file models.h
 * @brief Probe, couplant (wedge / water path), specimen and front-surface models, with YAML loading.
 *
 * Coordinates are 2-D in the imaging plane: x along the element row, z into the part. The part's
 * front surface passes through z = 0 at x = 0 (planar: the whole line z = 0); the part is at z > 0.
 * All values are SI (m, s, m/s, Hz, Np/m); YAML angles carry a `_deg` suffix.
 */
#pragma once

#include <snake_common/options.h>

#include <limits>
#include <string>
#include <vector>

namespace snake_ut {

/** @brief A point in the imaging plane (m). */
struct Point2 {
  double x = 0.0;  ///< along the element row
  double z = 0.0;  ///< into the part
};

/** @brief A linear phased array (default: Olympus 5L64). */
struct LinearArray {
  std::string name = "5L64";        ///< catalogue name
  int elements = 64;                ///< number of elements
  double pitch = 0.6e-3;            ///< element centre spacing (m)
  double element_width = 0.5e-3;    ///< active width of one element along the row (m), <= pitch
  double elevation = 10.0e-3;       ///< element length across the row (m)
  double centre_frequency = 5.0e6;  ///< Hz
  double bandwidth = 0.6;           ///< fractional -6 dB bandwidth (0..2)

  /** @brief Throws snake_common::OptionsError naming the key of the first invalid field. @param prefix key prefix */
  void validate(const std::string& prefix = "probe") const;
  /** @brief Active aperture, first to last element edge (m). */
  double aperture() const { return (elements - 1) * pitch + element_width; }
};

/** @brief How the probe couples to the part. */
enum class CouplingType {
  kContact,    ///< elements sit on the front surface
  kWedge,      ///< solid wedge (e.g. Rexolite) between elements and part
  kImmersion,  ///< water path between elements and part
};

/**
 * @brief The first medium: contact, wedge or water path.
 *
 * Element e (0-based) sits at x_e = x_offset + e * pitch * cos(angle),
 * z_e = -(height + e * pitch * sin(angle)): `height` is the first element's centre above z = 0.
 */
struct Couplant {
  CouplingType type = CouplingType::kContact;                  ///< contact, wedge or immersion
  double velocity = 2330.0;                                    ///< longitudinal velocity of the first medium (m/s)
  double density = 1180.0;                                     ///< kg/m^3 (impedance for transmission/reflection)
  double angle = 0.0;                                          ///< wedge angle (rad), 0 for a delay line / water
  double height = 0.0;                                         ///< first element's centre above the surface (m)
  double x_offset = std::numeric_limits<double>::quiet_NaN();  ///< x of the first element (m); NaN: centre the array

  /** @brief Throws snake_common::OptionsError naming the key of the first invalid field. @param prefix key prefix */
  void validate(const std::string& prefix = "couplant") const;
};

/** @brief Which bulk wave images the part. */
enum class WaveMode { kLongitudinal, kShear };

/** @brief Isotropic specimen. */
struct Specimen {
  std::string material = "steel";     ///< free text
  double c_l = 5900.0;                ///< longitudinal velocity (m/s)
  double c_s = 3230.0;                ///< shear velocity (m/s)
  double density = 7850.0;            ///< kg/m^3
  double attenuation = 2.0;           ///< amplitude attenuation at reference_frequency (Np/m)
  double reference_frequency = 5e6;   ///< Hz
  double attenuation_exponent = 1.0;  ///< alpha(f) = attenuation * (f / reference_frequency)^exponent
  double thickness = 0.040;           ///< back wall at z = thickness (m)

  /** @brief Throws snake_common::OptionsError naming the key of the first invalid field. @param prefix key prefix */
  void validate(const std::string& prefix = "specimen") const;
  /** @brief Velocity of the chosen wave mode. @param mode longitudinal or shear */
  double velocity(WaveMode mode) const { return mode == WaveMode::kShear ? c_s : c_l; }
  /** @brief Amplitude attenuation coefficient at frequency f (Np/m). @param f Hz */
  double alpha(double f) const;
};

/**
 * @brief The part's front surface: planar (z = 0) or a polyline with strictly increasing x.
 *
 * Outside the polyline's x range the first/last segment is not extended: rays must cross it.
 */
struct FrontSurface {
  bool planar = true;          ///< true: the line z = 0
  std::vector<Point2> points;  ///< polyline vertices when !planar (>= 2, x strictly increasing)

  /** @brief Throws snake_common::OptionsError naming the key of the first invalid field. @param prefix key prefix */
  void validate(const std::string& prefix = "front_surface") const;
  /** @brief Surface height at x (planar: 0; polyline: linear between vertices, clamped). @param x m */
  double heightAt(double x) const;
  /** @brief A circular-arc polyline (convex toward the probe when radius > 0) for tests and scenes.
   *  @param radius signed radius of curvature (m), centre at (0, radius)
   *  @param x_min left end (m) @param x_max right end (m) @param segments number of segments */
  static FrontSurface arc(double radius, double x_min, double x_max, int segments);
};

/** @brief The full acoustic setup: probe on its couplant over a specimen. */
struct AcousticSetup {
  LinearArray probe;                        ///< the array
  Couplant couplant;                        ///< contact, wedge or water path
  FrontSurface surface;                     ///< part front surface
  Specimen specimen;                        ///< the part
  WaveMode mode = WaveMode::kLongitudinal;  ///< imaging wave mode in the part

  /** @brief Validates every member; throws snake_common::OptionsError. */
  void validate() const;
  /**
   * @brief Element centre positions in the imaging plane (m): contact arrays at z = 0, wedge and water paths as
   *        Couplant describes; the first element at x = couplant.x_offset, or the array centred on x = 0 when it is
   *        NaN (every couplant type).
   */
  std::vector<Point2> elementPositions() const;
  /** @brief Velocity in the part for the configured wave mode (m/s). */
  double partVelocity() const { return specimen.velocity(mode); }
};

/// @name Loaders
/// Each reads one map through snake_common::OptionsReader (keys as in config/probe_5l64.yaml and config/tfm.yaml),
/// validates what it read and throws snake_common::OptionsError naming the file and the key path (the reader's
/// path is the prefix: "probe.pitch"). Keys of the map nobody reads are refused by the caller's finish().
/// @{
/** @brief The probe (hardware): elements, pitch, element_width, elevation, centre_frequency and bandwidth are
 *  required, name is optional. @param map the `probe:` map */
LinearArray loadLinearArray(const snake_common::OptionsReader& map);
/** @brief type (contact | wedge | immersion) is required; a wedge needs velocity, angle_deg and height, a water
 *  path its height (velocity and density default to water's). @param map the `couplant:` map */
Couplant loadCouplant(const snake_common::OptionsReader& map);
/** @brief Every key optional (defaults: steel). @param map the `specimen:` map */
Specimen loadSpecimen(const snake_common::OptionsReader& map);
/** @brief type planar (default) | polyline (points) | arc (radius; x_min, x_max, segments optional).
 *  @param map the `front_surface:` map */
FrontSurface loadFrontSurface(const snake_common::OptionsReader& map);
/// @}
/** @brief Loads the probe from a file with a top-level `probe:` map (other top-level keys are not read).
 *  @param path YAML file @throws snake_common::OptionsError */
LinearArray loadProbeFile(const std::string& path);

}  // namespace snake_ut
