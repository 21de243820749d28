#include <cmath>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/bspline.h"
#include "snake_kinematics/ftl.h"
#include "snake_kinematics/kinematics.h"

namespace sk = snake_kinematics;
using Eigen::Vector3d;

namespace {

/// Spine through samples of a curve: straight along the mount x axis up to x = straight_end (where the base feeds),
/// then bend(t) added for t > straight_end.
sk::CubicBSpline makeSpine(double straight_end, const std::function<Vector3d(double)>& bend, double t_end) {
  std::vector<Vector3d> pts;
  for (int i = 0; - 0.3 + i * 0.05 <= t_end + 1e-9; ++i) {
    const double t = -0.3 + i * 0.05;
    pts.push_back(Vector3d(t, 0, 0) + (t > straight_end ? bend(t - straight_end) : Vector3d::Zero()));
  }
  return sk::CubicBSpline::interpolate(pts);
}

/// A gentle 3-D bend (curvature <= 0.17 1/m, radius >= 5.8 m), both joint families work.
sk::CubicBSpline gentleSpine() {
  return makeSpine(
      0.6, [](double s) { return Vector3d(0, 0.08 * s * s, 0.03 * s * s); }, 2.3);
}

/// A circular arc of radius r in a plane tilted by alpha about x, tangent to x at x = straight_end.
sk::CubicBSpline arcSpine(double r, double alpha, double straight_end, double arc_length) {
  std::vector<Vector3d> pts;
  const int straight = static_cast<int>(std::ceil((straight_end + 0.3) / 0.05 - 1e-9));
  for (int i = 0; i < straight; ++i) pts.emplace_back(-0.3 + i * 0.05, 0, 0);
  const int arc = static_cast<int>(std::floor(arc_length / 0.02 + 1e-9));
  for (int i = 0; i <= arc; ++i) {
    const double b = i * 0.02 / r;
    const double off = r * (1 - std::cos(b));
    pts.emplace_back(straight_end + r * std::sin(b), std::cos(alpha) * off, std::sin(alpha) * off);
  }
  return sk::CubicBSpline::interpolate(pts);
}

double distanceToSpine(const sk::CubicBSpline& spine, const Vector3d& p) { return spine.closestPoint(p).residual; }

/// Largest distance of the joint origins (snake_link_1 ... 16) and of tool0 from the spine.
double maxJointDeviation(const sk::ArmModel& model, const sk::CubicBSpline& spine, const sk::DofVector& x) {
  sk::LinkFrames f;
  sk::linkFrames(model, x, &f);
  double worst = 0.0;
  for (int i = 1; i < sk::kNumFrames; ++i) worst = std::max(worst, distanceToSpine(spine, f[i].translation()));
  return worst;
}

class FtlTest : public ::testing::Test {
 protected:
  void SetUp() override { model_ = sk::loadArmModel(SNAKE_ARM_YAML); }
  sk::ArmModel model_;
};

}  // namespace

TEST_F(FtlTest, PlaceOnStraightSpineGivesStraightArm) {
  const sk::FtlSolver ftl(model_);
  const sk::CubicBSpline spine = makeSpine(
      10.0, [](double) { return Vector3d::Zero(); }, 2.0);
  sk::DofVector x = sk::DofVector::Zero();
  x[sk::kFeedIndex] = 0.2;
  x.tail<sk::kNumJoints>().setConstant(0.3);  // placement overwrites every placed joint
  const sk::FtlResult r = ftl.place(spine, x, sk::kNumSegments);
  ASSERT_EQ(r.status, sk::FtlStatus::kSuccess) << sk::toString(r.status);
  EXPECT_FALSE(r.joints_limited);
  EXPECT_LT(r.solution.tail<sk::kNumJoints>().cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_DOUBLE_EQ(r.solution[sk::kFeedIndex], 0.2);
  EXPECT_NEAR(sk::forwardKinematics(model_, r.solution).translation().x(), 0.2 + 7 * 0.150 + 0.061 + 0.114, 1e-6);
}

TEST_F(FtlTest, PlacementReproducesAConfigurationFromItsOwnNodes) {
  // A spine through the nodes of a bent configuration: placement at the same feed gives back the same joints.
  sk::JointVector q;
  for (int i = 0; i < sk::kNumJoints; ++i) q[i] = 0.25 * std::sin(0.7 * i + 0.3);
  const sk::DofVector x0 = sk::makeDof(0.1, q);
  sk::FtlOptions tight;
  tight.intersection_tolerance = 1e-10;  // so the joints must come back to 1e-6 rad
  const sk::FtlSolver ftl(model_, tight);
  sk::LinkFrames f;
  sk::linkFrames(model_, x0, &f);
  std::vector<Vector3d> pts = {Vector3d(-0.2, 0, 0), Vector3d(0.0, 0, 0), f[0].translation()};
  for (int s = 0; s < sk::kNumSegments; ++s) pts.push_back(ftl.nodePoint(f, s));
  const sk::CubicBSpline spine = sk::CubicBSpline::interpolate(pts);
  sk::DofVector start = x0;
  start.tail<sk::kNumJoints>().setZero();
  const sk::FtlResult r = ftl.place(spine, start, sk::kNumSegments);
  ASSERT_EQ(r.status, sk::FtlStatus::kSuccess) << sk::toString(r.status);
  EXPECT_LT((r.solution - x0).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LE(r.max_node_residual, ftl.options().intersection_tolerance * 1.5);
}

TEST_F(FtlTest, Advance500mmKeepsEveryJointCentreOnAGentleSpine) {
  // The real feed travels 0.5 m; an exact 500 mm advance from feed 0 needs a little headroom for the chord changes.
  model_.feed.upper = 0.6;
  const sk::FtlSolver ftl(model_);
  const sk::CubicBSpline spine = gentleSpine();
  sk::FtlResult r = ftl.place(spine, sk::DofVector::Zero());
  ASSERT_EQ(r.status, sk::FtlStatus::kSuccess);
  sk::DofVector x = r.solution;
  const double u_tip_start = r.nodes.u[sk::kNumSegments - 1];
  double worst = maxJointDeviation(model_, spine, x);
  for (int step = 0; step < 10; ++step) {
    r = ftl.advance(spine, x, 0.050, sk::kNumSegments, &r.nodes);
    ASSERT_EQ(r.status, sk::FtlStatus::kSuccess) << "step " << step << ": " << sk::toString(r.status);
    EXPECT_LE(std::abs(r.tip_error), 0.02e-3);
    EXPECT_FALSE(r.joints_limited);
    EXPECT_TRUE(model_.withinLimits(r.solution));
    EXPECT_LE(r.base_iterations, 100);
    x = r.solution;
    worst = std::max(worst, maxJointDeviation(model_, spine, x));
  }
  EXPECT_LT(worst, 1e-3) << "a joint centre left the spine by " << worst * 1e3 << " mm";
  // The tool point itself is on the spine and moved 500 mm along it (independently measured).
  const sk::CurveHit tip = spine.closestPoint(sk::forwardKinematics(model_, x).translation());
  EXPECT_LT(tip.residual, 0.05e-3);
  EXPECT_NEAR(spine.arcLength(u_tip_start, tip.u), 0.500, 10 * 0.02e-3);
  EXPECT_GT(x[sk::kFeedIndex], 0.45);
}

TEST_F(FtlTest, TightArcIn3DNodesOnSpineAndBackwardReturns) {
  const sk::FtlSolver ftl(model_);
  // Radius 0.5 m in a plane tilted 30 deg: about 17 deg of turn per segment, within the +-30 deg joints.
  const sk::CubicBSpline spine = arcSpine(0.5, M_PI / 6, 0.4, 1.4);
  sk::FtlResult r = ftl.place(spine, sk::DofVector::Zero());
  ASSERT_EQ(r.status, sk::FtlStatus::kSuccess);
  const sk::DofVector x0 = r.solution;
  const sk::FtlNodes nodes0 = r.nodes;
  r = ftl.advance(spine, x0, 0.3, sk::kNumSegments, &nodes0);
  ASSERT_EQ(r.status, sk::FtlStatus::kSuccess) << sk::toString(r.status);
  EXPECT_FALSE(r.joints_limited);
  EXPECT_GT(r.solution.tail<sk::kNumJoints>().cwiseAbs().maxCoeff(), 0.1);  // really bent
  sk::LinkFrames f;
  sk::linkFrames(model_, r.solution, &f);
  for (int s = 0; s < sk::kNumSegments; ++s) {
    EXPECT_LT(distanceToSpine(spine, ftl.nodePoint(f, s)), 0.05e-3) << "segment " << s;
  }
  // Backwards by the same distance: back to the start configuration.
  const sk::FtlResult back = ftl.advance(spine, r.solution, -0.3, sk::kNumSegments, &r.nodes);
  ASSERT_EQ(back.status, sk::FtlStatus::kSuccess) << sk::toString(back.status);
  EXPECT_LE(std::abs(back.tip_error), 0.02e-3);
  EXPECT_LT((back.solution - x0).cwiseAbs().maxCoeff(), 1e-3);
  // Without a warm start the nodes are found by projection and the answer is the same.
  const sk::FtlResult cold = ftl.advance(spine, x0, 0.3);
  ASSERT_EQ(cold.status, sk::FtlStatus::kSuccess);
  EXPECT_LT((cold.solution - r.solution).cwiseAbs().maxCoeff(), 1e-4);
}

TEST_F(FtlTest, PartialPlacementKeepsTheOtherJoints) {
  const sk::FtlSolver ftl(model_);
  const sk::CubicBSpline spine = arcSpine(0.6, 0.0, 0.4, 1.2);
  sk::DofVector x = sk::DofVector::Zero();
  for (int i = 9; i <= sk::kNumJoints; ++i) x[i] = 0.05 * (i - 12);
  const sk::FtlResult r = ftl.place(spine, x, 4);
  ASSERT_EQ(r.status, sk::FtlStatus::kSuccess);
  EXPECT_EQ(r.nodes.count, 4);
  EXPECT_EQ(r.solution.tail<8>(), x.tail<8>());
  const sk::FtlResult moved = ftl.advance(spine, r.solution, 0.2, 4, &r.nodes);
  ASSERT_EQ(moved.status, sk::FtlStatus::kSuccess) << sk::toString(moved.status);
  EXPECT_EQ(moved.solution.tail<8>(), x.tail<8>());
  EXPECT_NEAR(spine.arcLength(r.nodes.u[3], moved.nodes.u[3]), 0.2, 0.02e-3);
}

TEST_F(FtlTest, TooTightSpineIsLimitedNotViolated) {
  const sk::FtlSolver ftl(model_);
  // Radius 0.15 m in the yaw plane needs about 60 deg per segment: the joints saturate at 30 deg.
  const sk::CubicBSpline spine = arcSpine(0.15, 0.0, 0.5, 0.6);
  const sk::FtlResult r = ftl.place(spine, sk::DofVector::Zero());
  EXPECT_TRUE(r.joints_limited);
  EXPECT_TRUE(model_.withinLimits(r.solution));
  EXPECT_GT(r.solution.tail<sk::kNumJoints>().cwiseAbs().maxCoeff(), M_PI / 6 - 1e-9);
}

TEST_F(FtlTest, FeedLimitSpineEndAndInvalidInput) {
  const sk::FtlSolver ftl(model_);
  const sk::CubicBSpline spine = gentleSpine();
  const sk::FtlResult r0 = ftl.place(spine, sk::DofVector::Zero());
  ASSERT_EQ(r0.status, sk::FtlStatus::kSuccess);
  // 0.7 m forward needs more than the 0.5 m feed travel.
  const sk::FtlResult far = ftl.advance(spine, r0.solution, 0.7);
  EXPECT_EQ(far.status, sk::FtlStatus::kFeedLimit) << sk::toString(far.status);
  EXPECT_DOUBLE_EQ(far.solution[sk::kFeedIndex], model_.feed.upper);
  EXPECT_TRUE(model_.withinLimits(far.solution));
  // Backwards from feed 0: the feed cannot go back.
  EXPECT_EQ(ftl.advance(spine, r0.solution, -0.1).status, sk::FtlStatus::kFeedLimit);
  // Past the end of the spine.
  EXPECT_EQ(ftl.advance(spine, r0.solution, 5.0).status, sk::FtlStatus::kSpineEnd);
  sk::DofVector bad = r0.solution;
  bad[3] = 1.0;  // beyond 30 deg
  EXPECT_EQ(ftl.advance(spine, bad, 0.1).status, sk::FtlStatus::kInvalidInput);
  EXPECT_EQ(ftl.place(spine, r0.solution, 9).status, sk::FtlStatus::kInvalidInput);
  EXPECT_EQ(ftl.advance(spine, r0.solution, NAN).status, sk::FtlStatus::kInvalidInput);
}

TEST_F(FtlTest, OptionsAreValidated) {
  sk::FtlOptions o;
  o.feed_gain = 0.0;
  try {
    sk::FtlSolver s(model_, o);
    ADD_FAILURE() << "no exception";
  } catch (const sk::FtlError& e) {
    EXPECT_NE(std::string(e.what()).find("feed_gain"), std::string::npos) << e.what();
  }
  o = sk::FtlOptions();
  o.max_base_iterations = 0;
  EXPECT_THROW(sk::FtlSolver(model_, o), sk::FtlError);
  sk::ArmModel bent = model_;
  bent.dh[3].d = 0.01;
  EXPECT_THROW(sk::FtlSolver(bent, sk::FtlOptions()), sk::FtlError);
}
