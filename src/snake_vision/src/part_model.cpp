#include "snake_vision/part_model.h"

namespace snake_vision {

std::vector<Eigen::Vector3d> cloudPoints(const Cloud& cloud) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(cloud.size());
  for (const auto& q : cloud) out.emplace_back(q.x, q.y, q.z);
  return out;
}

PartSurface fitPart(const Cloud& merged, const CropBox& box, const VisionOptions& options,
                    const Eigen::Vector3d& viewpoint) {
  PartSurface p;
  p.segmentation = segmentPart(merged, box, options.segmentation);
  p.points = cloudPoints(*p.segmentation.part);
  p.surface = BSplineSurface::fit(p.points, options.surface, viewpoint, &p.fit);
  return p;
}

}  // namespace snake_vision
