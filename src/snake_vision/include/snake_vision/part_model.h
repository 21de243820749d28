/**
 * @file part_model.h
 * @brief The part model of a merged capture cloud, as the capture node builds it: the part segmented inside the crop
 *        box, then its B-spline surface fitted as seen from the reference view (the scan plan over the region is
 *        planScan on that surface). ROS-free; shared by the node and vision_offline.
 */
#pragma once

#include <Eigen/Core>
#include <vector>

#include "snake_vision/segmentation.h"
#include "snake_vision/surface.h"
#include "snake_vision/vision_options.h"

namespace snake_vision {

/** @brief The part's points (finite or not, as the cloud holds them) as Eigen vectors. @param cloud points */
std::vector<Eigen::Vector3d> cloudPoints(const Cloud& cloud);

/** @brief The segmented part and its fitted surface. */
struct PartSurface {
  SegmentationResult segmentation;      ///< what segmentPart kept and removed
  std::vector<Eigen::Vector3d> points;  ///< the part's points (segmentation.part)
  BSplineSurface surface;               ///< fitted to them
  FitReport fit;                        ///< its residuals, control net and creases
};

/**
 * @brief segmentPart of @p merged inside @p box, then BSplineSurface::fit of the part seen from @p viewpoint.
 * @param merged merged cloud (world frame) @param box crop box @param options segmentation and surface options
 * @param viewpoint a camera position (the reference view's): the outward side of a plane
 * @throws what segmentPart and BSplineSurface::fit throw, naming the problem
 */
PartSurface fitPart(const Cloud& merged, const CropBox& box, const VisionOptions& options,
                    const Eigen::Vector3d& viewpoint);

}  // namespace snake_vision
