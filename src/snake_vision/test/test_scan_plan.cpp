// Scan plan on analytic surfaces: line spacing and overlap from the array's coverage, step from the beam width,
// probe frames against the true normals, coverage of the region, clipping where the region leaves the surface.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "snake_vision/scan_plan.h"
#include "test_geometry.h"

using namespace snake_vision;
using Vec3 = Eigen::Vector3d;
using snake_vision::test::angle;
using snake_vision::test::deg;

namespace {

// A plate in the plane z = 0.3, seen from above, over x in [-a, a], y in [-b, b].
BSplineSurface plate(double a, double b) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-a, a), uy(-b, b);
  std::normal_distribution<double> noise(0.0, 0.2e-3);
  std::vector<Vec3> pts;
  for (int k = 0; k < 8000; ++k) pts.emplace_back(ux(rng), uy(rng), 0.3 + noise(rng));
  return BSplineSurface::fit(pts, SurfaceFitOptions{}, Vec3(0, 0, 1));
}

// The outer wall of a pipe of radius r along x (axis through (0, 0, 1)), seen from above over +-60 degrees.
BSplineSurface pipe(double r) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> ut(-1.05, 1.05), ux(-0.2, 0.2);
  std::normal_distribution<double> noise(0.0, 0.2e-3);
  std::vector<Vec3> pts;
  for (int k = 0; k < 10000; ++k) {
    const double t = ut(rng);
    pts.push_back(Vec3(ux(rng), 0.0, 1.0) + (r + noise(rng)) * Vec3(0.0, std::sin(t), std::cos(t)));
  }
  SurfaceFitOptions o;
  o.base = BaseShape::kCylinder;
  return BSplineSurface::fit(pts, o, Vec3(0, 0, 2));
}

void expectProbeFrame(const PlannedPoint& p, const Vec3& true_normal, const Vec3& line_direction, double tol_deg) {
  const Eigen::Matrix3d r = p.pose.linear();
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-9);
  EXPECT_LT(deg(angle(r.col(2), -true_normal)), tol_deg) << "probe z is the inward normal";
  EXPECT_LT(std::fabs(r.col(0).dot(line_direction.normalized())), 0.02) << "probe x lies across the line";
}

}  // namespace

TEST(ScanPlan, BeamWidthAndSteps) {
  ScanPlanOptions o;
  const double lambda = 5900.0 / 5e6;
  EXPECT_NEAR(o.beamWidth(0.040), 0.88 * lambda * 0.040 / 0.010, 1e-12);  // far field
  EXPECT_NEAR(o.beamWidth(0.001), 0.22 * 0.010, 1e-12);                   // floored at the natural focus
  EXPECT_NEAR(o.nominalStep(), std::min(0.005, 0.9 * 0.88 * lambda * 0.040 / 0.010), 1e-12);
  EXPECT_NEAR(o.nominalLineSpacing(), 0.0384 * 0.9, 1e-12);
}

TEST(ScanPlan, PlateRasterCoversTheRegionWithOverlap) {
  const BSplineSurface s = plate(0.15, 0.12);
  ScanRegion roi;
  roi.id = "plate_roi";
  roi.centre = Vec3(0.01, -0.02, 0.305);  // 5 mm above the plate: projected onto it
  roi.line_direction = Vec3(1.0, 1.0, 0.0);
  roi.length = 0.12;
  roi.width = 0.10;
  const ScanPlanOptions o;
  const ScanPlanResult plan = planScan(s, roi, o);
  std::printf(
      "[ figures  ] plate: %zu lines, spacing %.2f mm, overlap %.1f %%, step %.2f mm, %d points, coverage "
      "%.1f %%\n",
      plan.lines.size(), plan.line_spacing * 1e3, plan.overlap * 100, plan.step * 1e3, plan.points,
      plan.coverage * 100);
  EXPECT_EQ(plan.roi_id, "plate_roi");
  EXPECT_EQ(plan.lines.size(), 3u);  // ceil((100 - 38.4) / 34.56) + 1
  EXPECT_LE(plan.line_spacing, o.nominalLineSpacing() + 1e-12);
  EXPECT_GE(plan.overlap, 0.10);
  EXPECT_LE(plan.step, o.nominalStep() + 1e-12);
  EXPECT_EQ(plan.clipped_points, 0);
  EXPECT_TRUE(plan.clipping.empty());
  EXPECT_DOUBLE_EQ(plan.coverage, 1.0);
  for (const PlannedLine& l : plan.lines) {
    ASSERT_GE(l.points.size(), 2u);
    for (const PlannedPoint& p : l.points) {
      EXPECT_NEAR(p.pose.translation().z(), 0.3, 0.3e-3);
      expectProbeFrame(p, Vec3::UnitZ(), roi.line_direction, 0.3);
    }
    // Neighbouring points one step apart; approach and retreat at the standoff above the ends.
    for (std::size_t k = 1; k < l.points.size(); ++k)
      EXPECT_NEAR((l.points[k].pose.translation() - l.points[k - 1].pose.translation()).norm(), plan.step, 1e-4);
    EXPECT_NEAR((l.approach.translation() - l.points.front().pose.translation()).z(), o.standoff, 1e-3);
    EXPECT_NEAR((l.retreat.translation() - l.points.back().pose.translation()).z(), o.standoff, 1e-3);
  }
  // Boustrophedon: line 1 runs the other way.
  const Vec3 d0 = plan.lines[0].points.back().pose.translation() - plan.lines[0].points.front().pose.translation();
  const Vec3 d1 = plan.lines[1].points.back().pose.translation() - plan.lines[1].points.front().pose.translation();
  EXPECT_LT(d0.dot(d1), 0.0);
  // Lines run along the line direction, the region's length long.
  EXPECT_LT(deg(angle(d0, roi.line_direction)), 0.5);
  EXPECT_NEAR(d0.norm(), roi.length, 1e-3);
}

TEST(ScanPlan, GirthWeldOnAPipe) {
  const double r = 0.084;
  const BSplineSurface s = pipe(r);
  ScanRegion roi;
  roi.id = "girth_weld";
  roi.centre = Vec3(0.0, 0.0, 1.0 + r);
  roi.line_direction = Vec3(0.0, 1.0, 0.0);  // along the girth weld: round the pipe
  roi.length = 0.12;                         // about 82 degrees of arc
  roi.width = 0.06;                          // across the weld, along the axis
  const ScanPlanResult plan = planScan(s, roi, ScanPlanOptions{});
  ASSERT_GT(plan.points, 10);
  double normal_err = 0.0, radial_err = 0.0, k_err = 0.0;
  for (const PlannedLine& l : plan.lines)
    for (const PlannedPoint& p : l.points) {
      const Vec3 q = p.pose.translation();
      const Vec3 radial = Vec3(0.0, q.y(), q.z() - 1.0);
      radial_err = std::max(radial_err, std::fabs(radial.norm() - r));
      normal_err = std::max(normal_err, deg(angle(-p.pose.linear().col(2), radial)));
      k_err = std::max(k_err, std::fabs(p.curvature * r - 1.0));
      // The element row (x) lies along the pipe axis: across the girth weld.
      EXPECT_GT(std::fabs(p.pose.linear().col(0).x()), 0.999);
    }
  std::printf(
      "[ figures  ] pipe: %zu lines, %d points, normal error max %.3f deg, off the true wall %.3f mm, "
      "curvature error max %.2f %%, coverage %.1f %%\n",
      plan.lines.size(), plan.points, normal_err, radial_err * 1e3, 100 * k_err, plan.coverage * 100);
  EXPECT_LT(normal_err, 1.0);  // goal: probe normal within 1 degree of the true surface normal
  EXPECT_LT(radial_err, 0.3e-3);
  EXPECT_LT(k_err, 0.05);
  EXPECT_DOUBLE_EQ(plan.coverage, 1.0);
  // The arc length between points along a line is the step.
  const PlannedLine& l0 = plan.lines.front();
  EXPECT_NEAR((l0.points[1].pose.translation() - l0.points[0].pose.translation()).norm(), plan.step, 0.2e-3);
}

TEST(ScanPlan, RegionPastTheSurfaceIsClippedAndReported) {
  const BSplineSurface s = plate(0.1, 0.1);
  ScanRegion roi;
  roi.centre = Vec3(0.1, 0.0, 0.3);  // half of it beyond the plate's edge at x = 0.1
  roi.line_direction = Vec3(0.0, 1.0, 0.0);
  roi.length = 0.08;
  roi.width = 0.1;
  const ScanPlanResult plan = planScan(s, roi, ScanPlanOptions{});
  std::printf("clipping: %s; coverage %.1f %%\n", plan.clipping.c_str(), 100 * plan.coverage);
  EXPECT_GT(plan.clipped_points, 0);
  EXPECT_NE(plan.clipping.find("reaches past the fitted surface"), std::string::npos) << plan.clipping;
  EXPECT_NEAR(plan.clipped_area, 0.5, 0.15);
  EXPECT_LT(plan.coverage, 0.65);
  for (const PlannedLine& l : plan.lines)
    for (const PlannedPoint& p : l.points) EXPECT_LT(p.pose.translation().x(), 0.1 + 0.011);
}

TEST(ScanPlan, BadRegionsAreNamed) {
  const BSplineSurface s = plate(0.1, 0.1);
  ScanRegion roi;
  roi.id = "bad";
  roi.centre = Vec3(0.0, 0.0, 0.9);  // 0.6 m above the plate
  try {
    planScan(s, roi, ScanPlanOptions{});
    ADD_FAILURE() << "a region far off the surface was planned";
  } catch (const SurfaceError& e) {
    EXPECT_NE(std::string(e.what()).find("from the fitted surface"), std::string::npos) << e.what();
  }
  roi.centre = Vec3(0.0, 0.0, 0.3);
  roi.line_direction = Vec3(0.0, 0.0, 1.0);
  EXPECT_THROW(planScan(s, roi, ScanPlanOptions{}), SurfaceError);
  roi.line_direction = Vec3(1.0, 0.0, 0.0);
  roi.width = 0.0;
  EXPECT_THROW(planScan(s, roi, ScanPlanOptions{}), SurfaceError);
  roi.width = 0.05;
  roi.centre.x() = std::nan("");
  EXPECT_THROW(planScan(s, roi, ScanPlanOptions{}), SurfaceError);
  roi.centre = Vec3(0.5, 0.5, 0.3);  // beside the plate
  EXPECT_THROW(planScan(s, roi, ScanPlanOptions{}), SurfaceError);
  ScanPlanOptions o;
  o.overlap = 0.05;
  roi.centre = Vec3(0.0, 0.0, 0.3);
  EXPECT_THROW(planScan(s, roi, o), snake_common::OptionsError);
}

// A weld found by the fit (two toe creases of constant v): the lines run parallel to the toes, whatever the region's
// direction says (here 4 deg off them), centred across on the weld's centre line; without it they follow the region.
TEST(ScanPlan, LinesFollowTheWeldFound) {
  const BSplineSurface s = plate(0.15, 0.12);
  ScanRegion roi;
  roi.id = "weld";
  roi.centre = Vec3(0.0, 0.0, 0.3);
  const SurfacePoint c = s.closest(roi.centre);
  const Vec3 toe = c.du.normalized();  // the weld runs along u
  roi.line_direction = Eigen::AngleAxisd(4.0 * M_PI / 180.0, Vec3::UnitZ()) * toe;
  roi.length = 0.10;
  roi.width = 0.06;
  FitReport fit;
  fit.creases_v = {c.v + 0.001, c.v + 0.019};  // a 18 mm cap whose centre line is 10 mm off the region's centre
  const std::optional<WeldLines> weld = weldOf(fit);
  ASSERT_TRUE(weld);
  EXPECT_TRUE(weld->along_u);
  EXPECT_NEAR(weld->centre, c.v + 0.010, 1e-12);
  EXPECT_NEAR(weld->width, 0.018, 1e-12);
  const ScanPlanResult plan = planScan(s, roi, ScanPlanOptions{}, weld);
  std::printf("[ figures  ] %s\n", plan.alignment.c_str());
  EXPECT_NE(plan.alignment.find("turned 4.0 deg"), std::string::npos) << plan.alignment;
  ASSERT_EQ(plan.lines.size(), 2u);
  double mid = 0.0;
  for (const auto& line : plan.lines) {
    ASSERT_GT(line.points.size(), 10u);
    for (const auto& p : line.points) EXPECT_NEAR(p.v, line.points.front().v, 1e-9) << "parallel to the toes";
    EXPECT_GT(std::fabs(line.points.front().v - weld->centre), 0.5 * weld->width) << "beside the cap, not on it";
    mid += 0.5 * line.points.front().v;
  }
  EXPECT_NEAR(mid, weld->centre, 1e-6) << "centred on the weld";
  EXPECT_NEAR(plan.coverage, 1.0, 1e-9);
  // Without the weld the lines follow the region's direction: 4 deg off the toes, 7 mm across over 100 mm.
  const ScanPlanResult free = planScan(s, roi, ScanPlanOptions{});
  EXPECT_TRUE(free.alignment.empty());
  const auto& l0 = free.lines.front().points;
  EXPECT_GT(std::fabs(l0.back().v - l0.front().v), 0.005);
  // A weld 25 mm off the region's centre (a crease of a coarse model, say) is not taken for the region's.
  fit.creases_v = {c.v + 0.016, c.v + 0.034};
  const ScanPlanResult far = planScan(s, roi, ScanPlanOptions{}, weldOf(fit));
  EXPECT_NE(far.alignment.find("25.0 mm from the region's centre"), std::string::npos) << far.alignment;
  EXPECT_NE(far.alignment.find("not taken"), std::string::npos) << far.alignment;
  EXPECT_NEAR(far.lines.front().points.front().v, l0.front().v, 1e-9);
  // Not a weld: one crease, or creases along both parameters.
  fit.creases_v = {0.01};
  EXPECT_FALSE(weldOf(fit));
  fit.creases_v = {0.01, 0.02};
  fit.creases_u = {0.0, 0.01};
  EXPECT_FALSE(weldOf(fit));
}
