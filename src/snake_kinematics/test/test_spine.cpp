#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/ftl.h"
#include "snake_kinematics/kinematics.h"
#include "snake_kinematics/spine.h"

namespace sk = snake_kinematics;
using Eigen::Vector3d;

namespace {

class SpineTest : public ::testing::Test {
 protected:
  void SetUp() override { model_ = sk::loadArmModel(SNAKE_ARM_YAML); }

  sk::SpineErrorKind refusal(const sk::VirtualPath& path) const {
    const sk::VirtualPathSpine spine(model_);
    try {
      spine.checkFollowable(path);
    } catch (const sk::SpineError& e) {
      return e.kind();
    }
    ADD_FAILURE() << "path accepted: alpha " << path.alpha << " radius " << path.radius;
    return sk::SpineErrorKind::kInvalidInput;
  }

  bool followable(const sk::VirtualPath& path) const {
    try {
      sk::VirtualPathSpine(model_).checkFollowable(path);
      return true;
    } catch (const sk::SpineError& e) {
      EXPECT_EQ(e.kind(), sk::SpineErrorKind::kUnfollowable) << e.what();
      return false;
    }
  }

  sk::ArmModel model_;
};

}  // namespace

TEST_F(SpineTest, SpineFromConfigurationReproducesTheConfiguration) {
  sk::JointVector q;
  for (int i = 0; i < sk::kNumJoints; ++i) q[i] = 0.3 * std::cos(0.9 * i + 0.4);
  const sk::DofVector x = sk::makeDof(0.2, q);
  sk::FtlNodes nodes;
  const sk::CubicBSpline spine = sk::spineFromConfiguration(model_, x, sk::SpineExtension(), &nodes);
  const sk::FtlSolver ftl(model_);
  sk::LinkFrames frames;
  sk::linkFrames(model_, x, &frames);
  ASSERT_EQ(nodes.count, sk::kNumSegments);
  EXPECT_LT((spine.point(nodes.base_u) - frames[0].translation()).norm(), 1e-12);
  for (int s = 0; s < sk::kNumSegments; ++s) {
    EXPECT_LT((spine.point(nodes.u[s]) - ftl.nodePoint(frames, s)).norm(), 1e-12) << s;
  }
  // The same placement with the nodes as warm start.
  EXPECT_LT((ftl.place(spine, x, sk::kNumSegments, &nodes).solution - x).cwiseAbs().maxCoeff(), 1e-3);
  sk::DofVector start = x;
  start.tail<sk::kNumJoints>().setZero();
  const sk::FtlResult placed = ftl.place(spine, start);
  ASSERT_EQ(placed.status, sk::FtlStatus::kSuccess);
  EXPECT_LT((placed.solution - x).cwiseAbs().maxCoeff(), 1e-3);
  // Extensions: the base line behind the base and 0.5 m beyond the tool along its x axis.
  const sk::Pose tool = sk::forwardKinematics(model_, x);
  EXPECT_LT((spine.point(spine.maxParameter()) - tool * Vector3d(0.5, 0, 0)).norm(), 1e-12);
  EXPECT_LT((spine.point(spine.minParameter()) - Vector3d(0.2 - 0.55, 0, 0)).norm(), 1e-12);
  // The straight arm's spine is the x axis.
  const sk::CubicBSpline straight = sk::spineFromConfiguration(model_, sk::DofVector::Zero());
  for (double u = straight.minParameter(); u <= straight.maxParameter(); u += 0.05) {
    EXPECT_LT(straight.point(u).tail<2>().norm(), 1e-12);
  }
  sk::DofVector bad = x;
  bad[4] = NAN;
  EXPECT_THROW(sk::spineFromConfiguration(model_, bad), sk::SpineError);
}

TEST_F(SpineTest, VirtualArcFollowsEq334) {
  const sk::VirtualPath path{0.7, 0.4, 0.5};
  const Vector3d centre(0.0, 0.4 * std::cos(0.7), 0.4 * std::sin(0.7));
  for (double b = 0; b <= path.length / path.radius; b += 0.1) {
    EXPECT_NEAR((path.point(b) - centre).norm(), 0.4, 1e-15);
    // The arc lies in the plane through x spanned by (0, cos a, sin a).
    EXPECT_NEAR(path.point(b).dot(Vector3d(0, -std::sin(0.7), std::cos(0.7))), 0.0, 1e-15);
  }
  const double h = 1e-7;
  EXPECT_TRUE(((path.point(h) - path.point(0)) / h).isApprox(Vector3d(0.4, 0, 0), 1e-6));  // tangent to x
  EXPECT_TRUE(path.end().isApprox(path.point(1.25), 1e-15));
}

TEST_F(SpineTest, RefusesArcsTheJointsCannotFollow) {
  EXPECT_EQ(refusal({0.0, 0.149, 0.3}), sk::SpineErrorKind::kRadiusTooSmall);
  EXPECT_EQ(refusal({0.0, 0.20, 0.3}), sk::SpineErrorKind::kUnfollowable);
  EXPECT_EQ(refusal({M_PI / 2, 0.20, 0.3}), sk::SpineErrorKind::kUnfollowable);
  EXPECT_EQ(refusal({NAN, 0.5, 0.3}), sk::SpineErrorKind::kInvalidInput);
  EXPECT_EQ(refusal({0.0, 0.5, -0.1}), sk::SpineErrorKind::kInvalidInput);
  EXPECT_TRUE(followable({0.0, 0.4, 0.3}));
  EXPECT_TRUE(followable({M_PI / 4, 0.3, 0.6}));
  // In the yaw plane only the yaw joints bend: with nodes 150 mm apart and 30 deg per joint the tightest circle is
  // 75 mm / sin(15 deg) = 0.29 m.  The check must find that bound.
  double lo = 0.15;
  double hi = 1.0;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (followable({0.0, mid, 0.6}) ? hi : lo) = mid;
  }
  EXPECT_NEAR(hi, 0.075 / std::sin(M_PI / 12), 0.02) << "tightest yaw-plane radius " << hi;
  // Both joint families share a diagonal bend, so a tilted plane allows a tighter arc than the yaw plane.
  EXPECT_TRUE(followable({M_PI / 4, 0.9 * hi, 0.6}));
}

TEST_F(SpineTest, GenerationByVirtualPathGrowsAFollowableSpine) {
  const sk::FtlSolver ftl(model_);
  sk::VirtualPathSpine spine(model_);
  sk::DofVector x = sk::DofVector::Zero();
  const sk::VirtualPath path{M_PI / 4, 0.6, 0.3};
  spine.initialize(x, path);
  const std::size_t initial = spine.permanentPoints().size();
  const Vector3d x0_dir = sk::forwardKinematics(model_, x).linear().col(0);
  int added = 0;
  for (int step = 0; step < 20; ++step) {
    const sk::CubicBSpline curve = spine.curve();
    const sk::FtlResult r = ftl.advance(curve, x, 0.020);
    ASSERT_EQ(r.status, sk::FtlStatus::kSuccess) << "step " << step << ": " << sk::toString(r.status);
    EXPECT_FALSE(r.joints_limited) << step;
    x = r.solution;
    added += spine.update(sk::forwardKinematics(model_, x)) ? 1 : 0;
  }
  // 0.4 m of tip motion with a permanent point every 0.2 m.
  EXPECT_GE(added, 1);
  EXPECT_LE(added, 2);
  const sk::CubicBSpline::Points pts = spine.permanentPoints();
  EXPECT_EQ(pts.size(), initial + added);
  for (std::size_t i = initial; i < pts.size(); ++i) EXPECT_GE((pts[i] - pts[i - 1]).norm(), 0.2 - 1e-12);
  // The tip turned towards +y and +z together (alpha = 45 deg), by a real angle.
  const Vector3d dir = sk::forwardKinematics(model_, x).linear().col(0);
  EXPECT_GT(std::acos(std::clamp(dir.dot(x0_dir), -1.0, 1.0)), 10.0 * M_PI / 180);
  EXPECT_GT(dir.y(), 0.05);
  EXPECT_GT(dir.z(), 0.05);
  EXPECT_NEAR(dir.y(), dir.z(), 0.5 * std::max(dir.y(), dir.z()));
  EXPECT_TRUE(model_.withinLimits(x));
  // A 0.6 m circle needs about 8 deg per joint; a spine whose end curls up would drive joints to their limits.
  EXPECT_LT(x.tail<sk::kNumJoints>().cwiseAbs().maxCoeff(), 15.0 * M_PI / 180);
  // A refused path leaves the current one in place.
  EXPECT_THROW(spine.setVirtualPath({0.0, 0.15, 0.3}), sk::SpineError);
  EXPECT_DOUBLE_EQ(spine.virtualPath().radius, 0.6);
}

TEST_F(SpineTest, UseBeforeInitializeAndBadOptions) {
  sk::VirtualPathSpine spine(model_);
  EXPECT_THROW(spine.curve(), sk::SpineError);
  EXPECT_THROW(spine.update(sk::Pose::Identity()), sk::SpineError);
  sk::VirtualPathOptions o;
  o.control_point_spacing = 0.0;
  EXPECT_THROW(sk::VirtualPathSpine(model_, o), sk::SpineError);
  o = sk::VirtualPathOptions();
  o.arc_samples = 0;
  EXPECT_THROW(sk::VirtualPathSpine(model_, o), sk::SpineError);
}
