#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <utility>
#include <string>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/bspline.h"
#include "snake_kinematics/hybrid_ik.h"
#include "snake_kinematics/kinematics.h"

namespace sk = snake_kinematics;
using Eigen::Vector3d;

namespace {

/// Straight spine along the mount x axis from -0.3 m to @p end.
sk::CubicBSpline straightSpine(double end = 2.2) {
  return sk::CubicBSpline::interpolate({Vector3d(-0.3, 0, 0), Vector3d(end, 0, 0)});
}

/// Straight along x up to 0.5 m, then a 3-D arc of radius 0.8 m (tilted 40 deg), 1.5 m long.
sk::CubicBSpline curvedSpine() {
  std::vector<Vector3d> pts;
  for (int i = 0; i < 16; ++i) pts.emplace_back(-0.3 + 0.05 * i, 0, 0);
  const double r = 0.8;
  const double alpha = 40.0 * M_PI / 180;
  for (int i = 0; i <= 75; ++i) {
    const double b = 0.02 * i / r;
    const double off = r * (1 - std::cos(b));
    pts.emplace_back(0.5 + r * std::sin(b), std::cos(alpha) * off, std::sin(alpha) * off);
  }
  return sk::CubicBSpline::interpolate(pts);
}

class HybridTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = sk::loadArmModel(SNAKE_ARM_YAML);
    options_ = sk::HybridIkOptions::withModelWeights(model_);
  }

  /// A configuration the hybrid can reach: spine part placed at @p feed, the rest random within 25 deg.
  sk::DofVector reachable(const sk::HybridIkSolver& solver, const sk::CubicBSpline& spine, double feed,
                          std::mt19937* rng) const {
    std::uniform_real_distribution<double> uni(-25.0 * M_PI / 180, 25.0 * M_PI / 180);
    sk::DofVector x = sk::DofVector::Zero();
    x[sk::kFeedIndex] = feed;
    for (int i = options_.spine_joints + 1; i <= sk::kNumJoints; ++i) x[i] = uni(*rng);
    const sk::FtlResult placed = solver.ftl().place(spine, x, options_.spine_joints / 2);
    EXPECT_EQ(placed.status, sk::FtlStatus::kSuccess);
    return placed.solution;
  }

  sk::ArmModel model_;
  sk::HybridIkOptions options_;
};

}  // namespace

TEST_F(HybridTest, VirtualColumnIsExactOnAStraightSpine) {
  options_.ftl.tip_tolerance = 1e-10;  // the finite difference must not see FTL's 0.02 mm tolerance
  options_.ftl.intersection_tolerance = 1e-10;
  const sk::HybridIkSolver solver(model_, options_);
  const sk::CubicBSpline spine = straightSpine();
  std::mt19937 rng(3);
  const sk::DofVector x = reachable(solver, spine, 0.2, &rng);
  const sk::FtlNodes nodes = solver.ftl().projectNodes(spine, x, 4);
  const sk::Pose t0 = sk::forwardKinematics(model_, x);
  const double ds = 1e-3;
  const sk::FtlResult moved = solver.ftl().advance(spine, x, ds, 4, &nodes);
  ASSERT_EQ(moved.status, sk::FtlStatus::kSuccess);
  const sk::Twist fd = sk::poseError(t0, sk::forwardKinematics(model_, moved.solution)) / ds;
  const sk::Twist jv = solver.virtualJointColumn(spine, nodes.u[3], t0);
  EXPECT_LT((fd - jv).norm(), 1e-4) << fd.transpose() << "\n" << jv.transpose();
  // Pure translation along the mount x axis.
  EXPECT_TRUE((t0.linear() * jv.head<3>()).isApprox(Vector3d::UnitX(), 1e-12));
  EXPECT_LT(jv.tail<3>().norm(), 1e-12);
}

TEST_F(HybridTest, VirtualColumnPredictsTheSlideOnACurvedSpine) {
  const sk::HybridIkSolver solver(model_, options_);
  const sk::CubicBSpline spine = curvedSpine();
  std::mt19937 rng(4);
  // The spine part (4 segments, about 0.6 m) reaches well into the arc at feed 0.4.
  const sk::DofVector x = reachable(solver, spine, 0.4, &rng);
  const sk::FtlNodes nodes = solver.ftl().projectNodes(spine, x, 4);
  EXPECT_GT(spine.curvature(nodes.u[3]), 1.0);
  const sk::Pose t0 = sk::forwardKinematics(model_, x);
  const double ds = 1e-3;
  const sk::FtlResult moved = solver.ftl().advance(spine, x, ds, 4, &nodes);
  ASSERT_EQ(moved.status, sk::FtlStatus::kSuccess);
  const sk::Twist fd = sk::poseError(t0, sk::forwardKinematics(model_, moved.solution)) / ds;
  const sk::Twist jv = solver.virtualJointColumn(spine, nodes.u[3], t0);
  // Eq. 3-43 neglects how the chain's shape changes as it slides (the base stays on the straight part), so the
  // prediction is approximate: the same direction within a few degrees, the same rotation rate within 25 %.
  EXPECT_GT(fd.head<3>().normalized().dot(jv.head<3>().normalized()), std::cos(5.0 * M_PI / 180));
  EXPECT_GT(fd.tail<3>().normalized().dot(jv.tail<3>().normalized()), std::cos(15.0 * M_PI / 180));
  EXPECT_NEAR(fd.tail<3>().norm(), jv.tail<3>().norm(), 0.25 * jv.tail<3>().norm());
}

TEST_F(HybridTest, SolvesReachableTargetsOnBothSpines) {
  // The thesis's Algorithm 4 alone (no spine release): every answer keeps joints 1-8 on the spine.
  options_.min_spine_joints = options_.spine_joints;
  const sk::HybridIkSolver solver(model_, options_);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> feed(0.05, 0.45);
  for (const sk::CubicBSpline& spine : {straightSpine(), curvedSpine()}) {
    int ok = 0;
    const int n = 40;
    for (int k = 0; k < n; ++k) {
      const sk::DofVector truth = reachable(solver, spine, feed(rng), &rng);
      const sk::Pose target = sk::forwardKinematics(model_, truth);
      sk::DofVector seed = sk::DofVector::Zero();
      seed[sk::kFeedIndex] = 0.25;
      const sk::IkResult r = solver.solve(spine, target, seed);
      EXPECT_TRUE(model_.withinLimits(r.solution));
      for (const sk::DofVector& p : r.path) EXPECT_TRUE(model_.withinLimits(p));
      if (!r.success()) continue;
      ++ok;
      EXPECT_EQ(r.spine_joints, 8);
      // Independent check of the answer and of the spine part staying on the spine.
      const sk::Pose got = sk::forwardKinematics(model_, r.solution);
      EXPECT_LE((got.translation() - target.translation()).norm(), options_.ik.position_tolerance * 1.0001);
      EXPECT_LE(sk::rotationDistance(got, target), options_.ik.orientation_tolerance * 1.0001);
      sk::LinkFrames f;
      sk::linkFrames(model_, r.solution, &f);
      for (int s = 0; s < 4; ++s) EXPECT_LT(spine.closestPoint(solver.ftl().nodePoint(f, s)).residual, 0.05e-3);
    }
    EXPECT_GE(ok, n * 9 / 10) << "solved " << ok << " of " << n;
  }
}

TEST_F(HybridTest, ReleaseKeepsTheSpineWhereTheTailCanReach) {
  // Default options (release allowed) on the same kind of targets: all are solved, and nearly all without leaving
  // the spine; where a release happened, the joints reported as kept are still on it.
  const sk::HybridIkSolver solver(model_, options_);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> feed(0.05, 0.45);
  for (const sk::CubicBSpline& spine : {straightSpine(), curvedSpine()}) {
    int ok = 0, kept = 0;
    const int n = 60;
    for (int k = 0; k < n; ++k) {
      const sk::Pose target = sk::forwardKinematics(model_, reachable(solver, spine, feed(rng), &rng));
      sk::DofVector seed = sk::DofVector::Zero();
      seed[sk::kFeedIndex] = 0.25;
      const sk::IkResult r = solver.solve(spine, target, seed);
      EXPECT_TRUE(model_.withinLimits(r.solution));
      if (!r.success()) continue;
      ++ok;
      kept += r.spine_joints == options_.spine_joints;
      ASSERT_GE(r.spine_joints, 0);
      ASSERT_EQ(r.spine_joints % 2, 0);
      sk::LinkFrames f;
      sk::linkFrames(model_, r.solution, &f);
      for (int s = 0; s < r.spine_joints / 2; ++s) {
        EXPECT_LT(spine.closestPoint(solver.ftl().nodePoint(f, s)).residual, 0.05e-3) << k << " segment " << s;
      }
    }
    RecordProperty("kept_whole_spine", kept);
    std::printf("release on hybrid-reachable targets: %d of %d solved, %d kept all 8 joints on the spine\n", ok, n,
                kept);
    EXPECT_EQ(ok, n);
    EXPECT_GE(kept, n * 85 / 100) << "kept the whole spine part in " << kept << " of " << n;
  }
}

TEST_F(HybridTest, ReleaseReachesTargetsOffTheSpine) {
  // Fully random configurations (bench_ik's targets) from the straight arm on a straight spine: Algorithm 4 alone
  // reaches few of them (joints 1-8 must stay straight); with release every one is solved, within the limits.
  std::mt19937 rng(21);
  const sk::DofVector lo = model_.lowerLimits(), hi = model_.upperLimits();
  std::vector<sk::Pose> targets;
  for (int k = 0; k < 40; ++k) {
    sk::DofVector x;
    for (int i = 0; i < sk::kNumDof; ++i) x[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
    targets.push_back(sk::forwardKinematics(model_, x));
  }
  const sk::CubicBSpline spine = straightSpine();
  const sk::HybridIkSolver released(model_, options_);
  sk::HybridIkOptions strict_options = options_;
  strict_options.min_spine_joints = strict_options.spine_joints;
  strict_options.restarts = 0;
  const sk::HybridIkSolver strict(model_, strict_options);
  int ok = 0, strict_ok = 0, left_spine = 0;
  for (const sk::Pose& target : targets) {
    const sk::IkResult r = released.solve(spine, target, sk::DofVector::Zero());
    EXPECT_TRUE(model_.withinLimits(r.solution));
    for (const sk::DofVector& p : r.path) EXPECT_TRUE(model_.withinLimits(p));
    if (r.success()) {
      ++ok;
      const sk::Pose got = sk::forwardKinematics(model_, r.solution);
      EXPECT_LE((got.translation() - target.translation()).norm(), options_.ik.position_tolerance * 1.0001);
      EXPECT_LE(sk::rotationDistance(got, target), options_.ik.orientation_tolerance * 1.0001);
    }
    left_spine += r.spine_joints < options_.spine_joints;
    const sk::IkResult s = strict.solve(spine, target, sk::DofVector::Zero());
    strict_ok += s.success();
    if (!s.success()) {
      EXPECT_EQ(s.spine_joints, 8);
    }
  }
  std::printf("random targets from the straight arm: %d of 40 with release (%d left the spine), %d without\n", ok,
              left_spine, strict_ok);
  EXPECT_EQ(ok, 40);
  EXPECT_GE(left_spine, 25);
  EXPECT_LE(strict_ok, 12) << "Algorithm 4 alone should reach only targets with nearly straight joints 1-8";
}

TEST_F(HybridTest, NearSeedAlwaysSucceeds) {
  const sk::HybridIkSolver solver(model_, options_);
  const sk::CubicBSpline spine = curvedSpine();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> feed(0.05, 0.45);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (int k = 0; k < 30; ++k) {
    const sk::DofVector truth = reachable(solver, spine, feed(rng), &rng);
    sk::DofVector seed = truth;
    for (int i = options_.spine_joints + 1; i <= sk::kNumJoints; ++i) {
      seed[i] = std::clamp(truth[i] + noise(rng), model_.dh[i - 1].lower, model_.dh[i - 1].upper);
    }
    seed[sk::kFeedIndex] = std::clamp(truth[sk::kFeedIndex] + 0.02 * noise(rng) / 0.05, 0.0, 0.5);
    const sk::IkResult r = solver.solve(spine, sk::forwardKinematics(model_, truth), seed);
    EXPECT_TRUE(r.success()) << k << ": " << sk::toString(r.status) << " pos " << r.position_error;
  }
}

TEST_F(HybridTest, OtherSpineLengthsAndInvalidInput) {
  sk::HybridIkOptions o = options_;
  o.spine_joints = 6;
  const sk::HybridIkSolver six(model_, o);
  const sk::CubicBSpline spine = straightSpine();
  std::mt19937 rng(8);
  sk::DofVector truth = sk::DofVector::Zero();
  truth[sk::kFeedIndex] = 0.3;
  std::uniform_real_distribution<double> uni(-0.3, 0.3);
  for (int i = 7; i <= sk::kNumJoints; ++i) truth[i] = uni(rng);
  const sk::IkResult r = six.solve(spine, sk::forwardKinematics(model_, truth), sk::DofVector::Zero());
  EXPECT_TRUE(r.success()) << sk::toString(r.status);
  EXPECT_LT(r.solution.segment(1, 6).cwiseAbs().maxCoeff(), 1e-4);  // the straight spine keeps joints 1-6 straight

  const sk::HybridIkSolver solver(model_, options_);
  sk::Pose bad = sk::Pose::Identity();
  bad.translation().x() = NAN;
  EXPECT_EQ(solver.solve(spine, bad, sk::DofVector::Zero()).status, sk::IkStatus::kInvalidInput);
  sk::DofVector out = sk::DofVector::Zero();
  out[12] = 2.0;
  EXPECT_EQ(solver.solve(spine, sk::Pose::Identity(), out).status, sk::IkStatus::kInvalidInput);
  // A spine that ends before the spine part: cannot be placed.
  EXPECT_EQ(solver.solve(straightSpine(0.3), sk::Pose::Identity(), sk::DofVector::Zero()).status,
            sk::IkStatus::kInvalidInput);
  // Every invalid option is refused by name.
  const std::vector<std::pair<std::string, std::function<void(sk::HybridIkOptions*)>>> invalid = {
      {"spine_joints", [](sk::HybridIkOptions* x) { x->spine_joints = 0; }},
      {"spine_joints", [](sk::HybridIkOptions* x) { x->spine_joints = 3; }},
      {"spine_joints", [](sk::HybridIkOptions* x) { x->spine_joints = 16; }},
      {"virtual_weight", [](sk::HybridIkOptions* x) { x->virtual_weight = 0.0; }},
      {"min_spine_joints", [](sk::HybridIkOptions* x) { x->min_spine_joints = -2; }},
      {"min_spine_joints", [](sk::HybridIkOptions* x) { x->min_spine_joints = 1; }},
      {"min_spine_joints", [](sk::HybridIkOptions* x) { x->min_spine_joints = 10; }},
      {"release_window", [](sk::HybridIkOptions* x) { x->release_window = 0; }},
      {"release_ratio", [](sk::HybridIkOptions* x) { x->release_ratio = 1.0; }},
      {"release_ratio_near", [](sk::HybridIkOptions* x) { x->release_ratio_near = 0.0; }},
      {"release_share", [](sk::HybridIkOptions* x) { x->release_share = -0.1; }},
  };
  for (const auto& [key, spoil] : invalid) {
    o = options_;
    spoil(&o);
    try {
      sk::HybridIkSolver rejected(model_, o);
      ADD_FAILURE() << key << " accepted";
    } catch (const sk::IkOptionsError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}
