/**
 * @file test_tip_path.cpp
 * @brief Corner rounding keeps the curvature at 1 / radius on every sample; infeasible polylines are refused.
 */
#include <gtest/gtest.h>

#include "snake_motion_planning/tip_path.h"

namespace smp = snake_motion_planning;

TEST(TipPath, RoundedCornersKeepTheBendRadius) {
  const smp::Points poly{{0, 0, 0}, {1, 0, 0}, {1.5, 0.4, 0.2}, {2.5, 0.4, 0.0}};
  const double radius = 0.3;
  const smp::RoundedPath r = smp::roundCorners(poly, radius, 0.005);
  ASSERT_TRUE(r.feasible) << r.why;
  EXPECT_EQ(r.samples.front(), poly.front());
  EXPECT_EQ(r.samples.back(), poly.back());
  for (std::size_t i = 1; i < r.samples.size(); ++i) EXPECT_LE((r.samples[i] - r.samples[i - 1]).norm(), 0.005 + 1e-12);
  const double k = smp::maxDiscreteCurvature(r.samples);
  EXPECT_LE(k, 1.0 / radius + 1e-6);
  EXPECT_GT(k, 0.95 / radius);
  // A B-spline on the samples as control points stays close to the bound.
  const snake_kinematics::CubicBSpline spline(r.samples);
  const double ks = smp::maxCurvature(spline, spline.minParameter(), spline.maxParameter(), 0.001);
  EXPECT_LE(ks, 1.1 / radius);
}

TEST(TipPath, TooTightIsRefused) {
  // Two sharp turns 50 mm apart cannot both be rounded with 0.3 m arcs.
  const smp::RoundedPath r = smp::roundCorners({{0, 0, 0}, {1, 0, 0}, {1, 0.05, 0}, {2, 0.05, 0}}, 0.3, 0.01);
  EXPECT_FALSE(r.feasible);
  EXPECT_FALSE(r.why.empty());
  // A reversal is refused.
  EXPECT_FALSE(smp::roundCorners({{0, 0, 0}, {1, 0, 0}, {0, 0.01, 0}}, 0.01, 0.01).feasible);
  // A straight line needs no arc.
  const smp::RoundedPath s = smp::roundCorners({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, 0.3, 0.1);
  ASSERT_TRUE(s.feasible);
  EXPECT_NEAR(s.length, 2.0, 1e-12);
  EXPECT_EQ(smp::maxDiscreteCurvature(s.samples), 0.0);
}
