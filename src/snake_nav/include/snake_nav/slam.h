/**
 * @file slam.h
 * @brief Mapping and localisation of the base on the floor plane (ROS-free; MRPT behind a pimpl, so a user of this
 *        header compiles no MRPT header).
 *
 * - Mapper: MRPT's ICP-SLAM (mrpt::slam::CMetricMapBuilderICP: each scan matched by ICP against the point map built
 *   so far, odometry as the prior), building an occupancy grid (mrpt::maps::COccupancyGridMap2D) alongside.  The map
 *   frame is the base's pose at the first scan.
 * - Localizer: MRPT's Monte-Carlo localisation (mrpt::slam::CMonteCarloLocalization2D driven by
 *   mrpt::bayes::CParticleFilter, standard proposal, KLD-sampling) on a GridMap, with MRPT's Gaussian odometry motion
 *   model and the likelihood-field observation model of the grid.
 * Poses are planar (x, y, yaw); odometry poses are the wheel odometry's odom -> base_link.
 */
#ifndef SNAKE_NAV_SLAM_H
#define SNAKE_NAV_SLAM_H

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "snake_nav/grid_map.h"
#include "snake_nav/options.h"

namespace snake_nav {

/// @brief A planar pose (m, m, rad).
struct Pose2 {
  double x = 0.0;    ///< m
  double y = 0.0;    ///< m
  double yaw = 0.0;  ///< rad, (-pi, pi]
};

/// @brief a * b (b given in a's frame).
Pose2 compose(const Pose2& a, const Pose2& b);
/// @brief The inverse of @p a.
Pose2 inverse(const Pose2& a);
/// @brief Angle wrapped to (-pi, pi].
double wrapAngle(double a);

/// @brief One planar lidar revolution (REP-117 ranges: non-finite or out-of-limit ranges are not used).
struct PlanarScan {
  std::vector<float> ranges;     ///< m, beam i at angle_min + i * angle_increment in the laser frame
  double angle_min = 0.0;        ///< rad
  double angle_increment = 0.0;  ///< rad (> 0)
  double range_min = 0.0;        ///< m
  double range_max = 0.0;        ///< m
  Pose2 mount;                   ///< base -> laser (the laser's scan plane parallel to the floor)
};

/// @brief ICP-SLAM occupancy-grid mapper.
class Mapper {
 public:
  /// @brief @throws snake_common::OptionsError for invalid options
  explicit Mapper(const MappingOptions& options);
  ~Mapper();
  Mapper(const Mapper&) = delete;
  Mapper& operator=(const Mapper&) = delete;

  /**
   * @brief Processes one scan taken at odometry pose @p odom_T_base (odom -> base at the scan's time).
   * @throws std::invalid_argument for an empty scan or a non-positive angle increment
   */
  void addScan(const Pose2& odom_T_base, const PlanarScan& scan);
  /// @brief The base in the map frame after the last scan (ICP-corrected).
  Pose2 pose() const;
  /// @brief The occupancy grid built so far (empty before the first scan).
  GridMap map() const;
  /// @brief Scans processed.
  std::uint64_t scans() const { return scans_; }
  /// @brief Scans inserted into the map (keyframes).
  std::size_t keyframes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t scans_ = 0;
};

/// @brief Localisation estimate.
struct Localization {
  bool initialised = false;            ///< a pose was set
  Pose2 pose;                          ///< map -> base (propagated by odometry since the last filter update)
  std::array<double, 9> covariance{};  ///< row-major 3x3 (x, y, yaw) of the particles at the last update
  double std_xy = 0.0;                 ///< m, sqrt of the larger eigenvalue of the position covariance
  double std_yaw = 0.0;                ///< rad
  double fitness = 0.0;                ///< fraction of the last scan's end points near an occupied cell
  double ess = 0.0;                    ///< normalised effective sample size before resampling, [0, 1]
  std::size_t particles = 0;           ///< particles now
  std::uint64_t updates = 0;           ///< filter updates since start
  Pose2 map_T_odom;                    ///< the map -> odom correction (REP-105)
};

/// @brief Monte-Carlo localisation on a GridMap.
class Localizer {
 public:
  /**
   * @brief Builds the filter's grid from @p map.
   * @throws snake_common::OptionsError for invalid options, MapError for an empty map
   */
  Localizer(const GridMap& map, const LocalizationOptions& options);
  ~Localizer();
  Localizer(const Localizer&) = delete;
  Localizer& operator=(const Localizer&) = delete;

  /// @brief (Re)starts the filter: particles drawn around @p map_T_base with the given std (rviz's initialpose).
  void setPose(const Pose2& map_T_base, double std_xy, double std_yaw);
  /**
   * @brief One scan at odometry pose @p odom_T_base.  The filter updates when the base moved more than the update
   *        thresholds since the last update (or during the forced updates after setPose()); otherwise the pose is
   *        propagated by the odometry.  Nothing happens before setPose().
   * @return true when the filter updated
   */
  bool update(const Pose2& odom_T_base, const PlanarScan& scan);
  /// @brief The current estimate.
  const Localization& estimate() const { return estimate_; }
  /// @brief Fraction of @p scan's usable end points, seen from @p map_T_base, within the fit distance of an occupied
  ///        cell of the map.
  double fitness(const Pose2& map_T_base, const PlanarScan& scan) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Localization estimate_;
};

}  // namespace snake_nav

#endif  // SNAKE_NAV_SLAM_H
