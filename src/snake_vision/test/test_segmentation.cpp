// Segmentation of a synthetic scene: a plate standing in front of a wall, on a floor, with a post beside it; the
// crop, the floor plane and the clusters leave the plate's points only.
#include <gtest/gtest.h>

#include <random>

#include "snake_vision/segmentation.h"

namespace snake_vision {
namespace {

void addRect(Cloud* c, const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double step) {
  for (double s = 0; s <= 1.0; s += step / a.norm())
    for (double t = 0; t <= 1.0; t += step / b.norm()) {
      const Eigen::Vector3d p = o + s * a + t * b;
      c->push_back(PointT(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
    }
}

TEST(Segmentation, KeepsThePlateOnly) {
  Cloud c;
  // Plate face at x = 1.8, y in [-0.15, 0.15], z in [0.9, 1.1].
  addRect(&c, {1.8, -0.15, 0.9}, {0, 0.3, 0}, {0, 0, 0.2}, 0.004);
  const std::size_t plate = c.size();
  // Floor z = 0.86 (inside the crop, as a table would be), wall 0.25 m behind, a post 0.1 m beside.
  addRect(&c, {1.6, -0.3, 0.86}, {0.5, 0, 0}, {0, 0.6, 0}, 0.004);
  addRect(&c, {2.05, -0.3, 0.86}, {0, 0.6, 0}, {0, 0, 0.5}, 0.004);
  addRect(&c, {1.75, 0.25, 0.86}, {0, 0.04, 0}, {0, 0, 0.3}, 0.004);
  CropBox box;
  box.pose.translation() = Eigen::Vector3d(1.8, 0.0, 1.0);
  box.half_extents = Eigen::Vector3d(0.2, 0.3, 0.2);  // reaches the wall (x < 2.0 only partly), the floor, the post
  SegmentationOptions o;
  const SegmentationResult r = segmentPart(c, box, o);
  for (const auto& s : r.removed) std::printf("[ figures  ] removed %s\n", s.c_str());
  EXPECT_GE(r.removed.size(), 2u);
  EXPECT_GT(r.plane_points, 0u);
  // The plate's points, save the row touching the floor's plane band.
  EXPECT_NEAR(static_cast<double>(r.part->size()), static_cast<double>(plate), 0.05 * plate);
  for (const auto& p : *r.part) {
    EXPECT_NEAR(p.x, 1.8, 1e-4);
    EXPECT_GT(p.z, 0.86);
  }
}

TEST(Segmentation, EmptyRegionIsNamed) {
  Cloud c;
  c.push_back(PointT(0, 0, 0));
  CropBox box;
  box.pose.translation() = Eigen::Vector3d(5, 5, 5);
  try {
    segmentPart(c, box, SegmentationOptions());
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no point inside"), std::string::npos);
  }
}

}  // namespace
}  // namespace snake_vision
