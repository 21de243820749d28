/**
 * @file registration.h
 * @brief Multi-view registration of the eye-in-hand depth camera's views into one model of the scene (PCL): coarse
 *        pose from the arm's forward kinematics times the hand-eye transform, fine by ICP against the model of the
 *        other views, merge and voxel filter.
 *
 * Every view is voxel filtered (voxel_size) in its camera frame and placed in the world by its FK pose. The first
 * usable view is the reference (its pose is kept: the model's frame is the reference view's FK pose, the gauge no
 * registration can fix without a known fixture). Then each view in turn is registered by GICP against the model of
 * the views accepted so far, in two stages: `coarse_correspondence` (the arm's open-loop error) then
 * `max_correspondence` with up to `max_iterations` (optionally `refine_rounds` more rounds against all the other
 * views). Last, the joint stage (`joint_iterations`, plane_refine.h) refines all the kept views' poses together:
 * symmetric point-to-plane pairs between every two views and pairs of their outlines (silhouettes found in each
 * view's organised image; occlusion boundaries and limbs left out), so the result is one model, not a chain of
 * pairwise alignments, and a plate's slide along its weld is fixed by where the plate ends. A view is left out,
 * with the reason, when it has too few points (a blinded camera), when its correction from the FK pose exceeds
 * `max_correction_angle` or `max_correction_translation` (SPEC: 8 deg, 50 mm), or when too small a fraction of its
 * points lies on the model after ICP or, with the joint stage, on the other views at the final poses (`min_overlap`).
 */
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "snake_common/options.h"

namespace snake_vision {

using PointT = pcl::PointXYZ;           ///< the point type of the clouds
using Cloud = pcl::PointCloud<PointT>;  ///< a cloud

/** @brief The ICP variant of the fine registration. */
enum class IcpMethod {
  kPointToPoint,  ///< pcl::IterativeClosestPoint (SVD)
  kPointToPlane,  ///< pcl::IterativeClosestPointWithNormals (linearised point-to-plane, normals of the model)
  kGeneralized,   ///< pcl::GeneralizedIterativeClosestPoint (plane-to-plane, covariances of both clouds)
};

/** @brief "point_to_point" | "point_to_plane" | "generalized". @param m method */
std::string toString(IcpMethod m);

/** @brief Options of the registration (YAML map `registration:`); defaults are SPEC section 8's. */
struct RegistrationOptions {
  IcpMethod method = IcpMethod::kGeneralized;      ///< `method`
  double voxel_size = 0.0035;                      ///< m, voxel of registration and of the merged cloud
  double max_correspondence = 0.010;               ///< m, fine stage's correspondence distance
  double coarse_correspondence = 0.040;            ///< m, first stage's distance (0: no coarse stage)
  int coarse_iterations = 15;                      ///< iterations of the coarse stage
  int max_iterations = 15;                         ///< iterations of the fine stage
  double max_correction_angle = 8.0 * M_PI / 180;  ///< rad, larger correction from the FK pose: failed view
  double max_correction_translation = 0.050;       ///< m, larger correction from the FK pose: failed view
  int min_points = 200;                            ///< fewer points after the voxel filter: failed view (blinded)
  double min_overlap = 0.85;                       ///< fraction of the view's points within max_correspondence
  int refine_rounds = 0;                           ///< rounds of every view against all the others (>= 0)
  int normal_neighbours = 15;                      ///< k of the normals (point-to-plane) / covariances (GICP)
  double max_range = 1.5;                          ///< m, camera points farther away are not used
  int max_source_points = 700;                     ///< points of a view aligned to the model (evenly strided)
  int joint_iterations = 10;                       ///< joint point-to-plane steps of all views at the end (0: none)
  double joint_prior = 3e-3;                       ///< weight of the ICP poses in the joint stage, per pair
  bool joint_symmetric = true;                     ///< its residual along the mean of both normals
  double plane_correspondence = 0.004;             ///< m, the joint stage's correspondence distance
  double plane_normal_angle = 20.0 * M_PI / 180;   ///< rad, pairs whose normals differ more are not matched
  double edge_weight = 1.0;                        ///< joint stage: weight of the views' outline pairs (0: none)
  double edge_view_angle = 30.0 * M_PI / 180;      ///< rad, outline points seen more obliquely are limbs: not used
  double plane_huber = 0.001;                      ///< m, Huber threshold of the joint stage's residuals (0: none)
  int plane_source_points = 1000;                  ///< view voxels aligned in the joint stage (evenly strided)

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "registration") const;
};

/** @brief RegistrationOptions of a `registration:` map (every key optional). @param map reader of the map */
RegistrationOptions loadRegistrationOptions(const snake_common::OptionsReader& map);

/** @brief One view as captured: the cloud in the camera's optical frame and its pose from FK x hand-eye. */
struct CapturedView {
  std::string id;                                             ///< name (file stem, e.g. view_000)
  Cloud::Ptr cloud;                                           ///< optical frame, may hold NaN
  Eigen::Isometry3d fk_pose = Eigen::Isometry3d::Identity();  ///< world_T_optical from FK x hand-eye
  /// world_T_optical after registration (readCapture fills it from the file; registerViews ignores it)
  Eigen::Isometry3d registered_pose = Eigen::Isometry3d::Identity();
  bool used = false;   ///< in the model (from the file or registerViews)
  std::string reason;  ///< why it was left out ("" when used)
};

/** @brief What registration did with one view. */
struct ViewRegistration {
  std::string id;                                          ///< the view's id
  bool used = false;                                       ///< in the model
  bool reference = false;                                  ///< the model's reference view
  std::string reason;                                      ///< why it was left out, "" when used
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< registered world_T_optical (FK if unused)
  std::size_t points = 0;                                  ///< finite points of the raw view
  std::size_t points_used = 0;                             ///< after voxel filter and range cut
  double correction_translation = 0.0;                     ///< m, |registered - FK|
  double correction_angle = 0.0;                           ///< rad
  double fitness_rms = 0.0;                                ///< m, RMS of distances of overlapping points
  double overlap = 0.0;                                    ///< fraction within max_correspondence
  int iterations = 0;                                      ///< ICP runs done on this view
};

/** @brief The model. */
struct RegistrationResult {
  std::vector<ViewRegistration> views;  ///< in input order
  int reference = -1;                   ///< index of the reference view, -1 when no view was usable
  int views_used = 0;                   ///< views in the model
  Cloud::Ptr merged;                    ///< world frame, every used view's points, voxel filtered
  double fitness_rms = 0.0;             ///< m, RMS over the used views' fitness
  double filter_s = 0.0;                ///< s, voxel filter and normals of the views
  double register_s = 0.0;              ///< s, ICP (view by view)
  double joint_s = 0.0;                 ///< s, the joint point-to-plane stage
  int joint_steps = 0;                  ///< its Gauss-Newton steps
  double merge_s = 0.0;                 ///< s, merge and voxel filter
};

/** @brief A cloud without its non-finite points. @param cloud input (organised or not) */
Cloud::Ptr finitePoints(const Cloud& cloud);

/**
 * @brief Per-pixel mean of organised frames of one view (a point counts where finite in at least half the frames).
 * @throws std::invalid_argument when the frames are empty or differ in size
 */
Cloud::Ptr averageFrames(const std::vector<Cloud::ConstPtr>& frames);

/** @brief A voxel-grid filtered copy (centroid of each voxel). @param cloud input @param voxel m */
Cloud::Ptr voxelFilter(const Cloud& cloud, double voxel);

/**
 * @brief Registers the views into one model.
 * @param views captured views (clouds in their optical frames, FK poses)
 * @param options validated here
 * @throws snake_common::OptionsError for invalid options; a view that cannot be used is reported, never thrown
 */
RegistrationResult registerViews(const std::vector<CapturedView>& views, const RegistrationOptions& options);

/** @brief Translation (m) and angle (rad) of a - b (a b^-1). */
std::pair<double, double> poseDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

}  // namespace snake_vision
