/**
 * @file plane_refine.h
 * @brief Point-to-plane Gauss-Newton refinement of a rigid pose against a target cloud with normals (ROS-free).
 *
 * One step: every source point placed at the current pose is matched to its nearest target point within the
 * correspondence distance; the residual is the distance along the target's normal, the unknown a small world-side
 * motion (translation, rotation about the placed points' centroid: well conditioned). Each point's residual is
 * weighted by Huber's function (`huber` > 0: residuals beyond it count linearly, so stray points and the far side
 * of a kink do not pull the pose), the 6 x 6 normal equations are solved and the motion applied. Used by the pose
 * tracker after its GICP stages and by the multi-view registration after its fine GICP stage: PCL's GICP leaves
 * the slide along and the turn about a near-flat part where they started, the linearised plane distance moves them.
 */
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include <pcl/search/kdtree.h>

#include "snake_vision/registration.h"

namespace snake_vision {

/** @brief The target of the refinement: points, their k-d tree and unit normals (zero: no normal, skipped). */
struct PlaneTarget {
  const Cloud* points = nullptr;                          ///< target points
  const pcl::search::KdTree<PointT>* tree = nullptr;      ///< k-d tree over points
  const std::vector<Eigen::Vector3f>* normals = nullptr;  ///< one per point
};

/** @brief One Gauss-Newton step. */
struct PlaneStep {
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();  ///< world-side motion: new pose = delta x pose
  double size = 0.0;                                        ///< m + 0.1 m x rad
  std::size_t matched = 0;                                  ///< source points with a correspondence
  double rms = 0.0;                                         ///< m, RMS plane distance of the matched points
  bool ok = false;                                          ///< at least 6 matches and a finite solution
};

/** @brief Options of a refinement. */
struct PlaneRefineOptions {
  double distance = 0.010;   ///< m, correspondence distance
  int iterations = 20;       ///< steps at most
  double huber = 0.0;        ///< m, Huber threshold of the residuals (0: plain least squares)
  double min_step = 1e-7;    ///< stop when a step is smaller (m + 0.1 m x rad)
  double edge_weight = 1.0;  ///< joint refinement: weight of an outline pair relative to a surface pair
  double prior = 3e-3;       ///< joint refinement: weight of the start poses relative to one pair (0: none)
  bool symmetric =
      true;  ///< joint refinement: residual along the mean of both normals (where source normals are given)
  double max_normal_angle =
      M_PI;  ///< rad: a pair whose normals differ more is no correspondence (needs source normals)
};

/** @brief One step of @p source (its own frame) placed at @p pose against @p target. */
PlaneStep pointToPlaneStep(const Cloud& source, const Eigen::Isometry3d& pose, const PlaneTarget& target,
                           double distance, double huber = 0.0);

/** @brief One view of a joint refinement: what it aligns and what the others are aligned to, in its own frame. */
struct PlaneView {
  const Cloud* source = nullptr;  ///< points of this view aligned to the others (evenly strided)
  const std::vector<Eigen::Vector3f>* source_normals = nullptr;  ///< their normals (optional)
  PlaneTarget target;                  ///< all of this view's points with their tree and normals
  const Cloud* edge_source = nullptr;  ///< this view's outline points (optional)
  const std::vector<Eigen::Vector3f>* edge_normals = nullptr;  ///< their in-plane outward directions
  PlaneTarget edges;   ///< the outline points as a target (normals: the in-plane outward directions)
  bool fixed = false;  ///< the gauge: this view's pose is kept
};

/**
 * @brief Joint point-to-plane Gauss-Newton of several views' poses (world_T_view): every view's source points
 *        against every other view's points, both poses free (except the fixed views'), one 6n x 6n system a step.
 *        Removes the collective slide that view-by-view registration against the others leaves (each view is pulled
 *        back only by its share of the fixed view's points). Steps until the largest step is below min_step.
 * @param views at least one fixed view @param poses start poses, one per view
 * @param options distance, iterations, huber, min_step @param steps steps done when not null
 * @return the refined poses (the start poses where a step fails)
 */
std::vector<Eigen::Isometry3d> refineJointPointToPlane(const std::vector<PlaneView>& views,
                                                       std::vector<Eigen::Isometry3d> poses,
                                                       const PlaneRefineOptions& options, int* steps = nullptr);

/** @brief Steps from @p pose until a step is below min_step or a step fails; returns the refined pose. */
Eigen::Isometry3d refinePointToPlane(const Cloud& source, Eigen::Isometry3d pose, const PlaneTarget& target,
                                     const PlaneRefineOptions& options, int* steps = nullptr);

}  // namespace snake_vision
