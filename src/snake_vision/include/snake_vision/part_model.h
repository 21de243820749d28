/**
 * @file part_model.h
 * @brief The part model of a merged capture cloud, as the capture node builds it: the part segmented inside the crop
 *        box, then its B-spline surface fitted as seen from the reference view (the scan plan over the region is
 *        planScan on that surface). ROS-free; shared by the node and vision_offline.
 */
#pragma once

#include <Eigen/Core>
#include <vector>

#include <Eigen/Geometry>

#include "snake_vision/scan_plan.h"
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

/**
 * @brief planScan of @p region on the fitted part, on the weld its fit found (weldOf): the plan the capture node
 *        publishes, which vision_offline and the bag replay make again.
 * @throws what planScan throws, naming the problem
 */
ScanPlanResult planOnPart(const PartSurface& part, const ScanRegion& region, const ScanPlanOptions& options);

/**
 * @brief The specimen frame of a fitted part in the scene files' convention (snake_world's scene.h), so that what is
 *        found in it (defects.json) compares with the scene's own list.
 *
 * Plate: origin the region's centre on the base metal's face (on the fitted base plane at the part's median height:
 * not on a weld cap's crest), z the inward normal, x along the region's line direction (along the weld). Pipe: origin
 * on the fitted axis at the region centre's place along it (a girth weld's centre plane), x along the axis, y the
 * world's @p up across it, z = x cross y horizontal towards the axis from the region's side (the scene files'
 * convention: a defect on the robot's side has z < 0). The region's own inward normal would tilt y by the angle the
 * region sits off the axis's height (16.6 deg in a pipe mission, where the model is off the world by the arm's error),
 * and every defect's y and z by as much.
 * @param part fitted part @param region the scan region (its centre near the part) @param up the world's up
 * @throws std::invalid_argument when the line direction lies within about 1 deg of the plate's normal, or the
 *         region's centre on the pipe's axis, or a pipe axis along @p up
 */
Eigen::Isometry3d specimenFrame(const PartSurface& part, const ScanRegion& region, const Eigen::Vector3d& up);

}  // namespace snake_vision
