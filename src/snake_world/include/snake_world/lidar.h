/**
 * @file lidar.h
 * @brief Simulated planar 2-D lidar (SICK TiM / RPLIDAR class) on the mobile base: one revolution is a fan of rays
 *        in the laser frame's x-y plane, cast into the scene's RayScene from the base pose times the mounting pose,
 *        with range noise, random dropouts and the loss of grazing returns a real 2-D lidar shows.
 *
 * Beam i points at angle_min + i * angle_increment about the laser frame's z axis (x forward, REP-103), i = 0 ..
 * beamCount() - 1, angle_max included.  Ranges follow REP-117: +inf where nothing returns within range_max, -inf
 * where the first surface is closer than range_min, NaN for a return the sensor lost (random dropout, or an
 * incidence angle beyond max_incidence).  Every beam of a revolution is cast from the one pose given (no motion
 * skew; the LaserScan's time_increment is 0).
 *
 * Options file (config/sim_lidar.yaml, read by loadLidarOptions(); keys carry their unit, unknown keys are errors):
 * @code{.yaml}
 * sim_lidar:
 *   seed: 1                        # noise stream seed (>= 0); revolution n of a lidar always draws the same numbers
 *   rate_hz: 15.0                  # revolutions per second, [1, 50]
 *   frame: laser                   # frame_id of the scans (the URDF's laser link)
 *   mount: {xyz: [0.25, 0.0, 0.305], rpy_deg: [0, 0, 0]}   # base_link -> laser, as the URDF's laser_joint
 *   scan:
 *     angle_min_deg: -135.0        # [-180, 180)
 *     angle_max_deg: 135.0         # (angle_min, angle_min + 360]; angle_max - angle_min a multiple of the increment
 *     angle_increment_deg: 0.5     # (0, 10]
 *     range_min_m: 0.05            # [0, range_max)
 *     range_max_m: 20.0            # (range_min, 100]
 *   noise:
 *     enabled: true                # false: exact ranges, no dropouts (grazing and range limits still apply)
 *     range_std_m: 0.010           # sigma(r) = sqrt(range_std_m^2 + (range_std_fraction * r)^2), [0, 0.5]
 *     range_std_fraction: 0.010    # [0, 0.2]
 *     dropout_probability: 0.005   # chance that any return is lost (NaN), [0, 1)
 *   max_incidence_deg: 85.0        # returns at a larger angle between the beam and the surface normal are lost
 * @endcode
 */
#ifndef SNAKE_WORLD_LIDAR_H
#define SNAKE_WORLD_LIDAR_H

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "snake_world/ray_scene.h"
#include "snake_world/scene.h"

namespace snake_world {

/// @brief Lidar parameters, SI and radians in memory; validate() names the offending key of the options file.
struct LidarOptions {
  std::uint64_t seed = 1;                       ///< noise stream seed
  double rate = 15.0;                           ///< revolutions per second, Hz
  std::string frame = "laser";                  ///< frame_id of the scans
  Pose mount = Pose::Identity();                ///< base_link -> laser
  double angle_min = -135.0 * M_PI / 180.0;     ///< rad, first beam
  double angle_max = 135.0 * M_PI / 180.0;      ///< rad, last beam (included)
  double angle_increment = 0.5 * M_PI / 180.0;  ///< rad between beams
  double range_min = 0.05;                      ///< m
  double range_max = 20.0;                      ///< m
  bool noise = true;                            ///< range noise and random dropouts
  double range_std = 0.010;                     ///< m, range-independent part of sigma
  double range_std_fraction = 0.010;            ///< part of sigma proportional to the range
  double dropout_probability = 0.005;           ///< chance that a return is lost
  double max_incidence = 85.0 * M_PI / 180.0;   ///< rad; returns beyond it are lost (grazing incidence)

  /// @brief Beams per revolution: round((angle_max - angle_min) / angle_increment) + 1.
  int beamCount() const;
  /**
   * @brief Checks every field.
   * @throws snake_common::OptionsError (kOutOfRange) naming the key as in the options file, e.g.
   *         "sim_lidar.scan.angle_increment_deg"
   */
  void validate() const;
};

/**
 * @brief Loads and validates config/sim_lidar.yaml (the schema in the file comment above).
 * @param path file path
 * @throws snake_common::OptionsError naming the file and the dotted key path
 */
LidarOptions loadLidarOptions(const std::string& path);

/// @brief Why a beam has no finite range.
enum class BeamStatus : std::uint8_t {
  kReturn,    ///< a finite range
  kNoReturn,  ///< nothing within range_max (+inf)
  kTooClose,  ///< first surface closer than range_min (-inf)
  kDropout,   ///< a random dropout (NaN)
  kGrazing,   ///< incidence beyond max_incidence (NaN)
};

/// @brief One revolution.
struct LidarScan {
  std::vector<float> ranges;       ///< m per beam, REP-117 (see the file comment)
  std::vector<BeamStatus> status;  ///< per beam
  std::vector<float> truth;        ///< exact distance to the first surface, +inf if none within range_max (oracle)
  std::size_t returns = 0;         ///< beams with a finite range
  std::size_t no_returns = 0;      ///< +inf beams
  std::size_t too_close = 0;       ///< -inf beams
  std::size_t dropouts = 0;        ///< random dropouts
  std::size_t grazing = 0;         ///< grazing losses
  double seconds = 0.0;            ///< wall time of scan()
};

/**
 * @brief The range noise of the model: sigma(r) = sqrt(range_std^2 + (range_std_fraction r)^2), zero without noise.
 * @param options lidar options  @param range m
 */
double lidarRangeSigma(const LidarOptions& options, double range);

/**
 * @brief Ray-cast 2-D lidar of one scene.  Construction builds the RayScene; scan() is not reentrant (it advances
 *        the revolution counter that seeds the noise).
 */
class RayCastLidar {
 public:
  /**
   * @brief Builds the lidar.
   * @param scene the world (its frame is the frame of the base pose)
   * @param options lidar options (validated here)
   * @throws snake_common::OptionsError for invalid options, WorldError when Embree fails
   */
  RayCastLidar(const Scene& scene, const LidarOptions& options);

  /// @brief Options in use.
  const LidarOptions& options() const { return options_; }
  /// @brief Beams per revolution.
  int beamCount() const { return beams_; }
  /// @brief Number of triangles in the ray-casting scene.
  std::size_t triangleCount() const { return world_.triangleCount(); }
  /// @brief Revolutions scanned so far.
  std::uint64_t revolutions() const { return revolution_; }
  /// @brief Range noise sigma at @p range (m), m.
  double rangeSigma(double range) const { return lidarRangeSigma(options_, range); }

  /**
   * @brief Scans one revolution.
   * @param world_T_base base_link in the scene frame (the laser frame is world_T_base * mount)
   * @param[out] scan resized to beamCount()
   */
  void scan(const Pose& world_T_base, LidarScan* scan);

 private:
  LidarOptions options_;
  int beams_ = 0;
  RayScene world_;
  std::uint64_t revolution_ = 0;
};

}  // namespace snake_world

#endif  // SNAKE_WORLD_LIDAR_H
