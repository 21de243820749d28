#include "snake_vision/part_model.h"

#include <algorithm>
#include <stdexcept>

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

namespace snake_vision {

ScanPlanResult planOnPart(const PartSurface& part, const ScanRegion& region, const ScanPlanOptions& options) {
  return planScan(part.surface, region, options, weldOf(part.fit));
}

Eigen::Isometry3d specimenFrame(const PartSurface& part, const ScanRegion& region, const Eigen::Vector3d& up) {
  const SurfaceBase& b = part.surface.base();
  const Eigen::Vector3d at = b.coordinates(region.centre);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  Eigen::Vector3d x, z;
  if (b.shape == BaseShape::kPlane) {
    // The base metal's face: the median height of the part's points over the base plane (a weld cap is a few per
    // cent of them; the plane's own fit leans towards it).
    std::vector<double> h;
    h.reserve(part.points.size());
    for (const Eigen::Vector3d& p : part.points)
      if (p.allFinite()) h.push_back(b.coordinates(p).z());
    double face = 0.0;
    if (!h.empty()) {
      std::nth_element(h.begin(), h.begin() + static_cast<long>(h.size() / 2), h.end());
      face = h[h.size() / 2];
    }
    t.translation() = b.point(at.x(), at.y(), face);
    z = -b.normal;
    x = region.line_direction - region.line_direction.dot(z) * z;
    if (!(x.norm() > 0.02 * region.line_direction.norm()))  // within about 1 deg of the normal: no direction
      throw std::invalid_argument("specimen frame: the region's line direction lies along the part's normal");
    x.normalize();
  } else {
    const Eigen::Vector3d axis = b.normal.normalized();
    t.translation() = b.origin + at.y() * axis;  // on the axis, at the region centre's place along it
    Eigen::Vector3d radial = region.centre - t.translation();
    radial -= radial.dot(axis) * axis;
    if (!(radial.norm() > 1e-9)) throw std::invalid_argument("specimen frame: the region's centre lies on the axis");
    // y the world's up across the axis (the scene files' pipe convention), z = x cross y towards the region's side
    // of the pipe (the region's inward normal, within the angle the region sits off the horizontal).
    Eigen::Vector3d y = up - up.dot(axis) * axis;
    if (!(y.norm() > 0.1)) throw std::invalid_argument("specimen frame: the pipe's axis lies along the world's up");
    y.normalize();
    x = axis;
    z = x.cross(y);
    if (z.dot(radial) > 0.0) {  // z points away from the region's side: turn x round
      x = -x;
      z = -z;
    }
  }
  t.linear().col(0) = x;
  t.linear().col(1) = z.cross(x);
  t.linear().col(2) = z;
  return t;
}

}  // namespace snake_vision
