/**
 * @file pose_tracker.h
 * @brief Pose tracking of the eye-in-hand depth camera against the part model (PCL GICP), ROS-free: one live cloud
 *        (optical frame) and a predicted camera pose in, the measured camera pose in the model's frame out, with a
 *        covariance, a fitness figure and, when the measurement is not to be trusted, a typed reason.
 *
 * The model (the capture stage's merged cloud, in its world frame) is voxel filtered once; its k-d tree, its GICP
 * plane covariances and its normals are kept. Each live cloud is cut to the camera's working range, voxel filtered,
 * strided to at most max_source_points and aligned by GICP starting from the prediction (FK x hand-eye, times the
 * servo's last correction): a coarse stage (coarse_correspondence, for the arm's open-loop error) then the fine one,
 * then point-to-plane Gauss-Newton steps on the model's normals (refine_iterations: PCL's GICP leaves the turn about
 * a near-flat part's normal where it started).
 * The result is judged, in this order:
 *  - too few points (a blinded or dropped-out camera, a view beyond the range): kTooFewPoints;
 *  - the correction from the prediction exceeds max_jump_angle or max_jump_translation (SPEC section 8: 8 deg,
 *    50 mm): kJump;
 *  - too small a fraction of the live points lies within max_correspondence of the model after alignment (the model
 *    lacks the area, or the view sees mostly something else): kPoorOverlap;
 *  - the RMS of their distances to the model's tangent planes exceeds max_fitness_rms: kPoorFit;
 *  - a region of interest is given and too small a fraction of the aligned points lies inside it (a view of mostly
 *    the wall beside the part): kOffRegion;
 *  - the smallest eigenvalue of the translation block of the point-to-plane information (model normals, per point,
 *    so in [0, 1]) is below min_constraint (a view of one plane cannot fix the pose along it): kDegenerate.
 *
 * The covariance is the point-to-plane Gauss-Newton estimate sigma^2 H^-1 with sigma the fitness RMS, H summed over
 * the overlapping points with the rotation taken about the camera's position, in world axes, ordered
 * (x, y, z, rx, ry, rz) like geometry_msgs/PoseWithCovariance.
 */
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "snake_common/options.h"
#include "snake_vision/registration.h"

namespace snake_vision {

/** @brief Options of the tracker (YAML map `tracker:`); defaults after SPEC section 8. */
struct TrackerOptions {
  double voxel_size = 0.0035;                ///< m, of the model and of the live clouds
  double max_correspondence = 0.010;         ///< m, fine GICP stage, overlap and fitness
  double coarse_correspondence = 0.040;      ///< m, first stage from the prediction (0: none)
  int coarse_iterations = 10;                ///< iterations of the coarse stage
  int max_iterations = 40;                   ///< iterations of the fine GICP stage
  int refine_iterations = 20;                ///< point-to-plane Gauss-Newton steps after GICP (0: none)
  int pixel_stride = 1;                      ///< of an organised live cloud: every n-th row and column (1: all)
  double min_range = 0.25;                   ///< m, nearer camera points are not used (the camera's minimum range)
  double max_range = 1.0;                    ///< m, farther camera points are not used
  int min_points = 150;                      ///< fewer live points after the voxel filter: kTooFewPoints
  int max_source_points = 1500;              ///< live voxels aligned (evenly strided)
  int normal_neighbours = 15;                ///< k of the GICP covariances and the model normals
  double max_jump_angle = 8.0 * M_PI / 180;  ///< rad from the prediction: kJump
  double max_jump_translation = 0.050;       ///< m from the prediction: kJump
  double min_overlap = 0.80;                 ///< fraction of live points on the model, at least
  double max_fitness_rms = 0.003;            ///< m, RMS of the overlapping points' plane distances, at most
  double min_region_fraction = 0.30;         ///< fraction of aligned points inside the region of interest
  double min_constraint = 0.0;               ///< smallest translation information eigenvalue per point (0: off)

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "tracker") const;
};

/** @brief TrackerOptions of a `tracker:` map (every key optional). @param map reader of the map */
TrackerOptions loadTrackerOptions(const snake_common::OptionsReader& map);

/** @brief Why a measurement is not to be used. */
enum class TrackStatus {
  kOk,            ///< good measurement
  kNoModel,       ///< no model set (or an empty one)
  kTooFewPoints,  ///< blinded, dropped out or nothing in range
  kJump,          ///< implausible jump from the prediction
  kPoorOverlap,   ///< the live view is not on the model (model lacks the area)
  kPoorFit,       ///< on the model, but the residual is too large
  kOffRegion,     ///< mostly outside the region of interest (e.g. the wall beside the part)
  kDegenerate,    ///< the view cannot fix the pose (one plane)
};

/** @brief "ok" | "no_model" | "too_few_points" | "jump" | "poor_overlap" | "poor_fit" | "off_region" |
 *         "degenerate". @param s status */
std::string toString(TrackStatus s);

/** @brief A sphere in the model's frame that the view should mostly see (the region being servoed to). */
struct TrackRegion {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< m, model frame
  double radius = 0.0;                               ///< m; 0: no region check
};

/** @brief One tracking result. */
struct TrackResult {
  TrackStatus status = TrackStatus::kNoModel;              ///< kOk when the pose may be used
  std::string message;                                     ///< the reason in words ("" when kOk)
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< measured model_T_optical (prediction if not run)
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();  ///< (x y z rx ry rz)
  double jump_translation = 0.0;                                                     ///< m, |measured - prediction|
  double jump_angle = 0.0;                                                           ///< rad
  double fitness_rms = 0.0;                                                          ///< m
  double overlap = 0.0;          ///< fraction of live points on the model
  double region_fraction = 1.0;  ///< fraction inside the region (1 without one)
  double constraint = 0.0;       ///< smallest translation information eigenvalue/point
  std::size_t points = 0;        ///< live points used
  double time_s = 0.0;           ///< s of this call

  bool ok() const { return status == TrackStatus::kOk; }
};

/** @brief Tracks live clouds against one model. Not thread-safe: one caller at a time. */
class PoseTracker {
 public:
  /** @brief @param options validated here @throws snake_common::OptionsError */
  explicit PoseTracker(const TrackerOptions& options);
  ~PoseTracker();
  PoseTracker(const PoseTracker&) = delete;
  PoseTracker& operator=(const PoseTracker&) = delete;

  /** @brief Sets the model (world frame points, may hold NaN); returns its points after the voxel filter. */
  std::size_t setModel(const Cloud& model_world);
  /** @brief A model with enough points is set. */
  bool hasModel() const;
  /** @brief Points of the model after the voxel filter. */
  std::size_t modelPoints() const;

  /**
   * @brief Measures the camera pose of one live cloud.
   * @param live cloud in the camera's optical frame (organised or not, may hold NaN)
   * @param prediction predicted model_T_optical (FK x hand-eye x the last correction)
   * @param region optional region of interest (radius 0: none)
   */
  TrackResult track(const Cloud& live, const Eigen::Isometry3d& prediction, const TrackRegion& region = {}) const;

  const TrackerOptions& options() const { return options_; }

 private:
  struct Model;
  TrackerOptions options_;
  std::unique_ptr<Model> model_;
};

}  // namespace snake_vision
