/**
 * @file plant_options.h
 * @brief Typed options of the simulated arm plant (ArmPlant), loadable from config/sim_arm_plant.yaml.
 *
 * The YAML keys carry their unit (`_deg`, `_m`, `_kg`, `_n`, ...); angles are converted to radians on load, so the
 * struct is SI.  Missing keys, unknown keys, wrong types and out-of-range values fail with a snake_common::OptionsError
 * naming the file and the key with its full path, e.g. "sim_arm_plant.backlash.dead_band_deg".
 */
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace snake_sim {
namespace plant {

/** @brief Joint zero offsets: the joint's true zero differs from the one the cable map assumes. */
struct ZeroOffsetOptions {
  bool enabled = true;
  double std_dev = 0.3 * 3.14159265358979323846 / 180.0;  ///< rad, normal distribution per joint (seeded)
};

/** @brief Link length errors: every D-H length a_(i-1) and the tool length deviate from the drawing. */
struct LinkLengthOptions {
  bool enabled = true;
  double std_dev = 0.0003;  ///< m, normal distribution per length (seeded)
};

/**
 * @brief Cable elasticity: the joints deflect under the gravity torque of everything distal to them.
 *
 * Every cable is a linear spring of stiffness EA / length (length = lead from the drum to the arm base plus its
 * run along the arm).  With the motors held, a joint deflection dq stretches the cables by J dq (J = dL/dq of the
 * cable drive), so the joint stiffness is K = J^T diag(k) J and the deflection dq = K^-1 tau_gravity.
 */
struct ElasticityOptions {
  bool enabled = true;
  double cable_axial_stiffness = 1.2e5;  ///< N, E * A of one cable (shipped: 21.6 mm tip sag, straight arm)
  double cable_lead_length = 0.6;        ///< m, free cable from the drum to the arm base
  double link_mass = 0.25;               ///< kg per link, centre of mass half way along it
  double payload_mass = 1.5;             ///< kg at the tip
  std::array<double, 3> payload_com{{0.05, 0.0, 0.0}};  ///< m, payload centre of mass in tool0
  double gravity = 9.81;                 ///< m/s^2, along -z of arm_mount
  int iterations = 3;                    ///< fixed-point iterations (the torque depends on the deflected pose)
};

/** @brief Backlash: a per-joint dead band with hysteresis (play operator); the joint lags behind a reversal. */
struct BacklashOptions {
  bool enabled = true;
  double dead_band = 0.2 * 3.14159265358979323846 / 180.0;  ///< rad, full width of the dead band
};

/**
 * @brief What the true arm may read past a limit before it counts as a violation (limit_monitor.h): the plant's
 *        error sources put a joint commanded exactly to its limit a little past it (zero offset, dead band, sag).
 */
struct LimitMonitorOptions {
  double joint_tolerance = 1.5 * 3.14159265358979323846 / 180.0;  ///< rad
  double feed_tolerance = 0.002;                                 ///< m
};

/** @brief Everything the plant needs besides the arm model. */
struct PlantOptions {
  uint64_t seed = 1;                         ///< seed of the random error sources
  double rate = 100.0;                       ///< Hz, update / publish rate of the sim_arm_plant node
  double feed_metres_per_motor_rev = 0.020;  ///< m of feed per revolution of the feed motor (id 25)
  ZeroOffsetOptions zero_offsets;
  LinkLengthOptions link_lengths;
  ElasticityOptions elasticity;
  BacklashOptions backlash;
  LimitMonitorOptions limit_monitor;

  /** @brief Throws snake_common::OptionsError (no file) naming the bad key, e.g. "sim_arm_plant.rate_hz". */
  void validate() const;
  /** @brief The same options with every error source switched off (the nominal arm). */
  PlantOptions withoutErrors() const;
};

/**
 * @brief Loads and validates options from a YAML file (root key `sim_arm_plant`, nothing else beside it).
 * @throws snake_common::OptionsError naming the file and the key (kind kFile when it cannot be read or parsed)
 */
PlantOptions loadPlantOptions(const std::string& path);

/** @brief Same, from YAML text (for tests); @p source names it in errors. */
PlantOptions parsePlantOptions(const std::string& yaml_text, const std::string& source = "<string>");

}  // namespace plant
}  // namespace snake_sim
