// Pose tracking against a synthetic part model: a live view whose true camera pose is known, predicted 20 mm / 2 deg
// off (the arm's open-loop error), is tracked to 0.2 mm / 0.05 deg; each gate fires with its reason: too few points
// (dropout, everything nearer than the minimum range), jump, poor overlap (model without the area), poor fit
// (noise), off region (the view beside the region of interest), degenerate (one plane); options from YAML.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <random>

#include "snake_vision/pose_tracker.h"
#include "test_geometry.h"

namespace snake_vision {
namespace {

using test::deg;

// A part with relief in every direction (a near-flat part leaves GICP a weak turn about its normal): bumps, a weld
// cap along one diagonal and one across it.
double height(double x, double y) {
  return 0.02 * std::exp(-(std::pow(x - 0.04, 2) + std::pow(y + 0.03, 2)) / (2 * 0.02 * 0.02)) +
         0.015 * std::exp(-(std::pow(x + 0.05, 2) + std::pow(y - 0.05, 2)) / (2 * 0.015 * 0.015)) +
         0.006 * std::exp(-std::pow(x - y, 2) / (2 * 0.006 * 0.006)) +
         0.006 * std::exp(-std::pow(x + y - 0.06, 2) / (2 * 0.006 * 0.006)) + 0.008 * std::sin(10 * y + 3 * x);
}

using test::pose;

// Dense model of the part over [-0.25, 0.25]^2 (x > x_max left out), world frame.
Cloud model(double x_max = 1.0, bool flat = false) {
  Cloud c;
  for (double x = -0.25; x <= 0.25; x += 0.0015)
    for (double y = -0.25; y <= 0.25; y += 0.0015)
      if (x <= x_max)
        c.push_back(
            PointT(static_cast<float>(x), static_cast<float>(y), static_cast<float>(flat ? 0.0 : height(x, y))));
  return c;
}

// Live view: part points within 0.15 m of the camera's footprint, in the optical frame, with noise.
Cloud live(const Eigen::Isometry3d& world_T_cam, double sigma, std::uint32_t seed, bool flat = false,
           double radius = 0.15) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  std::normal_distribution<double> n(0.0, sigma);
  Cloud c;
  const Eigen::Vector3d foot = world_T_cam.translation();
  const Eigen::Isometry3d inv = world_T_cam.inverse();
  while (c.size() < 12000) {
    const double x = u(rng), y = u(rng);
    if (std::hypot(x - foot.x(), y - foot.y()) > radius) continue;
    const Eigen::Vector3d p = inv * Eigen::Vector3d(x, y, (flat ? 0.0 : height(x, y)) + n(rng));
    c.push_back(PointT(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  return c;
}

// Camera 0.35 m above the part looking down (optical z along the world's -z).
const Eigen::Isometry3d kTrue = pose(0.01, -0.01, 0.35, 0, 0, 0) * pose(0, 0, 0, M_PI + 0.05, 0.04, 0.3);
// The prediction: 20 mm / 2 deg off.
const Eigen::Isometry3d kOff = pose(0.012, -0.014, 0.008, 0.02, -0.015, 0.02);

TEST(PoseTracker, TracksAKnownMotion) {
  TrackerOptions o;
  if (const char* it = std::getenv("IT")) o.max_iterations = std::atoi(it);
  if (const char* it = std::getenv("CIT")) o.coarse_iterations = std::atoi(it);
  PoseTracker tracker(o);
  EXPECT_FALSE(tracker.hasModel());
  EXPECT_EQ(tracker.track(live(kTrue, 0.0003, 1), kTrue).status, TrackStatus::kNoModel);
  EXPECT_GT(tracker.setModel(model()), 5000u);
  ASSERT_TRUE(tracker.hasModel());
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    // A different true pose per seed: the part moved by a known transform under the camera.
    const Eigen::Isometry3d truth = pose(0.01 * seed, -0.005 * seed, 0.0, 0.0, 0.0, 0.1 * seed) * kTrue;
    const TrackResult r = tracker.track(live(truth, 0.0003, seed), kOff * truth);
    ASSERT_TRUE(r.ok()) << r.message;
    const auto e = poseDifference(r.pose, truth);
    std::printf(
        "seed %u: error %.3f mm / %.4f deg, jump %.1f mm / %.2f deg, fitness %.2f mm, overlap %.3f, "
        "constraint %.3f, %zu points, %.1f ms, sigma_x %.3f mm\n",
        seed, e.first * 1e3, deg(e.second), r.jump_translation * 1e3, deg(r.jump_angle), r.fitness_rms * 1e3, r.overlap,
        r.constraint, r.points, r.time_s * 1e3, std::sqrt(r.covariance(0, 0)) * 1e3);
    EXPECT_LT(e.first, 0.0002);
    EXPECT_LT(deg(e.second), 0.05);
    EXPECT_GT(r.jump_translation, 0.010);
    EXPECT_GT(r.overlap, 0.95);
    EXPECT_LT(r.fitness_rms, 0.0006);
    EXPECT_TRUE(r.covariance.allFinite());
    EXPECT_GT(r.covariance(0, 0), 0.0);
    EXPECT_LT(std::sqrt(r.covariance(0, 0)), 0.001);
  }
}

TEST(PoseTracker, GatesFireWithReasons) {
  TrackerOptions o;
  PoseTracker tracker(o);
  tracker.setModel(model());
  // Dropout / blinded: an empty cloud, and a view of everything nearer than the minimum range.
  TrackResult r = tracker.track(Cloud(), kTrue);
  EXPECT_EQ(r.status, TrackStatus::kTooFewPoints);
  EXPECT_NE(r.message.find("live points"), std::string::npos) << r.message;
  const Eigen::Isometry3d close = pose(0.0, 0.0, 0.15, M_PI, 0, 0);
  EXPECT_EQ(tracker.track(live(close, 0.0003, 2), close).status, TrackStatus::kTooFewPoints);
  // Poor fit: 6 mm of noise.
  r = tracker.track(live(kTrue, 0.006, 3), kTrue);
  EXPECT_TRUE(r.status == TrackStatus::kPoorFit || r.status == TrackStatus::kPoorOverlap) << toString(r.status);
  EXPECT_FALSE(r.message.empty());
  // Off region: a region of interest 0.2 m beside the view.
  TrackRegion far;
  far.centre = Eigen::Vector3d(-0.2, 0.2, 0.0);
  far.radius = 0.05;
  r = tracker.track(live(kTrue, 0.0003, 4), kOff * kTrue, far);
  EXPECT_EQ(r.status, TrackStatus::kOffRegion) << r.message;
  TrackRegion near_region;
  near_region.centre = Eigen::Vector3d(0.01, -0.01, 0.0);
  near_region.radius = 0.12;
  EXPECT_TRUE(tracker.track(live(kTrue, 0.0003, 4), kOff * kTrue, near_region).ok());

  // Model without the area: the model holds x <= -0.05 only, the view is centred at x = 0.01.
  PoseTracker partial(o);
  partial.setModel(model(-0.05));
  r = partial.track(live(kTrue, 0.0003, 5), kTrue);
  EXPECT_EQ(r.status, TrackStatus::kPoorOverlap) << r.message;
  EXPECT_NE(r.message.find("on the model"), std::string::npos);

  // Jump: with a 10 mm limit the 20 mm correction is refused.
  TrackerOptions tight = o;
  tight.max_jump_translation = 0.010;
  PoseTracker jumpy(tight);
  jumpy.setModel(model());
  r = jumpy.track(live(kTrue, 0.0003, 6), kOff * kTrue);
  EXPECT_EQ(r.status, TrackStatus::kJump);
  EXPECT_NE(r.message.find("from the prediction"), std::string::npos) << r.message;
  // ... and with the angle limit.
  TrackerOptions tight_angle = o;
  tight_angle.max_jump_angle = 0.5 * M_PI / 180;
  PoseTracker jumpy_angle(tight_angle);
  jumpy_angle.setModel(model());
  EXPECT_EQ(jumpy_angle.track(live(kTrue, 0.0003, 6), kOff * kTrue).status, TrackStatus::kJump);

  // Degenerate: a view of one plane cannot fix the pose along it.
  TrackerOptions plane_opts = o;
  plane_opts.min_constraint = 0.01;
  PoseTracker plane(plane_opts);
  plane.setModel(model(1.0, true));
  r = plane.track(live(kTrue, 0.0003, 7, true), kTrue);
  EXPECT_EQ(r.status, TrackStatus::kDegenerate) << r.message;
  EXPECT_LT(r.constraint, 0.01);
  // The relief part is well constrained under the same gate.
  PoseTracker relief(plane_opts);
  relief.setModel(model());
  r = relief.track(live(kTrue, 0.0003, 7), kOff * kTrue);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_GT(r.constraint, 0.01);
}

TEST(PoseTracker, OptionsFromYaml) {
  const auto root = snake_common::OptionsReader::fromString(
      "tracker: {max_jump_angle_deg: 5.0, max_jump_translation: 0.03, min_overlap: 0.7, min_range: 0.3}", "t.yaml");
  const TrackerOptions o = loadTrackerOptions(root.map("tracker"));
  root.finish();
  EXPECT_NEAR(o.max_jump_angle, 5.0 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(o.max_jump_translation, 0.03);
  EXPECT_DOUBLE_EQ(o.min_overlap, 0.7);
  const auto bad = snake_common::OptionsReader::fromString("tracker: {min_range: 0.5, max_range: 0.4}", "b.yaml");
  try {
    loadTrackerOptions(bad.map("tracker"));
    FAIL() << "max_range below min_range accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("tracker.max_range"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace snake_vision
