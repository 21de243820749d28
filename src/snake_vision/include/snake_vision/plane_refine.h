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
  const Cloud* points = nullptr;                        ///< target points
  const pcl::search::KdTree<PointT>* tree = nullptr;    ///< k-d tree over points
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
  double distance = 0.010;  ///< m, correspondence distance
  int iterations = 20;      ///< steps at most
  double huber = 0.0;       ///< m, Huber threshold of the residuals (0: plain least squares)
  double min_step = 1e-7;   ///< stop when a step is smaller (m + 0.1 m x rad)
};

/** @brief One step of @p source (its own frame) placed at @p pose against @p target. */
PlaneStep pointToPlaneStep(const Cloud& source, const Eigen::Isometry3d& pose, const PlaneTarget& target,
                           double distance, double huber = 0.0);

/** @brief Steps from @p pose until a step is below min_step or a step fails; returns the refined pose. */
Eigen::Isometry3d refinePointToPlane(const Cloud& source, Eigen::Isometry3d pose, const PlaneTarget& target,
                                     const PlaneRefineOptions& options, int* steps = nullptr);

}  // namespace snake_vision
