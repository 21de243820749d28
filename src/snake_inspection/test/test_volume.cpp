// Compounding of synthetic TFM images at known probe poses: a point reflector imaged from several poses lands at one
// voxel; the C-scan and B-scan see it there; max and mean compounding differ as documented.
#include <gtest/gtest.h>

#include <cmath>

#include "snake_inspection/volume.h"

namespace si = snake_inspection;

namespace {

/** A probe pose looking straight down the specimen z (the plate's front face at z = 0): the element row along
 *  @p x_dir (unit, in the x-y plane), probe y = z x x so that x x y = +z (into the part). */
snake_ut::ProbePose downPose(double px, double py, double angle) {
  snake_ut::ProbePose p;
  p.position = {px, py, 0.0};
  p.x_direction = {std::cos(angle), std::sin(angle), 0.0};
  p.y_direction = {-std::sin(angle), std::cos(angle), 0.0};
  return p;
}

/** An image of a point reflector at specimen point q seen from @p pose: a Gaussian spot of width sigma (m) in the
 *  image plane at q's (x, z) in the probe frame, times the elevation factor of q's distance to the plane. */
snake_ut::TfmImage pointImage(const snake_ut::ProbePose& pose, const si::Vec3& q, double sigma, double beam) {
  snake_ut::TfmImage im;
  im.grid = snake_ut::ImagingGrid::centred(0.0, 0.010, 0.1e-3, 201, 161);
  im.amplitude.assign(im.grid.pixels(), 0.0f);
  double d[3];
  for (int a = 0; a < 3; ++a) d[a] = q[a] - pose.position[a];
  const double x = d[0] * pose.x_direction[0] + d[1] * pose.x_direction[1] + d[2] * pose.x_direction[2];
  const double y = d[0] * pose.y_direction[0] + d[1] * pose.y_direction[1] + d[2] * pose.y_direction[2];
  const double z = d[2];
  const double elevation = std::exp(-0.5 * y * y / (beam * beam));
  for (int iz = 0; iz < im.grid.nz; ++iz)
    for (int ix = 0; ix < im.grid.nx; ++ix) {
      const double r2 = std::pow(im.grid.x(ix) - x, 2) + std::pow(im.grid.z(iz) - z, 2);
      im.amplitude[static_cast<std::size_t>(iz) * im.grid.nx + ix] =
          static_cast<float>(elevation * std::exp(-0.5 * r2 / (sigma * sigma)) + 1e-3);
    }
  return im;
}

}  // namespace

TEST(Volume, GridLocateAndCovering) {
  const si::VolumeGrid g = si::VolumeGrid::covering({-0.01, -0.005, 0.0}, {0.01, 0.005, 0.02}, 0.5e-3);
  EXPECT_EQ(g.nx, 41);
  EXPECT_EQ(g.ny, 21);
  EXPECT_EQ(g.nz, 41);
  int x, y, z;
  ASSERT_TRUE(g.locate({0.0, 0.0, 0.01}, &x, &y, &z));
  EXPECT_EQ(x, 20);
  EXPECT_EQ(y, 10);
  EXPECT_EQ(z, 20);
  EXPECT_FALSE(g.locate({0.0103, 0.0, 0.01}, &x, &y, &z));
  EXPECT_THROW(si::VolumeGrid::covering({0, 0, 0}, {1, 1, 1}, 0.0), std::invalid_argument);
  EXPECT_THROW(si::VolumeGrid::covering({0, 0, 0}, {1, 1, 1}, 1e-4), std::invalid_argument);  // 10^12 voxels
}

TEST(Volume, PixelToSpecimenUsesXCrossYAsDepth) {
  // Probe row along specimen y, probe y along -x: x cross y = +z.
  const snake_ut::ProbePose p = downPose(0.01, 0.02, M_PI / 2);
  const si::Vec3 q = si::pixelToSpecimen(p, 0.003, 0.007);
  EXPECT_NEAR(q[0], 0.01, 1e-12);
  EXPECT_NEAR(q[1], 0.023, 1e-12);
  EXPECT_NEAR(q[2], 0.007, 1e-12);
}

TEST(Volume, PointReflectorFromSeveralPosesLandsAtOneVoxel) {
  const si::Vec3 q{0.0042, -0.0031, 0.0123};
  const si::VolumeGrid g = si::VolumeGrid::covering({-0.02, -0.02, 0.0}, {0.02, 0.02, 0.02}, 0.5e-3);
  int qx, qy, qz;
  ASSERT_TRUE(g.locate(q, &qx, &qy, &qz));
  for (si::Compounding mode : {si::Compounding::kMax, si::Compounding::kMean}) {
    si::Compounder c(g, mode);
    // Five poses whose imaging planes all pass through q: rows along four directions, offsets along the row.
    const double angles[] = {0.0, M_PI / 4, M_PI / 2, 3 * M_PI / 4, M_PI / 3};
    const double along[] = {0.0, 0.006, -0.004, 0.009, -0.008};
    for (int k = 0; k < 5; ++k) {
      const double a = angles[k];
      const double px = q[0] - along[k] * std::cos(a), py = q[1] - along[k] * std::sin(a);
      const snake_ut::ProbePose pose = downPose(px, py, a);
      EXPECT_GT(c.add(pointImage(pose, q, 0.2e-3, 2e-3), pose), 1000u);
    }
    EXPECT_EQ(c.images(), 5);
    const si::Volume v = c.volume();
    std::size_t best = 0;
    for (std::size_t i = 0; i < v.value.size(); ++i)
      if (v.value[i] > v.value[best]) best = i;
    EXPECT_EQ(best, g.index(qx, qy, qz)) << si::toString(mode);
    // max: the spot's peak; mean: the average of the 0.1 mm pixels inside the 0.5 mm voxel (the spot is 0.2 mm).
    if (mode == si::Compounding::kMax) {
      EXPECT_NEAR(v.value[best], 1.0, 0.05);
    } else {
      EXPECT_GT(v.value[best], 0.25);
      EXPECT_LT(v.value[best], 0.8);
    }

    const si::Map2 c_scan = si::cscan(v);
    int bc = 0, br = 0;
    for (int r = 0; r < c_scan.rows; ++r)
      for (int col = 0; col < c_scan.cols; ++col)
        if (!std::isnan(c_scan.at(col, r)) &&
            (std::isnan(c_scan.at(bc, br)) || c_scan.at(col, r) > c_scan.at(bc, br))) {
          bc = col;
          br = r;
        }
    EXPECT_EQ(bc, qx);
    EXPECT_EQ(br, qy);
    EXPECT_TRUE(std::isnan(c_scan.at(0, 0)));  // corners of the box: no image plane reached them

    // B-scan along x through q's y: its peak sits at q's x (from the segment's start) and depth.
    const si::Map2 b = si::bscan(v, {-0.02, q[1], 0}, {0.02, q[1], 0}, 0.0);
    int pc = 0, pr = 0;
    for (int r = 0; r < b.rows; ++r)
      for (int col = 0; col < b.cols; ++col)
        if (!std::isnan(b.at(col, r)) && (std::isnan(b.at(pc, pr)) || b.at(col, r) > b.at(pc, pr))) {
          pc = col;
          pr = r;
        }
    EXPECT_NEAR(-0.02 + b.u0 + pc * b.du, q[0], 0.26e-3);
    EXPECT_NEAR(b.v0 + pr * b.dv, q[2], 0.26e-3);
  }
}

TEST(Volume, ElevationSplatFillsTheStepBetweenFrames) {
  // A raster along y at a 2 mm step with 0.5 mm voxels: without the splat three of every four y-slices stay empty.
  const si::VolumeGrid g = si::VolumeGrid::covering({-0.01, -0.01, 0.002}, {0.01, 0.01, 0.018}, 0.5e-3);
  for (double half : {0.0, 1.0e-3}) {
    si::Compounder c(g, si::Compounding::kMax, half);
    for (int k = 0; k <= 10; ++k) {
      const snake_ut::ProbePose pose = downPose(0.0, -0.01 + 0.002 * k, 0.0);
      c.add(pointImage(pose, {0.0, 0.0, 0.01}, 0.3e-3, 2e-3), pose);
    }
    const si::Volume v = c.volume();
    int empty_slices = 0;
    for (int iy = 0; iy < g.ny; ++iy) empty_slices += v.hits[g.index(20, iy, 16)] == 0;
    EXPECT_EQ(empty_slices, half > 0 ? 0 : 30) << half;
  }
}

TEST(Volume, MeanLowersNoiseWhereFramesOverlap) {
  // The same voxel seen by 16 frames of independent noise: the mean's spread is about a quarter of one frame's.
  const si::VolumeGrid g = si::VolumeGrid::covering({-0.005, 0.0, 0.005}, {0.005, 0.0, 0.015}, 1e-3);
  si::Compounder mean(g, si::Compounding::kMean), mx(g, si::Compounding::kMax);
  std::uint32_t state = 12345;
  auto uniform = [&]() {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / double(1 << 24);
  };
  for (int k = 0; k < 16; ++k) {
    snake_ut::TfmImage im;
    im.grid = snake_ut::ImagingGrid::centred(0.0, 0.010, 1e-3, 11, 11);
    for (std::size_t i = 0; i < im.grid.pixels(); ++i) im.amplitude.push_back(static_cast<float>(uniform()));
    mean.add(im, downPose(0, 0, 0));
    mx.add(im, downPose(0, 0, 0));
  }
  const si::Volume vm = mean.volume(), vx = mx.volume();
  for (std::size_t i = 0; i < vm.value.size(); ++i) {
    EXPECT_EQ(vm.hits[i], 16u);
    EXPECT_NEAR(vm.value[i], 0.5, 0.25);
    EXPECT_GT(vx.value[i], 0.6);
  }
}
