// Registration of synthetic views with known camera poses: a plate with a hill and a step, seen by four views whose
// FK poses are 20 mm / 2 deg off (a common part and a per-view part, like the arm's open-loop error); every view
// comes back within 0.5 mm / 0.1 deg of its true pose (relative to the reference view) with GICP (point-to-point and
// PCL's point-to-plane are measured and printed: they stop short on this part, 0.5 deg off); a
// blinded view and one shifted 60 mm are left out with the reason; frame averaging. A plate with a weld along it,
// whose views' FK poses slide along the weld: only the joint stage's outline pairs bring them back.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "snake_vision/registration.h"
#include "test_geometry.h"

namespace snake_vision {
namespace {

using test::deg;

// Height of the synthetic part at (x, y): a plate at z = 0, a hill and a 30 mm step.
double height(double x, double y) {
  return 0.03 * std::exp(-(std::pow(x - 0.05, 2) + std::pow(y + 0.03, 2)) / (2 * 0.04 * 0.04)) +
         (x > 0.12 ? 0.03 : 0.0) + 0.01 * std::sin(8 * y);
}

using test::pose;

// A view from above the part at world_T_cam: points of the part within 0.18 m of the camera's footprint, with
// noise, in the camera frame.
Cloud::Ptr view(const Eigen::Isometry3d& world_T_cam, std::mt19937* rng, double sigma = 0.0003) {
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  std::normal_distribution<double> n(0.0, sigma);
  Cloud::Ptr c(new Cloud);
  const Eigen::Vector3d foot = world_T_cam.translation();
  const Eigen::Isometry3d inv = world_T_cam.inverse();
  while (c->size() < 15000) {
    const double x = u(*rng), y = u(*rng);
    if (std::hypot(x - foot.x(), y - foot.y()) > 0.18) continue;
    const Eigen::Vector3d p = inv * Eigen::Vector3d(x, y, height(x, y) + n(*rng));
    c->push_back(PointT(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  return c;
}

struct Scenario {
  std::vector<CapturedView> views;
  std::vector<Eigen::Isometry3d> truth;
};

Scenario scenario(std::uint32_t seed) {
  std::mt19937 rng(seed);
  Scenario s;
  // Cameras 0.4 m above the part looking down (optical z down the world's -z), spread and tilted.
  const Eigen::Isometry3d down = pose(0, 0, 0, M_PI, 0, 0);
  const double xs[4] = {0.0, 0.07, -0.06, 0.03}, ys[4] = {0.0, 0.05, 0.04, -0.07};
  const Eigen::Isometry3d common = pose(0.012, -0.010, 0.008, 0.01, -0.015, 0.02);  // systematic error
  for (int i = 0; i < 4; ++i) {
    const Eigen::Isometry3d truth = pose(xs[i], ys[i], 0.40, 0.1 * i, -0.08 * i, 0.2 * i) * down;
    const Eigen::Isometry3d own = pose(0.004 * (i % 2 ? 1 : -1), 0.003 * i, -0.002 * i, 0.004 * i, -0.003, 0.005);
    CapturedView v;
    v.id = "view_" + std::to_string(i);
    v.cloud = view(truth, &rng);
    v.fk_pose = common * own * truth;
    s.views.push_back(v);
    s.truth.push_back(truth);
  }
  return s;
}

// Worst error of the registered poses against the truth, with the gauge of the reference view removed.
std::pair<double, double> worstError(const RegistrationResult& r, const std::vector<Eigen::Isometry3d>& truth) {
  const Eigen::Isometry3d gauge =
      truth[static_cast<std::size_t>(r.reference)] * r.views[static_cast<std::size_t>(r.reference)].pose.inverse();
  double t = 0.0, a = 0.0;
  for (std::size_t i = 0; i < truth.size() && i < r.views.size(); ++i) {
    if (!r.views[i].used) continue;
    const auto d = poseDifference(gauge * r.views[i].pose, truth[i]);
    t = std::max(t, d.first);
    a = std::max(a, d.second);
  }
  return {t, a};
}

TEST(Registration, GeneralizedIcpRecoversTheKnownPoses) {
  const Scenario s = scenario(3);
  // Before: the per-view part of the error, relative to the reference.
  RegistrationResult before;
  before.reference = 0;
  for (const auto& v : s.views) {
    ViewRegistration vr;
    vr.used = true;
    vr.pose = v.fk_pose;
    before.views.push_back(vr);
  }
  const auto e0 = worstError(before, s.truth);
  std::printf("[ figures  ] before registration: %.2f mm / %.3f deg (relative to the reference view)\n", e0.first * 1e3,
              deg(e0.second));
  EXPECT_GT(e0.first, 0.005);
  for (IcpMethod m : {IcpMethod::kPointToPoint, IcpMethod::kPointToPlane, IcpMethod::kGeneralized}) {
    RegistrationOptions o;
    o.method = m;
    o.min_overlap = 0.5;  // these views share 80 % of their points
    const RegistrationResult r = registerViews(s.views, o);
    for (std::size_t i = 0; i < r.views.size(); ++i) {
      const Eigen::Isometry3d g = s.truth[0] * r.views[0].pose.inverse();
      const auto d = poseDifference(g * r.views[i].pose, s.truth[i]);
      std::printf("  %s view %zu used %d err %.3f mm %.4f deg corr %.1f mm fit %.3f mm ov %.2f pts %zu %s\n",
                  toString(m).c_str(), i, r.views[i].used, d.first * 1e3, deg(d.second),
                  r.views[i].correction_translation * 1e3, r.views[i].fitness_rms * 1e3, r.views[i].overlap,
                  r.views[i].points_used, r.views[i].reason.c_str());
    }
    EXPECT_EQ(r.reference, 0);
    const auto e = worstError(r, s.truth);
    std::printf(
        "[ figures  ] %s: %d of 4 views kept, worst kept view %.3f mm / %.4f deg, fitness %.3f mm, %.3f s, merged %zu "
        "points\n",
        toString(m).c_str(), r.views_used, e.first * 1e3, deg(e.second), r.fitness_rms * 1e3,
        r.filter_s + r.register_s + r.merge_s, r.merged->size());
    if (m != IcpMethod::kGeneralized) continue;  // the others are measured only (see docs/algorithms.md)
    EXPECT_EQ(r.views_used, 4) << r.views[1].reason << r.views[2].reason << r.views[3].reason;
    EXPECT_LT(e.first, 0.0005);
    EXPECT_LT(deg(e.second), 0.1);
    EXPECT_GT(r.merged->size(), 1000u);
  }
}

TEST(Registration, BadViewsAreLeftOutWithTheReason) {
  Scenario s = scenario(5);
  // Blinded: nothing but NaN.
  CapturedView blind = s.views[1];
  blind.id = "blinded";
  blind.cloud.reset(new Cloud(640, 1, PointT(NAN, NAN, NAN)));
  // Shifted 60 mm: its FK pose is 60 mm off along x (more than the 50 mm limit).
  CapturedView shifted = s.views[2];
  shifted.id = "shifted";
  shifted.fk_pose = pose(0.060, 0, 0, 0, 0, 0) * s.truth[2];
  s.views.push_back(blind);
  s.views.push_back(shifted);
  s.truth.push_back(s.truth[1]);
  s.truth.push_back(s.truth[2]);
  RegistrationOptions o;
  o.min_overlap = 0.5;  // these views share 80 % of their points
  const RegistrationResult r = registerViews(s.views, o);
  EXPECT_EQ(r.views_used, 4);
  EXPECT_FALSE(r.views[4].used);
  EXPECT_NE(r.views[4].reason.find("blinded"), std::string::npos) << r.views[4].reason;
  EXPECT_FALSE(r.views[5].used);
  EXPECT_FALSE(r.views[5].reason.empty());
  std::printf("[ figures  ] %s: %s\n[ figures  ] %s: %s\n", r.views[4].id.c_str(), r.views[4].reason.c_str(),
              r.views[5].id.c_str(), r.views[5].reason.c_str());
  const auto e = worstError(r, s.truth);
  EXPECT_LT(e.first, 0.0005);
  EXPECT_LT(deg(e.second), 0.1);
}

// An organised view (pinhole, 400 x 300, 70 x 55 deg) of a 300 x 200 mm plate at z = 0 with a weld cap along x
// (2.5 mm high, 14 mm wide), nothing around it: along x only the plate's outline fixes a view.
Cloud::Ptr plateView(const Eigen::Isometry3d& world_T_cam, std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 0.0002);
  const int w = 400, h = 300;
  const double fx = (w / 2) / std::tan(35.0 * M_PI / 180), fy = (h / 2) / std::tan(27.5 * M_PI / 180);
  Cloud::Ptr c(new Cloud(w, h, PointT(NAN, NAN, NAN)));
  for (int r = 0; r < h; ++r)
    for (int col = 0; col < w; ++col) {
      const Eigen::Vector3d ray =
          world_T_cam.linear() * Eigen::Vector3d((col - w / 2 + 0.5) / fx, (r - h / 2 + 0.5) / fy, 1.0);
      const Eigen::Vector3d o = world_T_cam.translation();
      if (!(ray.z() < 0)) continue;
      double t = -o.z() / ray.z();  // the plate's face
      Eigen::Vector3d p = o + t * ray;
      if (std::fabs(p.x()) > 0.15 || std::fabs(p.y()) > 0.10) continue;
      if (std::fabs(p.y()) < 0.007) {  // the cap: a raised strip (enough for the test's geometry)
        t = (0.0025 - o.z()) / ray.z();
        p = o + t * ray;
      }
      const Eigen::Vector3d q = world_T_cam.inverse() * p;
      const Eigen::Vector3d qn = q * (1.0 + n(*rng) / q.norm());
      (*c)(static_cast<std::uint32_t>(col), static_cast<std::uint32_t>(r)) =
          PointT(static_cast<float>(qn.x()), static_cast<float>(qn.y()), static_cast<float>(qn.z()));
    }
  c->is_dense = false;
  return c;
}

TEST(Registration, JointStageWithOutlinesFixesTheSlideAlongAWeld) {
  std::mt19937 rng(11);
  const Eigen::Isometry3d down = pose(0, 0, 0, M_PI, 0, 0);
  Scenario s;
  const double xs[4] = {0.0, 0.06, -0.05, 0.02}, ys[4] = {0.0, 0.02, -0.03, 0.04};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Isometry3d truth = pose(xs[i], ys[i], 0.35, 0.02 * i, -0.015 * i, 0.01 * i) * down;
    CapturedView v;
    v.id = "view_" + std::to_string(i);
    v.cloud = plateView(truth, &rng);
    // FK error: a slide along the weld (x) of up to 3 mm (the bench's per-view arm error; the joint stage's pairs
    // reach 4 mm) and a small turn about the plate's normal.
    const double slide[4] = {0.0, 0.0025, -0.002, 0.003};
    v.fk_pose = pose(slide[i], 0.001 * i, 0.0, 0.0, 0.0, 0.002 * i) * truth;
    s.views.push_back(v);
    s.truth.push_back(truth);
  }
  RegistrationOptions o;
  const RegistrationResult r = registerViews(s.views, o);
  RegistrationOptions no_outline = o;
  no_outline.edge_weight = 0.0;
  const RegistrationResult r0 = registerViews(s.views, no_outline);
  ASSERT_EQ(r.views_used, 4);
  const auto e = worstError(r, s.truth), e0 = worstError(r0, s.truth);
  std::printf(
      "[ figures  ] plate with a weld, slide along it: with outlines %.3f mm / %.4f deg (%d steps), without %.3f mm / "
      "%.4f deg\n",
      e.first * 1e3, deg(e.second), r.joint_steps, e0.first * 1e3, deg(e0.second));
  EXPECT_GT(r.joint_steps, 0);
  EXPECT_LT(e.first, 0.0005);
  EXPECT_LT(deg(e.second), 0.1);
  EXPECT_GT(e0.first, 0.001);  // without the outline nothing fixes the slide: it stays near the FK value
}

TEST(Registration, NoUsableViewIsReportedNotThrown) {
  CapturedView v;
  v.id = "empty";
  v.cloud.reset(new Cloud);
  const RegistrationResult r = registerViews({v}, RegistrationOptions());
  EXPECT_EQ(r.views_used, 0);
  EXPECT_EQ(r.reference, -1);
  EXPECT_FALSE(r.views[0].reason.empty());
  EXPECT_TRUE(r.merged->empty());
}

TEST(Registration, OptionsAreValidated) {
  RegistrationOptions o;
  o.max_iterations = 0;
  EXPECT_THROW(registerViews({}, o), snake_common::OptionsError);
  const auto r = snake_common::OptionsReader::fromString("{method: icp_magic}", "test");
  EXPECT_THROW(loadRegistrationOptions(r), snake_common::OptionsError);
}

TEST(Registration, FramesAreAveragedWherePresentInHalf) {
  Cloud::Ptr a(new Cloud(2, 1)), b(new Cloud(2, 1)), c(new Cloud(2, 1));
  (*a)[0] = PointT(1, 1, 1);
  (*b)[0] = PointT(3, 3, 3);
  (*c)[0] = PointT(NAN, NAN, NAN);
  (*a)[1] = PointT(1, 1, 1);
  (*b)[1] = PointT(NAN, NAN, NAN);
  (*c)[1] = PointT(NAN, NAN, NAN);
  const Cloud::Ptr m = averageFrames({a, b, c});
  EXPECT_FLOAT_EQ((*m)[0].x, 2.0f);
  EXPECT_FALSE(std::isfinite((*m)[1].x));
  EXPECT_THROW(averageFrames({}), std::invalid_argument);
}

}  // namespace
}  // namespace snake_vision
