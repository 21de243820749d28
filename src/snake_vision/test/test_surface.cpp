// B-spline surface fit of analytic surfaces with noise: a tilted plane, a pipe (cylinder) seen from one side, a
// saddle, a plate with a weld cap; residuals, normals and principal curvatures against the analytic truth; errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>

#include "snake_vision/part_model.h"
#include "snake_vision/surface.h"
#include "snake_vision/vision_options.h"
#include "test_geometry.h"

using namespace snake_vision;
using Vec3 = Eigen::Vector3d;
using snake_vision::test::angle;
using snake_vision::test::deg;

namespace {

// A rigid placement of the analytic surfaces (so that nothing relies on the world axes).
Eigen::Isometry3d placement() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(0.4, Vec3(0.3, 1.0, 0.2).normalized()) * Eigen::AngleAxisd(-0.7, Vec3::UnitZ()))
                   .toRotationMatrix();
  t.translation() = Vec3(0.8, -0.2, 0.5);
  return t;
}

struct TestCloud {
  std::vector<Vec3> points;
  std::vector<Vec3> truth;  // the noiseless point each came from
};

// Points (x, y, f(x, y)) on a grid over [-a, a] x [-b, b] in the placement, with Gaussian noise along the local z.
TestCloud heightField(const std::function<double(double, double)>& f, double a, double b, int n, double sigma,
                      unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::uniform_real_distribution<double> ux(-a, a), uy(-b, b);
  const Eigen::Isometry3d t = placement();
  TestCloud c;
  for (int k = 0; k < n; ++k) {
    const double x = ux(rng), y = uy(rng);
    const Vec3 p(x, y, f(x, y));
    c.truth.push_back(t * p);
    c.points.push_back(t * (p + Vec3(0, 0, noise(rng))));
  }
  return c;
}

// Points on a cylinder of radius r (axis = placement's x axis), over angles [-half, half] around the placement's z,
// along [-l/2, l/2], with radial Gaussian noise.
TestCloud cylinder(double r, double half, double l, int n, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::uniform_real_distribution<double> ut(-half, half), ux(-0.5 * l, 0.5 * l);
  const Eigen::Isometry3d t = placement();
  TestCloud c;
  for (int k = 0; k < n; ++k) {
    const double a = ut(rng), x = ux(rng);
    const Vec3 radial(0.0, std::sin(a), std::cos(a));
    c.truth.push_back(t * (Vec3(x, 0, 0) + r * radial));
    c.points.push_back(t * (Vec3(x, 0, 0) + (r + noise(rng)) * radial));
  }
  return c;
}

// RMS and max of the distance from the true points to the fitted surface.
void truthResiduals(const BSplineSurface& s, const std::vector<Vec3>& truth, double* rms, double* max) {
  double ss = 0.0;
  *max = 0.0;
  for (const Vec3& p : truth) {
    double d = 0.0;
    s.closest(p, &d);
    ss += d * d;
    *max = std::max(*max, std::fabs(d));
  }
  *rms = std::sqrt(ss / truth.size());
}

}  // namespace

TEST(Surface, TiltedPlaneWithNoise) {
  const TestCloud c = heightField([](double, double) { return 0.0; }, 0.15, 0.1, 6000, 0.3e-3, 1);
  const Vec3 viewpoint = placement() * Vec3(0, 0, 0.4);  // the camera was on the +z side
  FitReport rep;
  const BSplineSurface s = BSplineSurface::fit(c.points, SurfaceFitOptions{}, viewpoint, &rep);
  EXPECT_NEAR(rep.rms, 0.3e-3, 0.05e-3);  // the residual is the noise
  double rms = 0.0, max = 0.0;
  truthResiduals(s, c.truth, &rms, &max);
  std::printf("[ figures  ] plane: fit rms %.3f mm, against the truth rms %.3f mm max %.3f mm, %d x %d controls\n",
              rep.rms * 1e3, rms * 1e3, max * 1e3, rep.control_u, rep.control_v);
  EXPECT_LT(rms, 0.1e-3);
  const Vec3 n_true = placement().linear() * Vec3::UnitZ();
  double worst = 0.0, k_worst = 0.0;
  for (double u = s.uMin() + 0.01; u < s.uMax() - 0.01; u += 0.01)
    for (double v = s.vMin() + 0.01; v < s.vMax() - 0.01; v += 0.01) {
      const SurfacePoint sp = s.at(u, v);
      worst = std::max(worst, deg(angle(sp.normal, n_true)));
      k_worst = std::max(k_worst, std::fabs(sp.k1));
    }
  std::printf("[ figures  ] plane: normal error max %.3f deg, |curvature| max %.3f 1/m\n", worst, k_worst);
  EXPECT_LT(worst, 0.2);
  EXPECT_LT(k_worst, 0.5);  // radius > 2 m: flat
  EXPECT_TRUE(rep.creases_u.empty() && rep.creases_v.empty()) << "a crease on a plain plane";
}

TEST(Surface, PipeSeenFromOneSide) {
  const double r = 0.084;  // pipe_girth_weld: OD 168 mm
  const TestCloud c = cylinder(r, 1.0, 0.3, 8000, 0.3e-3, 2);
  for (const bool hint : {false, true}) {
    SurfaceFitOptions o;
    o.base = BaseShape::kCylinder;
    if (hint) o.axis_hint = placement().linear() * Vec3(1.0, 0.05, 0.0);  // roughly along the axis
    FitReport rep;
    const BSplineSurface s = BSplineSurface::fit(c.points, o, Vec3::Zero(), &rep);
    EXPECT_NEAR(s.base().radius, r, 0.01 * r) << hint;
    EXPECT_GT(std::fabs(s.base().normal.dot(placement().linear() * Vec3::UnitX())), std::cos(0.5 * M_PI / 180)) << hint;
    double rms = 0.0, max = 0.0;
    truthResiduals(s, c.truth, &rms, &max);
    EXPECT_LT(rms, 0.15e-3) << hint;
    double normal_err = 0.0, k_err = 0.0, k2 = 0.0;
    for (std::size_t i = 0; i < c.truth.size(); i += 40) {
      const SurfacePoint sp = s.closest(c.truth[i]);
      if (!sp.supported) continue;
      const Eigen::Vector3d local = placement().inverse() * c.truth[i];
      const Vec3 n_true = placement().linear() * Vec3(0.0, local.y(), local.z()).normalized();
      normal_err = std::max(normal_err, deg(angle(sp.normal, n_true)));
      k_err = std::max(k_err, std::fabs(sp.k1 * r - 1.0));
      k2 = std::max(k2, std::fabs(sp.k2));
      // The direction of the largest curvature runs round the pipe: across the axis.
      EXPECT_LT(std::fabs(sp.dir1.dot(s.base().normal)), 0.05);
    }
    std::printf(
        "[ figures  ] pipe (hint %d): radius %.2f mm (true %.1f), fit rms %.3f mm, against the truth rms %.3f"
        " mm, normal error max %.3f deg, curvature error max %.2f %%, |k2| max %.3f 1/m\n",
        hint, s.base().radius * 1e3, r * 1e3, rep.rms * 1e3, rms * 1e3, normal_err, 100.0 * k_err, k2);
    EXPECT_LT(normal_err, 1.0);
    EXPECT_LT(k_err, 0.05);  // goal: pipe curvature within 5 % of 1 / r
    EXPECT_LT(k2, 0.1 / r);
  }
}

TEST(Surface, SaddleCurvatures) {
  const double R = 0.5;  // z = (x^2 - y^2) / (2 R): principal curvatures +-1/R at the origin
  const TestCloud c =
      heightField([&](double x, double y) { return (x * x - y * y) / (2.0 * R); }, 0.1, 0.1, 8000, 0.05e-3, 3);
  FitReport rep;  // the default smoothing (third differences) leaves constant curvature alone
  const BSplineSurface s = BSplineSurface::fit(c.points, SurfaceFitOptions{}, placement() * Vec3(0, 0, 1), &rep);
  const SurfacePoint sp = s.closest(placement() * Vec3::Zero());
  std::printf("[ figures  ] saddle: k1 %.3f, k2 %.3f 1/m (true +-%.3f), fit rms %.3f mm\n", sp.k1, sp.k2, 1.0 / R,
              rep.rms * 1e3);
  EXPECT_NEAR(std::fabs(sp.k1), 1.0 / R, 0.05 / R);
  EXPECT_NEAR(std::fabs(sp.k2), 1.0 / R, 0.05 / R);
  EXPECT_LT(sp.k1 * sp.k2, 0.0);  // a saddle: curvatures of opposite sign
}

TEST(Surface, WeldCapAndStrayPoints) {
  // A 3 mm high, 16 mm wide cap along y on a plate, and 1 % of stray returns 20 mm off.
  const auto cap = [](double x, double) { return 0.003 * std::exp(-std::pow(x / 0.006, 2)); };
  TestCloud c = heightField(cap, 0.1, 0.08, 10000, 0.1e-3, 4);
  std::mt19937 rng(5);
  for (int k = 0; k < 100; ++k)
    c.points[static_cast<std::size_t>(rng() % c.points.size())] += placement().linear() * Vec3(0, 0, 0.02);
  SurfaceFitOptions o;  // a fine model of the cap: 4 mm knots, light smoothing
  o.knot_spacing = 0.004;
  o.smoothing = 1e-2;
  FitReport rep;
  const BSplineSurface s = BSplineSurface::fit(c.points, o, placement() * Vec3(0, 0, 1), &rep);
  double rms = 0.0, max = 0.0;
  truthResiduals(s, c.truth, &rms, &max);
  std::printf("[ figures  ] weld cap: %zu of %zu points kept, against the truth rms %.3f mm max %.3f mm\n", rep.points,
              c.points.size(), rms * 1e3, max * 1e3);
  EXPECT_LE(rep.points, c.points.size() - 90);  // the stray returns are left out
  EXPECT_LT(rms, 0.1e-3);
  EXPECT_LT(max, 1e-3);
}

namespace {

// A circular-arc weld cap along y (chord 14 mm, 2.5 mm high, toes at x = +-7 mm meeting the face at 39 deg, as on
// plate_behind_wall), sampled on a 3.5 mm grid (the merged cloud's voxels) turned 0.6 rad about z, with noise.
double arcCap(double x) {
  const double w = 0.014, h = 0.0025, r = (0.25 * w * w + h * h) / (2.0 * h);
  return std::fabs(x) < 0.5 * w ? std::sqrt(r * r - x * x) - (r - h) : 0.0;
}

TestCloud voxelGrid(const std::function<double(double, double)>& f, double a, double b, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  const Eigen::Isometry3d t = placement();
  const Eigen::Rotation2Dd turn(0.6);
  TestCloud c;
  for (double i = -0.3; i <= 0.3; i += 0.0035)
    for (double j = -0.3; j <= 0.3; j += 0.0035) {
      const Eigen::Vector2d xy = turn * Eigen::Vector2d(i, j);
      if (std::fabs(xy.x()) > a || std::fabs(xy.y()) > b) continue;
      const Vec3 p(xy.x(), xy.y(), f(xy.x(), xy.y()));
      c.truth.push_back(t * p);
      c.points.push_back(t * (p + Vec3(0, 0, noise(rng))));
    }
  return c;
}

// The shipped surface options at make bench-vision's plate knots (5 mm, up to 200 controls a side).
SurfaceFitOptions plateBenchOptions() {
  SurfaceFitOptions o = loadVisionOptions(SNAKE_VISION_CONFIG).surface;
  o.knot_spacing = 0.005;
  o.max_control_points = 200;
  return o;
}

// Largest angle (deg) between the fitted and the true normal of the base metal (|x| beyond the toes + 2 mm).
double baseMetalNormalError(const BSplineSurface& s, const TestCloud& c) {
  const Vec3 n_true = placement().linear() * Vec3::UnitZ();
  double worst = 0.0;
  for (const Vec3& p : c.truth) {
    const Vec3 l = placement().inverse() * p;
    if (std::fabs(l.x()) < 0.007 + 0.002 || std::fabs(l.x()) > 0.08 || std::fabs(l.y()) > 0.1) continue;
    worst = std::max(worst, deg(angle(s.closest(p).normal, n_true)));
  }
  return worst;
}

}  // namespace

TEST(Surface, WeldCapToesAreCreases) {
  // 5 mm knots (make bench-vision's plate) and 0.1 mm noise: the base metal beside the cap within 1 deg, which the
  // smoothing spread the 39 deg toe kink over before (3-8 deg within a knot of the toes).
  const TestCloud c = voxelGrid([](double x, double) { return arcCap(x); }, 0.1, 0.15, 0.1e-3, 8);
  const SurfaceFitOptions o = plateBenchOptions();
  FitReport rep;
  const BSplineSurface s = BSplineSurface::fit(c.points, o, placement() * Vec3(0, 0, 1), &rep);
  ASSERT_EQ(rep.creases_u.size(), 2u);
  EXPECT_TRUE(rep.creases_v.empty());
  // The toes' lines: across the cap they lie 14 mm apart; each on the true toe within 0.5 mm.
  EXPECT_NEAR(rep.creases_u[1] - rep.creases_u[0], 0.014, 0.001);
  for (const double toe : rep.creases_u) {
    const Vec3 on = placement().inverse() * s.at(toe, 0.5 * (s.vMin() + s.vMax())).point;
    EXPECT_NEAR(std::fabs(on.x()), 0.007, 0.5e-3) << toe;
  }
  double rms = 0.0, max = 0.0;
  truthResiduals(s, c.truth, &rms, &max);
  const double err = baseMetalNormalError(s, c);
  SurfaceFitOptions none = o;
  none.crease_angle_deg = 0.0;
  const BSplineSurface smooth = BSplineSurface::fit(c.points, none, placement() * Vec3(0, 0, 1));
  double rms_none = 0.0, max_none = 0.0;
  truthResiduals(smooth, c.truth, &rms_none, &max_none);
  const double err_none = baseMetalNormalError(smooth, c);
  std::printf(
      "[ figures  ] weld cap toes: creases at u %.2f, %.2f mm; base-metal normals max %.2f deg (without creases "
      "%.2f deg), against the truth rms %.3f mm max %.3f mm (without %.3f / %.3f mm)\n",
      rep.creases_u[0] * 1e3, rep.creases_u[1] * 1e3, err, err_none, rms * 1e3, max * 1e3, rms_none * 1e3,
      max_none * 1e3);
  EXPECT_LT(err, 1.0);
  EXPECT_LT(rms, 0.1e-3);
  EXPECT_GT(err_none, 2.0);  // the kink spread into the base metal
}

TEST(Surface, WeldCapToesWhereOneFlankIsSeenLessAlongTheBead) {
  // The cap of WeldCapToesAreCreases with one flank's points thinned out more and more along the bead (to 40 % at
  // one end, as a view that sees that flank ever more obliquely): the band's middle then leans off the weld, and a
  // crease line along that lean puts a toe's end 0.5 mm onto the flank, bending the base metal beside it. The toe
  // lines are fitted to the cap's profile instead: each within 0.2 mm of the true toe at both ends.
  TestCloud c = voxelGrid([](double x, double) { return arcCap(x); }, 0.1, 0.15, 0.1e-3, 8);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  TestCloud thinned;
  for (std::size_t k = 0; k < c.truth.size(); ++k) {
    const Vec3 l = placement().inverse() * c.truth[k];
    const double keep = 1.0 - 0.6 * (l.y() + 0.15) / 0.3;  // 1 at y = -0.15 m, 0.4 at y = +0.15 m
    if (l.x() > 0.0 && l.x() < 0.007 && uniform(rng) > keep) continue;
    thinned.truth.push_back(c.truth[k]);
    thinned.points.push_back(c.points[k]);
  }
  const SurfaceFitOptions o = plateBenchOptions();
  FitReport rep;
  const BSplineSurface s = BSplineSurface::fit(thinned.points, o, placement() * Vec3(0, 0, 1), &rep);
  ASSERT_EQ(rep.creases_u.size(), 2u);
  double worst = 0.0;
  for (const double toe : rep.creases_u)
    for (const double y : {-0.12, 0.12}) {
      // The crease line's point at y along the cap (specimen frame), against the toe on its side.
      const double v_at = s.base().coordinates(placement() * Vec3(0.0, y, 0.0)).y();
      const Vec3 l = placement().inverse() * s.base().point(toe, v_at, 0.0);
      worst = std::max(worst, std::fabs(std::fabs(l.x()) - 0.007));
    }
  const double err = baseMetalNormalError(s, thinned);
  std::printf(
      "[ figures  ] one flank thinned along the bead: toe lines within %.3f mm of the true toes at the bead's "
      "ends, base-metal normals max %.2f deg\n",
      worst * 1e3, err);
  EXPECT_LT(worst, 0.2e-3);
  EXPECT_LT(err, 1.0);
}

TEST(Surface, SpecimenFrameInTheSceneFilesConvention) {
  // Plate: the region centred on the weld cap's crest; the frame's origin on the base metal's face below it (the
  // scene files' specimen origin), z into the plate, x along the weld.
  {
    const TestCloud c = voxelGrid([](double x, double) { return arcCap(x); }, 0.1, 0.15, 0.1e-3, 8);
    PartSurface part;
    part.points = c.points;
    const SurfaceFitOptions o = plateBenchOptions();
    part.surface = BSplineSurface::fit(c.points, o, placement() * Vec3(0, 0, 1), &part.fit);
    ScanRegion region;
    region.centre = placement() * Vec3(0.0, 0.01, 0.0025);
    region.line_direction = placement().linear() * Vec3(0.1, 1.0, 0.02);  // roughly along the weld
    const Eigen::Isometry3d f = specimenFrame(part, region, Vec3::UnitZ());
    const Vec3 at = placement().inverse() * f.translation();
    EXPECT_NEAR(at.z(), 0.0, 0.1e-3) << "the origin on the face, not on the crest";
    EXPECT_NEAR(at.x(), 0.0, 0.5e-3);
    EXPECT_NEAR(at.y(), 0.01, 0.5e-3);
    EXPECT_LT(deg(angle(f.linear().col(2), -(placement().linear() * Vec3::UnitZ()))), 0.5);
    const Vec3 along = region.line_direction.normalized();
    EXPECT_GT(f.linear().col(0).dot(along), 0.99);
    EXPECT_NEAR(f.linear().col(0).dot(f.linear().col(2)), 0.0, 1e-12);
    region.line_direction = placement().linear() * Vec3::UnitZ();
    EXPECT_THROW(specimenFrame(part, region, Vec3::UnitZ()), std::invalid_argument);
  }
  // Pipe (axis along the placement's x): the origin on the fitted axis at the region's place along it, z the inward
  // normal there, x along the axis, turned so that y points up (the placement's y here).
  {
    const double r = 0.084;
    std::mt19937 rng(4);
    std::normal_distribution<double> noise(0.0, 0.1e-3);
    std::uniform_real_distribution<double> ut(-0.9, 0.9), ux(-0.12, 0.12);
    PartSurface part;
    for (int k = 0; k < 8000; ++k) {
      const double a = ut(rng), x = ux(rng);
      part.points.push_back(placement() * (Vec3(x, 0, 0) + (r + noise(rng)) * Vec3(0.0, std::sin(a), std::cos(a))));
    }
    SurfaceFitOptions o = loadVisionOptions(SNAKE_VISION_CONFIG).surface;
    o.base = BaseShape::kCylinder;
    part.surface = BSplineSurface::fit(part.points, o, Vec3::Zero(), &part.fit);
    ScanRegion region;
    region.centre = placement() * Vec3(0.02, 0.0, r);
    region.line_direction = placement().linear() * Vec3::UnitY();  // along a girth weld
    const Vec3 up = placement().linear() * Vec3::UnitY();
    const Eigen::Isometry3d f = specimenFrame(part, region, up);
    const Vec3 at = placement().inverse() * f.translation();
    EXPECT_NEAR(at.x(), 0.02, 0.5e-3);
    EXPECT_NEAR(std::hypot(at.y(), at.z()), 0.0, 0.5e-3) << "the origin on the axis";
    EXPECT_LT(deg(angle(f.linear().col(2), -(placement().linear() * Vec3::UnitZ()))), 0.5);
    EXPECT_LT(deg(angle(f.linear().col(0), -(placement().linear() * Vec3::UnitX()))), 0.5);
    EXPECT_GT(f.linear().col(1).dot(up), 0.99);
  }
}

TEST(Surface, GirthWeldToesOnAPipe) {
  // A circular-arc girth cap (chord 16 mm, 3 mm high) round a pipe of 84 mm radius, 10 mm knots: creases at
  // constant v (along the axis), base-metal normals within 1 deg, the curvature 1 / r beside it.
  const double r = 0.084, w = 0.016, hcap = 0.003, rc = (0.25 * w * w + hcap * hcap) / (2.0 * hcap);
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.1e-3);
  std::uniform_real_distribution<double> ut(-0.9, 0.9), ux(-0.12, 0.12);
  const Eigen::Isometry3d t = placement();
  TestCloud c;
  for (int k = 0; k < 12000; ++k) {
    const double a = ut(rng), x = ux(rng);
    const double bump = std::fabs(x) < 0.5 * w ? std::sqrt(rc * rc - x * x) - (rc - hcap) : 0.0;
    const Vec3 radial(0.0, std::sin(a), std::cos(a));
    c.truth.push_back(t * (Vec3(x, 0, 0) + (r + bump) * radial));
    c.points.push_back(t * (Vec3(x, 0, 0) + (r + bump + noise(rng)) * radial));
  }
  SurfaceFitOptions o = loadVisionOptions(SNAKE_VISION_CONFIG).surface;
  o.base = BaseShape::kCylinder;
  o.knot_spacing = 0.010;
  FitReport rep;
  const BSplineSurface s = BSplineSurface::fit(c.points, o, Vec3::Zero(), &rep);
  ASSERT_EQ(rep.creases_v.size(), 2u);
  EXPECT_TRUE(rep.creases_u.empty());
  double worst = 0.0, k_err = 0.0;
  for (std::size_t i = 0; i < c.truth.size(); i += 5) {
    const Vec3 l = t.inverse() * c.truth[i];
    if (std::fabs(l.x()) < 0.5 * w + 0.002 || std::fabs(l.x()) > 0.1 || std::fabs(std::atan2(l.y(), l.z())) > 0.8)
      continue;
    const SurfacePoint sp = s.closest(c.truth[i]);
    worst = std::max(worst, deg(angle(sp.normal, t.linear() * Vec3(0.0, l.y(), l.z()).normalized())));
    if (std::fabs(l.x()) > 0.03) k_err = std::max(k_err, std::fabs(sp.k1 * r - 1.0));
  }
  std::printf(
      "[ figures  ] girth weld: creases at v %.2f, %.2f mm, base-metal normals max %.2f deg, curvature "
      "error max %.2f %%\n",
      rep.creases_v[0] * 1e3, rep.creases_v[1] * 1e3, worst, 100.0 * k_err);
  EXPECT_LT(worst, 1.0);
  EXPECT_LT(k_err, 0.05);
}

TEST(Surface, FlatTopGirthCapToesWhereTheDataReachTheBase) {
  // pipe_girth_weld's cap: a band of the pipe 3 mm proud over 16 mm along the axis, with steep sides (not a round
  // cap), sampled as the merged cloud is: the centroids of 3.5 mm voxels (those on the sides hold points of the
  // top and of the base). An arc through the cap's points meets the base 2-3 mm beyond the sides (toes at +-10.3 mm
  // in vision_capture_pipe.test's capture); its creases there bent the base metal between the side and the crease
  // (33 deg probe normals 2 mm beside the cap). The toes are where the data reach the base: beyond the sides by
  // less than 1.5 mm (the voxels smear a side over 1.75 mm either way), and the base metal from 1.5 mm beside them
  // within 1 deg (20 mm knots, as test/config/vision_pipe.yaml).
  const double r = 0.084, w = 0.016, hcap = 0.003, voxel = 0.0035;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.1e-3);
  std::uniform_real_distribution<double> ut(-0.9, 0.9), ux(-0.12, 0.12);
  const Eigen::Isometry3d t = placement();
  std::map<std::array<long, 3>, std::pair<Vec3, int>> voxels;
  for (int k = 0; k < 120000; ++k) {
    const double a = ut(rng), x = ux(rng);
    const double bump = std::fabs(x) < 0.5 * w ? hcap : 0.0;
    const Vec3 p = t * (Vec3(x, 0, 0) + (r + bump + noise(rng)) * Vec3(0.0, std::sin(a), std::cos(a)));
    const std::array<long, 3> index = {std::lround(std::floor(p.x() / voxel)), std::lround(std::floor(p.y() / voxel)),
                                       std::lround(std::floor(p.z() / voxel))};
    auto& cell = voxels.try_emplace(index, Vec3::Zero(), 0).first->second;  // (Eigen does not zero a Vec3)
    cell.first += p;
    ++cell.second;
  }
  std::vector<Vec3> points;
  for (const auto& [index, cell] : voxels) points.push_back(cell.first / cell.second);
  SurfaceFitOptions o = loadVisionOptions(SNAKE_VISION_CONFIG).surface;
  o.base = BaseShape::kCylinder;
  o.knot_spacing = 0.02;
  FitReport rep;
  const BSplineSurface s = BSplineSurface::fit(points, o, Vec3::Zero(), &rep);
  ASSERT_EQ(rep.creases_v.size(), 2u);
  EXPECT_TRUE(rep.creases_u.empty());
  for (const double toe : rep.creases_v) {
    const Vec3 on = t.inverse() * s.at(0.5 * (s.uMin() + s.uMax()), toe).point;
    EXPECT_GT(std::fabs(on.x()), 0.5 * w) << "toe at v " << toe;
    EXPECT_LT(std::fabs(on.x()), 0.5 * w + 1.5e-3) << "toe at v " << toe;
  }
  double worst = 0.0;
  for (double x = 0.5 * w + 0.0015; x < 0.1; x += 0.001)
    for (const double side : {-1.0, 1.0})
      for (double a = -0.7; a <= 0.7; a += 0.05) {
        const Vec3 radial(0.0, std::sin(a), std::cos(a));
        const SurfacePoint sp = s.closest(t * (Vec3(side * x, 0, 0) + r * radial));
        worst = std::max(worst, deg(angle(sp.normal, t.linear() * radial)));
      }
  std::printf(
      "[ figures  ] flat-topped girth cap: %zu voxels, creases at v %.2f, %.2f mm, base-metal normals max "
      "%.2f deg\n",
      points.size(), rep.creases_v[0] * 1e3, rep.creases_v[1] * 1e3, worst);
  EXPECT_LT(worst, 1.0);
}

TEST(Surface, SupportMaskAndMesh) {
  // A plate with a 60 mm hole in its data (the camera did not see it): not supported there.
  TestCloud c = heightField([](double, double) { return 0.0; }, 0.1, 0.1, 6000, 0.1e-3, 6);
  std::vector<Vec3> kept;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const Vec3 l = placement().inverse() * c.truth[i];
    if (std::hypot(l.x(), l.y()) > 0.03) kept.push_back(c.points[i]);
  }
  const BSplineSurface s = BSplineSurface::fit(kept, SurfaceFitOptions{}, placement() * Vec3(0, 0, 1));
  const Vec3 centre = s.base().coordinates(placement() * Vec3::Zero());
  EXPECT_FALSE(s.supported(centre.x(), centre.y()));
  EXPECT_FALSE(s.at(centre.x(), centre.y()).supported);
  const Vec3 edge = s.base().coordinates(placement() * Vec3(0.08, 0.0, 0.0));
  EXPECT_TRUE(s.supported(edge.x(), edge.y()));
  EXPECT_FALSE(s.supported(s.uMax() + 0.01, s.vMin()));
  const SurfaceMesh m = s.mesh(0.005);
  ASSERT_GT(m.triangles.size(), 100u);
  for (const auto& t : m.triangles) {
    const Vec3 n = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    ASSERT_GT(n.dot(m.normals[t[0]]), 0.0);  // counter-clockwise seen from outside
    const Vec3 mid = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
    const Vec3 l = placement().inverse() * mid;
    ASSERT_GT(std::hypot(l.x(), l.y()), 0.03 - 0.015 - 0.005);  // none across the hole: a cell diagonal, a step
  }
}

TEST(Surface, BadInputIsNamed) {
  const TestCloud c = heightField([](double, double) { return 0.0; }, 0.1, 0.1, 100, 0.1e-3, 7);
  std::vector<Vec3> few(c.points.begin(), c.points.begin() + 10);
  EXPECT_THROW(BSplineSurface::fit(few, SurfaceFitOptions{}, Vec3::Zero()), SurfaceError);
  std::vector<Vec3> nan = c.points;
  nan[5].y() = std::nan("");
  try {
    BSplineSurface::fit(nan, SurfaceFitOptions{}, Vec3::Zero());
    ADD_FAILURE() << "a NaN point was taken";
  } catch (const SurfaceError& e) {
    EXPECT_NE(std::string(e.what()).find("point 5 is not finite"), std::string::npos) << e.what();
  }
  std::vector<Vec3> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.01 * i, 0.0, 0.0);
  EXPECT_THROW(BSplineSurface::fit(line, SurfaceFitOptions{}, Vec3::UnitZ()), SurfaceError);
  SurfaceFitOptions o;
  o.base = BaseShape::kCylinder;
  try {
    BSplineSurface::fit(c.points, o, Vec3::Zero());  // a flat cloud has no cylinder
    ADD_FAILURE() << "a cylinder was fitted to a plane";
  } catch (const SurfaceError& e) {
    std::printf("flat cloud as a cylinder: %s\n", e.what());
  }
  o = SurfaceFitOptions{};
  o.knot_spacing = 0.0;
  EXPECT_THROW(o.validate(), snake_common::OptionsError);
}

TEST(VisionOptions, ShippedFileLoadsAndUnknownKeysAreRefused) {
  const VisionOptions o = loadVisionOptions(SNAKE_VISION_CONFIG);
  EXPECT_EQ(o.surface.base, BaseShape::kPlane);
  EXPECT_DOUBLE_EQ(o.scan_plan.coverage_width, 0.0384);
  EXPECT_DOUBLE_EQ(o.scan_plan.overlap, 0.10);
  const std::string bad = testing::TempDir() + "vision_bad.yaml";
  std::ofstream(bad) << "surface: {base: cylinder, knot_spacin: 0.01}\n";
  try {
    loadVisionOptions(bad);
    ADD_FAILURE() << "a misspelt key was taken";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("surface.knot_spacin"), std::string::npos) << e.what();
  }
  std::ofstream(bad) << "scan_plan: {overlap: 0.05}\n";
  try {
    loadVisionOptions(bad);
    ADD_FAILURE() << "an overlap below 10 % was taken";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("scan_plan.overlap"), std::string::npos) << e.what();
  }
  std::remove(bad.c_str());
}
