/**
 * @file segmentation.h
 * @brief The part model: the merged cloud cropped to the region around the part, the floor removed by RANSAC
 *        (planes perpendicular to `up` at least `floor_clearance` below the region's centre), what is left split into
 * Euclidean clusters and the cluster nearest the region's centre kept (the wall, the post, the saddles are other
 * clusters).
 */
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "snake_common/options.h"
#include "snake_vision/registration.h"

namespace snake_vision {

/** @brief Options of the segmentation (YAML map `segmentation:`). */
struct SegmentationOptions {
  double plane_distance = 0.005;                  ///< m, RANSAC inlier distance of the floor planes
  double plane_angle = 10.0 * M_PI / 180;         ///< rad, a floor's normal within this of `up`
  int max_planes = 2;                             ///< floor planes removed at most
  double min_plane_points = 0.05;                 ///< fraction of the cropped cloud a removed plane holds at least
  double cluster_tolerance = 0.008;               ///< m, Euclidean cluster distance
  int min_cluster_points = 50;                    ///< smaller clusters are noise
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< gravity up, world frame
  double floor_clearance = 0.10;                  ///< m, a floor plane lies at least this far below the box centre

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "segmentation") const;
};

/** @brief SegmentationOptions of a `segmentation:` map (every key optional). @param map reader of the map */
SegmentationOptions loadSegmentationOptions(const snake_common::OptionsReader& map);

/** @brief An oriented box in the world frame: the region the part lies in. */
struct CropBox {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();         ///< world_T_box (centre)
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.2);  ///< m
};

/** @brief What segmentation kept and removed. */
struct SegmentationResult {
  Cloud::Ptr part;                   ///< the part's points
  std::size_t input = 0;             ///< points in
  std::size_t cropped = 0;           ///< points inside the box
  std::size_t plane_points = 0;      ///< points removed as floor planes
  int clusters = 0;                  ///< clusters found after plane removal
  std::vector<std::string> removed;  ///< one sentence per removed plane / cluster
  double seconds = 0.0;              ///< wall time
};

/**
 * @brief Segments the part out of @p cloud.
 * @throws std::runtime_error naming the problem when nothing of the part is left (empty crop, no cluster)
 */
SegmentationResult segmentPart(const Cloud& cloud, const CropBox& box, const SegmentationOptions& options);

}  // namespace snake_vision
