/**
 * @file options.h
 * @brief Options of the mapper (config/mapping.yaml) and of the localisation (config/localization.yaml), loaded
 *        through snake_common::OptionsReader: keys carry their unit, a missing, mistyped, out-of-range or unknown
 *        key is one snake_common::OptionsError naming the file and the dotted key path.  SI and radians in memory.
 */
#ifndef SNAKE_NAV_OPTIONS_H
#define SNAKE_NAV_OPTIONS_H

#include <string>

namespace snake_nav {

/// @brief Frames of REP-105.
struct Frames {
  std::string map = "map";         ///< the map's frame
  std::string odom = "odom";       ///< the wheel odometry's frame
  std::string base = "base_link";  ///< the base
};

/// @brief ICP-SLAM mapper (MRPT CMetricMapBuilderICP) options: config/mapping.yaml, root key `mapping`.
struct MappingOptions {
  Frames frames;                        ///< frames.{map, odom, base}
  double resolution = 0.025;            ///< m, grid cell (resolution_m)
  double max_range = 6.0;               ///< m, longest range matched and inserted (max_range_m)
  double insertion_distance = 0.10;     ///< m travelled between two scans inserted into the map
  double insertion_angle = 0.087;       ///< rad turned between two insertions (insertion_angle_deg)
  double match_distance = 0.02;         ///< m travelled between two ICP matches (match_distance_m)
  double match_angle = 0.0175;          ///< rad turned between two ICP matches (match_angle_deg)
  double min_icp_goodness = 0.40;       ///< ICP goodness below which a match is refused (odometry kept)
  int icp_max_iterations = 80;          ///< ICP iterations per match
  double icp_threshold_distance = 0.3;  ///< m, initial pairing distance of ICP (icp.threshold_distance_m)
  double icp_threshold_angle = 0.087;   ///< rad, initial pairing angle of ICP (icp.threshold_angle_deg)
  double publish_period = 2.0;          ///< s between two `map` publications (node)

  /// @brief Checks every field. @throws snake_common::OptionsError naming the key
  void validate() const;
};

/// @brief Monte-Carlo localisation (MRPT CMonteCarloLocalization2D) options: config/localization.yaml, root key
///        `localization`.
struct LocalizationOptions {
  Frames frames;                   ///< frames.{map, odom, base}
  int min_particles = 200;         ///< KLD-sampling lower bound (particles.min)
  int max_particles = 2000;        ///< KLD-sampling upper bound (particles.max)
  double kld_bin_xy = 0.05;        ///< m, KLD histogram bin (particles.kld_bin_xy_m)
  double kld_bin_yaw = 0.0349;     ///< rad (particles.kld_bin_yaw_deg)
  double initial_x = 0.0;          ///< m, the pose the filter starts around (initial_pose.x_m)
  double initial_y = 0.0;          ///< m
  double initial_yaw = 0.0;        ///< rad (initial_pose.yaw_deg)
  double initial_std_xy = 0.10;    ///< m, the spread of the initial particles (initial_pose.std_xy_m)
  double initial_std_yaw = 0.087;  ///< rad (initial_pose.std_yaw_deg)
  // Motion model (MRPT's Gaussian odometry model, CActionRobotMovement2D): std of the increment.
  double motion_a1 = 0.02;             ///< m/m: translation error per metre travelled (motion.a1)
  double motion_a2 = 0.001;            ///< m/rad: translation error per radian turned (motion.a2)
  double motion_a3 = 0.02;             ///< rad/m: heading error per metre (motion.a3)
  double motion_a4 = 0.02;             ///< rad/rad: heading error per radian (motion.a4)
  double motion_min_std_xy = 0.005;    ///< m, floor of the translation std per update (motion.min_std_xy_m)
  double motion_min_std_yaw = 0.0035;  ///< rad, floor of the heading std per update (motion.min_std_yaw_deg)
  double update_distance = 0.05;       ///< m travelled before a filter update (update.min_distance_m)
  double update_angle = 0.035;         ///< rad turned before a filter update (update.min_angle_deg)
  int initial_updates = 10;            ///< updates forced after an (initial) pose, the base standing (update.initial)
  // Observation model: MRPT's likelihood field (Thrun) on the grid.
  double likelihood_std_hit = 0.03;      ///< m (likelihood.std_hit_m)
  double likelihood_max_distance = 0.3;  ///< m, correspondence cut-off (likelihood.max_corrs_distance_m)
  int likelihood_decimation = 3;         ///< every n-th beam (likelihood.decimation)
  double max_range = 15.0;               ///< m, longer ranges are not used (likelihood.max_range_m)
  // Quality (diagnostics).
  double fitness_distance = 0.10;  ///< m: a scan end point this close to an occupied cell fits (quality.fit_distance_m)
  double warn_std_xy = 0.10;       ///< m, WARN above this position std (quality.warn_std_xy_m)
  double warn_std_yaw = 0.052;     ///< rad (quality.warn_std_yaw_deg)
  double warn_fitness = 0.6;       ///< WARN below this fitting fraction (quality.warn_fitness)
  double transform_tolerance = 0.1;  ///< s the map -> odom transform is post-dated (node)

  /// @brief Checks every field. @throws snake_common::OptionsError naming the key
  void validate() const;
};

/// @brief Loads config/mapping.yaml. @throws snake_common::OptionsError naming the file and key
MappingOptions loadMappingOptions(const std::string& path);
/// @brief Loads config/localization.yaml. @throws snake_common::OptionsError naming the file and key
LocalizationOptions loadLocalizationOptions(const std::string& path);

}  // namespace snake_nav

#endif  // SNAKE_NAV_OPTIONS_H
