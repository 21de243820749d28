#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "snake_kinematics/bspline.h"

namespace sk = snake_kinematics;
using Eigen::Vector3d;

namespace {

/// Points on a helix of radius r and pitch c (per radian): curvature r / (r^2 + c^2).
std::vector<Vector3d> helixPoints(double r, double c, double t_max, int n) {
  std::vector<Vector3d> pts;
  for (int i = 0; i < n; ++i) {
    const double t = t_max * i / (n - 1);
    pts.emplace_back(r * std::cos(t), r * std::sin(t), c * t);
  }
  return pts;
}

sk::CubicBSpline wavyCurve() {
  return sk::CubicBSpline({Vector3d(0, 0, 0), Vector3d(0.2, 0.05, 0), Vector3d(0.4, -0.1, 0.05),
                           Vector3d(0.6, 0.0, 0.15), Vector3d(0.8, 0.2, 0.1), Vector3d(1.0, 0.1, -0.05),
                           Vector3d(1.2, 0.0, 0.0)});
}

/// Composite Simpson integral of |P'| over [u0, u1] with many panels: an independent arc-length reference.
double simpsonLength(const sk::CubicBSpline& c, double u0, double u1, int panels = 20000) {
  const double h = (u1 - u0) / panels;
  double sum = 0.0;
  Vector3d d[2];
  for (int i = 0; i <= panels; ++i) {
    c.derivatives(u0 + i * h, 1, d);
    const double w = (i == 0 || i == panels) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += w * d[1].norm();
  }
  return sum * h / 3.0;
}

}  // namespace

TEST(CubicBSpline, ClampedEndsAndPartitionOfUnity) {
  const sk::CubicBSpline c = wavyCurve();
  EXPECT_TRUE(c.point(c.minParameter()).isApprox(c.controlPoints().front(), 1e-14));
  EXPECT_TRUE((c.point(c.maxParameter()) - c.controlPoints().back()).norm() < 1e-14);
  // A translated control polygon translates the curve (partition of unity of the basis).
  std::vector<Vector3d> shifted = c.controlPoints();
  for (auto& p : shifted) p += Vector3d(1, 2, 3);
  const sk::CubicBSpline c2(shifted, c.knots());
  for (double u = c.minParameter(); u <= c.maxParameter(); u += 0.013) {
    EXPECT_LT((c2.point(u) - c.point(u) - Vector3d(1, 2, 3)).norm(), 1e-13) << u;
  }
  EXPECT_EQ(c.knots().size(), c.controlPoints().size() + 4);
}

TEST(CubicBSpline, DerivativesMatchFiniteDifferences) {
  const sk::CubicBSpline c = wavyCurve();
  const double h = 1e-5;
  for (double u = c.minParameter() + 0.01; u < c.maxParameter() - 0.01; u += 0.037) {
    Vector3d d[4];
    Vector3d dp[4];
    Vector3d dm[4];
    c.derivatives(u, 3, d);
    c.derivatives(u + h, 3, dp);
    c.derivatives(u - h, 3, dm);
    EXPECT_LT((d[1] - (dp[0] - dm[0]) / (2 * h)).norm(), 1e-6 * (1 + d[1].norm())) << u;
    EXPECT_LT((d[2] - (dp[1] - dm[1]) / (2 * h)).norm(), 1e-5 * (1 + d[2].norm())) << u;
    // The third derivative is constant per span: compare only away from knots.
    bool near_knot = false;
    for (double t : c.knots()) near_knot |= std::abs(t - u) < 2 * h;
    if (!near_knot) {
      EXPECT_LT((d[3] - (dp[2] - dm[2]) / (2 * h)).norm(), 1e-4 * (1 + d[3].norm())) << u;
    }
  }
}

TEST(CubicBSpline, FastPathsMatchTheGeneralBasisDerivatives) {
  // Orders 0 ... 2 take the closed-form cubic path, order 3 the general Cox-de Boor derivative table: on every
  // span, knots included, and at both ends the two must agree to rounding.
  const sk::CubicBSpline c = wavyCurve();
  std::vector<double> us = c.knots();
  for (double u = c.minParameter(); u <= c.maxParameter(); u += 0.0173) us.push_back(u);
  for (double u : us) {
    Vector3d general[4];
    c.derivatives(u, 3, general);
    for (int order = 0; order <= 2; ++order) {
      Vector3d fast[4];
      c.derivatives(u, order, fast);
      for (int k = 0; k <= order; ++k) {
        EXPECT_LT((fast[k] - general[k]).norm(), 1e-12 * (1 + general[k].norm()))
            << "u " << u << " order " << order << " derivative " << k;
      }
    }
  }
}

TEST(CubicBSpline, StraightControlPolygonGivesStraightUnitSpeedCurve) {
  // Equally spaced collinear control points: the curve is the segment, its length the polygon's.
  std::vector<Vector3d> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(0.1 * i, 0, 0);
  const sk::CubicBSpline c(pts);
  EXPECT_NEAR(c.length(), 0.7, 1e-12);
  for (double u = 0; u <= c.maxParameter(); u += 0.05) {
    const Vector3d p = c.point(u);
    EXPECT_NEAR(p.y(), 0.0, 1e-15);
    EXPECT_NEAR(p.z(), 0.0, 1e-15);
    EXPECT_NEAR(c.curvature(u), 0.0, 1e-9);
  }
}

TEST(CubicBSpline, ArcLengthAgainstSimpsonAndInverse) {
  const sk::CubicBSpline c = wavyCurve();
  const double total = simpsonLength(c, c.minParameter(), c.maxParameter());
  EXPECT_NEAR(c.length(), total, 1e-9);
  EXPECT_NEAR(c.arcLength(c.minParameter(), c.maxParameter()), total, 1e-9);
  const double u0 = 0.17;
  const double u1 = 0.93;
  EXPECT_NEAR(c.arcLength(u0, u1), simpsonLength(c, u0, u1), 1e-9);
  EXPECT_NEAR(c.arcLength(u1, u0), -c.arcLength(u0, u1), 1e-15);
  for (double s = 0.0; s <= total; s += total / 37) {
    const double u = c.parameterAtArcLength(s);
    EXPECT_NEAR(c.arcLength(c.minParameter(), u), s, 1e-10) << s;
  }
  EXPECT_NEAR(c.arcLength(u0, c.advance(u0, 0.25)), 0.25, 1e-9);  // quadrature error of a split span
  EXPECT_NEAR(c.arcLength(u0, c.advance(u0, -0.1)), -0.1, 1e-9);
}

TEST(CubicBSpline, InterpolationPassesThroughPointsAndHelixCurvature) {
  const double r = 0.3;
  const double pitch = 0.05;
  const std::vector<Vector3d> pts = helixPoints(r, pitch, 2 * M_PI, 60);
  std::vector<double> params;
  const sk::CubicBSpline c = sk::CubicBSpline::interpolate(pts, &params);
  ASSERT_EQ(params.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_LT(c.closestPoint(pts[i]).residual, 1e-10);
    EXPECT_LT((c.point(params[i]) - pts[i]).norm(), 1e-12);
  }
  const double k_exact = r / (r * r + pitch * pitch);
  const double length_exact = 2 * M_PI * std::sqrt(r * r + pitch * pitch);
  EXPECT_NEAR(c.length(), length_exact, 1e-5);
  // Away from the ends (free end conditions) curvature and the TNB frame match the helix.
  for (double s = 0.3; s < length_exact - 0.3; s += 0.1) {
    const double u = c.parameterAtArcLength(s);
    EXPECT_NEAR(c.curvature(u), k_exact, 2e-3 * k_exact) << s;
    const sk::TnbFrame f = c.tnbFrame(u);
    const double t = s / std::sqrt(r * r + pitch * pitch);
    const Vector3d normal_exact(-std::cos(t), -std::sin(t), 0.0);
    EXPECT_GT(f.normal.dot(normal_exact), 0.9999) << s;
    const Vector3d binormal_exact =
        Vector3d(pitch * std::sin(t), -pitch * std::cos(t), r) / std::sqrt(r * r + pitch * pitch);
    EXPECT_GT(f.binormal.dot(binormal_exact), 0.9999) << s;
    EXPECT_NEAR(f.tangent.cross(f.normal).dot(f.binormal), 1.0, 1e-12);
    EXPECT_NEAR(f.pose().linear().determinant(), 1.0, 1e-12);
  }
}

TEST(CubicBSpline, TnbFallbackOnStraightPart) {
  const sk::CubicBSpline c = sk::CubicBSpline::interpolate({Vector3d(0, 0, 0), Vector3d(1, 0, 0)});
  const sk::TnbFrame f = c.tnbFrame(0.5, Vector3d(0, 0.3, 0.4));
  EXPECT_DOUBLE_EQ(f.curvature, 0.0);
  EXPECT_TRUE(f.tangent.isApprox(Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE(f.normal.isApprox(Vector3d(0, 0.6, 0.8), 1e-12));
  EXPECT_TRUE(f.binormal.isApprox(Vector3d(0, -0.8, 0.6), 1e-12));
}

TEST(CubicBSpline, ClosestPointIsOrthogonalProjection) {
  const sk::CubicBSpline c = wavyCurve();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-0.1, 0.1);
  for (int i = 0; i < 50; ++i) {
    const double u_true = 0.1 + 1.0 * i / 50;
    Vector3d d[2];
    c.derivatives(u_true, 1, d);
    // Offset orthogonally by a few cm: the projection of the offset point must come back to u_true.
    const Vector3d off = d[1].unitOrthogonal() * 0.01 * (1 + uni(rng));
    const sk::CurveHit hit = c.closestPoint(d[0] + off);
    EXPECT_NEAR(hit.u, u_true, 1e-7) << i;
    EXPECT_NEAR(hit.residual, off.norm(), 1e-9);
    // The same with a warm start.
    EXPECT_NEAR(c.closestPoint(d[0] + off, u_true + 0.02).u, u_true, 1e-7);
  }
}

TEST(CubicBSpline, SphereIntersection) {
  const sk::CubicBSpline c = wavyCurve();
  const Vector3d centre = c.point(0.3);
  for (double r : {0.05, 0.15, 0.3}) {
    const auto hit = c.intersectSphere(centre, r, 0.3, 1e-8);
    ASSERT_TRUE(hit.has_value()) << r;
    EXPECT_NEAR((hit->point - centre).norm(), r, 1e-8);
    EXPECT_GT(hit->u, 0.3);
    // First crossing: every earlier point is inside.
    for (double u = 0.3; u < hit->u - 1e-6; u += (hit->u - 0.3) / 50) EXPECT_LT((c.point(u) - centre).norm(), r);
    const auto warm = c.intersectSphere(centre, r, 0.3, 1e-8, hit->u + 0.01);
    ASSERT_TRUE(warm.has_value());
    EXPECT_NEAR(warm->u, hit->u, 1e-6);
  }
  EXPECT_FALSE(c.intersectSphere(centre, 5.0, 0.3, 1e-8).has_value());
}

TEST(SegmentSurface, ForwardInverseAndBrackets) {
  sk::SegmentSurface s;
  s.frame.translation() = Vector3d(0.1, 0.2, 0.3);
  s.frame.linear() = Eigen::AngleAxisd(0.4, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_NEAR(s.rMax(), 0.150, 1e-15);
  EXPECT_NEAR(s.rMin(), std::sqrt(0.061 * 0.061 + 0.089 * 0.089 + std::sqrt(3.0) * 0.061 * 0.089), 1e-15);
  for (double ti : {-0.5, -0.1, 0.0, 0.3, 0.52}) {
    for (double tj : {-0.52, -0.2, 0.0, 0.4}) {
      const Vector3d p = s.distalPoint(ti, tj);
      EXPECT_NEAR(s.signedDistance(p), 0.0, 1e-14);
      const auto a = s.anglesFor(p);
      EXPECT_NEAR(a[0], ti, 1e-12);
      EXPECT_NEAR(a[1], tj, 1e-12);
      const double r = (p - s.frame.translation()).norm();
      EXPECT_LE(r, s.rMax() + 1e-12);
      EXPECT_GE(r, s.rMin() - 1e-12);
    }
  }
}

TEST(CubicBSpline, SegmentSurfaceIntersectionMatchesEq329) {
  // A curve leaving the segment origin: the crossing with S gives angles whose distal point is on the curve.
  const sk::CubicBSpline c({Vector3d(-0.1, 0, 0), Vector3d(0, 0, 0), Vector3d(0.08, 0.01, 0.01),
                            Vector3d(0.15, 0.04, 0.03), Vector3d(0.25, 0.08, 0.05)});
  sk::SegmentSurface s;
  const double u0 = c.closestPoint(Vector3d::Zero()).u;
  const auto hit = c.intersectSegmentSurface(s, u0, 0.02e-3, 300);
  ASSERT_TRUE(hit.has_value());
  EXPECT_LE(hit->residual, 0.02e-3);
  const auto a = s.anglesFor(hit->point);
  EXPECT_LT((s.distalPoint(a[0], a[1]) - hit->point).norm(), 0.03e-3);
  const double r = hit->point.norm();
  EXPECT_GE(r, s.rMin() - 1e-6);
  EXPECT_LE(r, s.rMax() + 1e-6);
  // Warm start from the answer converges to the same crossing.
  const auto warm = c.intersectSegmentSurface(s, u0, 0.02e-3, 300, hit->u);
  ASSERT_TRUE(warm.has_value());
  EXPECT_NEAR(warm->u, hit->u, 1e-4);
  // Newton from an offset guess (the FTL and hybrid loops pass the node of a nearby configuration): the same
  // crossing within the tolerance, from either side.
  for (double offset : {-0.03, -0.01, 0.004, 0.02, 0.05}) {
    const auto near = c.intersectSegmentSurface(s, u0, 0.02e-3, 300, hit->u + offset);
    ASSERT_TRUE(near.has_value()) << offset;
    EXPECT_LE(near->residual, 0.02e-3) << offset;
    EXPECT_LT((near->point - hit->point).norm(), 0.1e-3) << offset;
  }
  // A curve climbing steeper than the distal joint's 30 deg: the crossing lies inside the r_min sphere and
  // needs a distal angle beyond the limit (the caller limits it).
  const sk::CubicBSpline steep({Vector3d(-0.1, 0, 0), Vector3d(0, 0, 0), Vector3d(0.05, 0, 0.06),
                                Vector3d(0.08, 0, 0.15), Vector3d(0.1, 0, 0.25)});
  const auto steep_hit = steep.intersectSegmentSurface(s, steep.closestPoint(Vector3d::Zero()).u, 0.02e-3, 300);
  ASSERT_TRUE(steep_hit.has_value());
  EXPECT_LE(steep_hit->residual, 0.02e-3);
  EXPECT_LT(steep_hit->point.norm(), s.rMin());
  EXPECT_GT(s.anglesFor(steep_hit->point)[1], M_PI / 6);
}

TEST(CubicBSpline, AppendRemoveKeepClampedKnotsAndEarlierShape) {
  sk::CubicBSpline c = wavyCurve();
  const sk::CubicBSpline original = c;
  c.appendControlPoint(Vector3d(1.4, 0.1, 0.0));
  EXPECT_EQ(c.knots().size(), c.controlPoints().size() + 4);
  EXPECT_TRUE((c.point(c.maxParameter()) - Vector3d(1.4, 0.1, 0.0)).norm() < 1e-14);
  for (int i = 1; i < 4; ++i) {
    EXPECT_EQ(c.knots()[i], c.knots()[0]);
    EXPECT_EQ(c.knots()[c.knots().size() - 1 - i], c.knots().back());
  }
  // Local support: spans that do not touch the last 3 control points are unchanged.
  const double u_safe = original.knots()[original.controlPoints().size() - 3];
  for (double u = 0; u < u_safe; u += 0.02) EXPECT_LT((c.point(u) - original.point(u)).norm(), 1e-14) << u;
  // The per-span knot tables follow the new knots: the appended curve equals one built from its polygon and knots.
  const sk::CubicBSpline rebuilt(c.controlPoints(), c.knots());
  for (double u = c.minParameter(); u <= c.maxParameter(); u += 0.013) {
    Vector3d a[3], b[3];
    c.derivatives(u, 2, a);
    rebuilt.derivatives(u, 2, b);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a[k], b[k]) << u << " derivative " << k;
  }
  c.removeLastControlPoint();
  EXPECT_EQ(c.controlPoints().size(), original.controlPoints().size());
  EXPECT_EQ(c.knots(), original.knots());
  for (double u = 0; u <= original.maxParameter(); u += 0.02) EXPECT_LT((c.point(u) - original.point(u)).norm(), 1e-14);
  for (double u = 0; u <= original.maxParameter(); u += 0.02) {
    Vector3d a[3], b[3];
    c.derivatives(u, 2, a);
    original.derivatives(u, 2, b);
    EXPECT_LT((a[2] - b[2]).norm(), 1e-9 * (1 + b[2].norm())) << u;
  }
  // The arc-length table follows modifications.
  c.setControlPoint(6, Vector3d(1.3, 0.0, 0.0));
  EXPECT_NEAR(c.length(), simpsonLength(c, c.minParameter(), c.maxParameter()), 1e-9);
}

TEST(CubicBSpline, RejectsInvalidInput) {
  EXPECT_THROW(sk::CubicBSpline({Vector3d::Zero(), Vector3d::UnitX(), Vector3d::UnitY()}), sk::BSplineError);
  EXPECT_THROW(sk::CubicBSpline({Vector3d::Zero(), Vector3d::Zero(), Vector3d::UnitX(), Vector3d::UnitY()}),
               sk::BSplineError);
  EXPECT_THROW(sk::CubicBSpline({Vector3d::Zero(), Vector3d::UnitX(), Vector3d(NAN, 0, 0), Vector3d::UnitY()}),
               sk::BSplineError);
  const std::vector<Vector3d> four = {Vector3d::Zero(), Vector3d::UnitX(), Vector3d::UnitY(), Vector3d::UnitZ()};
  EXPECT_THROW(sk::CubicBSpline(four, {0, 0, 0, 0, 1, 1, 1}), sk::BSplineError);       // wrong size
  EXPECT_THROW(sk::CubicBSpline(four, {0, 0, 0, 0.5, 1, 1, 1, 1}), sk::BSplineError);  // not clamped
  EXPECT_THROW(sk::CubicBSpline(four, {0, 0, 0, 0, 0, 0, 0, 0}), sk::BSplineError);    // empty range
  sk::CubicBSpline c(four);
  EXPECT_THROW(c.removeLastControlPoint(), sk::BSplineError);
  EXPECT_THROW(c.appendControlPoint(Vector3d::UnitZ()), sk::BSplineError);
  EXPECT_THROW(sk::CubicBSpline::interpolate({Vector3d::Zero()}), sk::BSplineError);
}

// The free basis (tensor-product surfaces use it) is the curve's own: a curve built from it equals CubicBSpline's
// point and derivatives, the functions sum to one and their derivatives to zero.
TEST(CubicBasis, MatchesTheCurveAndPartitionsUnity) {
  const std::vector<double> knots = snake_kinematics::clampedUniformKnots(7, -0.2, 0.5);
  ASSERT_EQ(knots.size(), 11u);
  EXPECT_DOUBLE_EQ(knots.front(), -0.2);
  EXPECT_DOUBLE_EQ(knots.back(), 0.5);
  snake_kinematics::CubicBSpline::Points cp;
  for (int i = 0; i < 7; ++i) cp.emplace_back(0.1 * i, std::sin(i), 0.05 * i * i);
  const snake_kinematics::CubicBSpline curve(cp, knots);
  for (double u = -0.2; u <= 0.5 + 1e-12; u += 0.7 / 37) {
    const snake_kinematics::CubicBasis b = snake_kinematics::cubicBasisAt(knots, u, 3);
    Eigen::Vector3d d[4];
    curve.derivatives(u, 3, d);
    double sum = 0.0, dsum = 0.0;
    for (int k = 0; k <= 3; ++k) {
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      for (int j = 0; j < 4; ++j) v += b.value[k][j] * cp[static_cast<std::size_t>(b.first + j)];
      EXPECT_LT((v - d[k]).norm(), 1e-9 * (1.0 + d[k].norm())) << "u " << u << " order " << k;
    }
    for (int j = 0; j < 4; ++j) sum += b.value[0][j], dsum += b.value[1][j];
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_NEAR(dsum, 0.0, 1e-9);
  }
  EXPECT_THROW(snake_kinematics::clampedUniformKnots(3, 0.0, 1.0), snake_kinematics::BSplineError);
  EXPECT_THROW(snake_kinematics::clampedUniformKnots(5, 1.0, 1.0), snake_kinematics::BSplineError);
}
