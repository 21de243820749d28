/**
 * @file servo_correction.h
 * @brief The visual servo's model of the local arm error, ROS-free.
 *
 * The camera cannot see the part at contact (minimum range 0.25 m; with the probe on the surface the camera is
 * about 0.1 m from it). So the servo measures at a standoff along the target's approach axis, where the camera sees
 * the region, and keeps what it measured as a rigid correction of the arm there:
 *
 *     E = measured_T_tool * fk_T_tool^-1      (world side: the arm's error as a motion of the whole tool)
 *
 * which is the same for every frame fixed on the tool (camera, tool0, probe), since it multiplies from the left.
 * To put a tool frame at a target T the arm is commanded to E^-1 T (its FK goes there, the real tool lands on T as
 * long as the error stays E over the short distance from the standoff to contact, or along one scan line). The
 * correction is re-measured at each line's standoff. A correction larger than the limits (SPEC section 8: 8 deg,
 * 50 mm) is refused, never applied: the last good one stays.
 */
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "snake_common/options.h"

namespace snake_vision {

/** @brief Options of the correction and of the servo loop (YAML map `servo:`). */
struct ServoOptions {
  double standoff = 0.20;                     ///< m, measuring distance back along the target's z (probe z inward)
  double tolerance = 0.0008;                  ///< m, measured standoff position error that ends the loop
  double angle_tolerance = 0.3 * M_PI / 180;  ///< rad, measured standoff angle error that ends the loop
  int max_iterations = 3;                     ///< measure-correct-move rounds
  double gain = 1.0;                          ///< (0, 1], weight of a new measurement against the kept correction
  double max_translation = 0.050;             ///< m, a larger correction is refused
  double max_angle = 8.0 * M_PI / 180;        ///< rad, a larger correction is refused

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "servo") const;
};

/** @brief ServoOptions of a `servo:` map (every key optional). @param map reader of the map */
ServoOptions loadServoOptions(const snake_common::OptionsReader& map);

/** @brief The pose @p standoff back along @p target's own z axis (the probe's z points into the part). */
Eigen::Isometry3d standoffPose(const Eigen::Isometry3d& target, double standoff);

/** @brief A rigid correction of the arm's local error (world side), with its provenance. */
class ArmCorrection {
 public:
  /** @brief No correction (identity, not valid). */
  ArmCorrection() = default;

  /**
   * @brief Folds in one measurement: E_meas = measured * fk^-1, blended into the kept correction with @p gain
   *        (1: replace). Refused (returns false, correction kept) when E_meas exceeds the limits.
   * @param fk the tool frame's pose by FK (any frame fixed on the tool: the same E)
   * @param measured the same frame's measured pose (camera tracking x hand-eye)
   * @param gain (0, 1]
   * @param max_translation m, @param max_angle rad: limits of an acceptable correction
   * @param why set to the reason of a refusal
   */
  bool update(const Eigen::Isometry3d& fk, const Eigen::Isometry3d& measured, double gain, double max_translation,
              double max_angle, std::string* why = nullptr);

  /** @brief The command that puts the tool frame at @p target: E^-1 target (target itself when not valid). */
  Eigen::Isometry3d command(const Eigen::Isometry3d& target) const;
  /** @brief Commands of every pose of a path (a scan line): the same correction along it. */
  std::vector<Eigen::Isometry3d> command(const std::vector<Eigen::Isometry3d>& path) const;
  /** @brief Predicted true pose of a tool frame at FK pose @p fk: E fk (fk when not valid). */
  Eigen::Isometry3d predict(const Eigen::Isometry3d& fk) const;

  bool valid() const { return valid_; }
  const Eigen::Isometry3d& error() const { return error_; }
  /** @brief m, |E| at the point @p at (the correction's displacement of that point). */
  double translationAt(const Eigen::Vector3d& at) const;
  /** @brief rad, rotation angle of E. */
  double angle() const;
  int measurements() const { return measurements_; }
  void reset() { *this = ArmCorrection(); }

 private:
  Eigen::Isometry3d error_ = Eigen::Isometry3d::Identity();
  bool valid_ = false;
  int measurements_ = 0;
};

}  // namespace snake_vision
