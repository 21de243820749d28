#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "kdl_reference.h"
#include "snake_kinematics/kinematics.h"

namespace sk = snake_kinematics;

namespace {

constexpr int kSamples = 1000;

class KinematicsTest : public ::testing::Test {
 protected:
  void SetUp() override { model_ = sk::loadArmModel(SNAKE_ARM_YAML); }

  /// Uniform random in-limit configuration.
  sk::DofVector randomConfig(std::mt19937& rng) const {
    const sk::DofVector lo = model_.lowerLimits(), hi = model_.upperLimits();
    sk::DofVector x;
    for (int i = 0; i < sk::kNumDof; ++i) x[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
    return x;
  }

  sk::ArmModel model_;
};

double translationDistance(const sk::Pose& a, const sk::Pose& b) { return (a.translation() - b.translation()).norm(); }

}  // namespace

TEST_F(KinematicsTest, StraightArmIsAlongX) {
  // Straight arm: 61 + 89 per segment minus nothing for joint 1 (a0 = 0): 8 * 61 + 7 * 89 + 114 mm.
  const sk::Pose tool = sk::forwardKinematics(model_, sk::DofVector::Zero());
  EXPECT_NEAR(tool.translation().x(), 8 * 0.061 + 7 * 0.089 + 0.114, 1e-15);
  EXPECT_NEAR(tool.translation().y(), 0.0, 1e-15);
  EXPECT_NEAR(tool.translation().z(), 0.0, 1e-15);
  // arm.yaml: the tool roll makes tool0 parallel to snake_link_0 on the straight arm.
  EXPECT_TRUE(tool.linear().isIdentity(1e-15)) << tool.linear();
  // The feed shifts everything along the mount x.
  sk::DofVector x = sk::DofVector::Zero();
  x[sk::kFeedIndex] = 0.3;
  EXPECT_NEAR(sk::forwardKinematics(model_, x).translation().x(), tool.translation().x() + 0.3, 1e-15);
}

TEST_F(KinematicsTest, SegmentDistalPointMatchesEq329) {
  // SPEC section 4 / eq. 3-29: in the frame of the segment's yaw joint i at theta_i = 0, the distal point of the
  // segment (joints i, i+1) is x = c_i (l1 + c_(i+1) l2), y = s_i (l1 + c_(i+1) l2), z = s_(i+1) l2 with
  // l1 = 61 mm, l2 = 89 mm.  The distal point is the next segment's yaw joint (frame i+2); for the last segment
  // it is tool0, 114 mm after joint 16, so there l2 = 114 mm.
  const double l1 = 0.061;
  std::mt19937 rng(7);
  for (int n = 0; n < 100; ++n) {
    const sk::DofVector x = randomConfig(rng);
    sk::LinkFrames f;
    sk::linkFrames(model_, x, &f);
    for (int s = 0; s < sk::kNumSegments; ++s) {
      const int i = 2 * s + 1;  // yaw joint of the segment, 1-based
      const bool last = s == sk::kNumSegments - 1;
      const double l2 = last ? 0.114 : 0.089;
      const double ti = x[i], tj = x[i + 1];
      const Eigen::Vector3d expected(std::cos(ti) * (l1 + std::cos(tj) * l2), std::sin(ti) * (l1 + std::cos(tj) * l2),
                                     std::sin(tj) * l2);
      const sk::Pose segment_base = f[i - 1] * sk::dhTransform(model_.dh[i - 1], 0.0);
      const Eigen::Vector3d distal = (last ? f[sk::kToolFrameIndex] : f[i + 2]).translation();
      EXPECT_NEAR((segment_base.inverse() * distal - expected).norm(), 0.0, 1e-15) << "segment " << s;
    }
  }
}

TEST_F(KinematicsTest, LinkFramesAgreeWithForwardKinematics) {
  std::mt19937 rng(11);
  for (int n = 0; n < 100; ++n) {
    const sk::DofVector x = randomConfig(rng);
    sk::LinkFrames f;
    sk::linkFrames(model_, x, &f);
    const sk::Pose tool = sk::forwardKinematics(model_, x);
    EXPECT_LT(translationDistance(f[sk::kToolFrameIndex], tool), 1e-15);
    EXPECT_LT(sk::rotationDistance(f[sk::kToolFrameIndex], tool), 1e-14);
    EXPECT_NEAR(f[0].translation().x(), x[sk::kFeedIndex], 0.0);
    // Base-frame FK is the same chain without the feed.
    const sk::Pose base = sk::forwardKinematicsBase(model_, sk::jointsOf(x));
    EXPECT_LT((base.translation() + Eigen::Vector3d(x[0], 0, 0) - tool.translation()).norm(), 1e-15);
    // Consecutive link origins are a_(i) apart: each link is rigid.
    for (int i = 1; i < sk::kNumJoints; ++i) {
      EXPECT_NEAR((f[i + 1].translation() - f[i].translation()).norm(), model_.dh[i].a, 1e-15);
    }
    sk::Pose jac_pose;
    sk::toolJacobian(model_, x, &jac_pose);
    EXPECT_LT(translationDistance(jac_pose, tool), 1e-15);
    EXPECT_LT(sk::rotationDistance(jac_pose, tool), 1e-14);
  }
}

TEST_F(KinematicsTest, JacobianMatchesCentralDifferences) {
  std::mt19937 rng(3);
  const double h = 1e-6;
  double worst = 0.0;
  for (int n = 0; n < kSamples; ++n) {
    const sk::DofVector x = randomConfig(rng);
    sk::Pose tool;
    const sk::Jacobian jac = sk::toolJacobian(model_, x, &tool);
    for (int i = 0; i < sk::kNumDof; ++i) {
      sk::DofVector xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      // poseError is the tool-frame twist from the current pose; the central difference cancels its h^2 term.
      const sk::Twist fd = (sk::poseError(tool, sk::forwardKinematics(model_, xp)) -
                            sk::poseError(tool, sk::forwardKinematics(model_, xm))) /
                           (2 * h);
      worst = std::max(worst, (fd - jac.col(i)).cwiseAbs().maxCoeff());
    }
    // Base-frame Jacobian against differences of the base-frame position and rotation.
    const sk::Jacobian jb = sk::toBaseFrame(jac, tool);
    for (int i = 0; i < sk::kNumDof; ++i) {
      sk::DofVector xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const sk::Pose tp = sk::forwardKinematics(model_, xp), tm = sk::forwardKinematics(model_, xm);
      const Eigen::Vector3d v = (tp.translation() - tm.translation()) / (2 * h);
      const Eigen::AngleAxisd dr(tp.linear() * tm.linear().transpose());
      const Eigen::Vector3d w = dr.axis() * dr.angle() / (2 * h);
      worst = std::max(worst, (v - jb.col(i).head<3>()).cwiseAbs().maxCoeff());
      worst = std::max(worst, (w - jb.col(i).tail<3>()).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LE(worst, 1e-7);
  std::cout << "worst Jacobian error against central differences: " << worst << "\n";
}

TEST_F(KinematicsTest, PoseErrorRoundTrip) {
  std::mt19937 rng(5);
  for (int n = 0; n < 200; ++n) {
    const sk::Pose a = sk::forwardKinematics(model_, randomConfig(rng));
    const sk::Pose b = sk::forwardKinematics(model_, randomConfig(rng));
    const sk::Twist e = sk::poseError(a, b);
    // Rebuild b from a and the error: b = a * [exp(theta n), t].
    sk::Pose rebuilt = a;
    const double angle = e.tail<3>().norm();
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    if (angle > 0) r = Eigen::AngleAxisd(angle, e.tail<3>() / angle).toRotationMatrix();
    sk::Pose delta = sk::Pose::Identity();
    delta.linear() = r;
    delta.translation() = e.head<3>();
    rebuilt = a * delta;
    EXPECT_LT(translationDistance(rebuilt, b), 1e-12);
    EXPECT_LT(sk::rotationDistance(rebuilt, b), 1e-12);
    EXPECT_NEAR(sk::rotationDistance(a, b), angle, 1e-12);
  }
  // Tiny and half-turn rotations.
  sk::Pose p = sk::Pose::Identity();
  p.linear() = Eigen::AngleAxisd(1e-9, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(sk::poseError(sk::Pose::Identity(), p)[4], 1e-9, 1e-22);
  p.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(sk::poseError(sk::Pose::Identity(), p).tail<3>().norm(), M_PI, 1e-12);
  EXPECT_NEAR(sk::rotationDistance(sk::Pose::Identity(), p), M_PI, 1e-12);
}

/// Independent check of FK and Jacobian against KDL built from the URDF (generated from the same arm.yaml).
class KdlComparisonTest : public KinematicsTest, public ::testing::WithParamInterface<bool> {};

TEST_P(KdlComparisonTest, FkAndJacobianMatchKdl) {
  const bool with_feed = GetParam();
  const sk::testing::KdlReference ref =
      sk::testing::KdlReference::load(SNAKE_URDF, with_feed ? "arm_mount" : "snake_link_0", "tool0");
  const unsigned n = ref.chain.getNrOfJoints();
  ASSERT_EQ(n, static_cast<unsigned>(with_feed ? sk::kNumDof : sk::kNumJoints));
  // Joint limits of the URDF are those of arm.yaml.
  const int first = with_feed ? 0 : 1;
  for (unsigned j = 0; j < n; ++j) {
    EXPECT_NEAR(ref.lower(j), model_.lowerLimits()[first + j], 1e-9);
    EXPECT_NEAR(ref.upper(j), model_.upperLimits()[first + j], 1e-9);
  }
  KDL::ChainFkSolverPos_recursive fk(ref.chain);
  KDL::ChainJntToJacSolver jac_solver(ref.chain);
  KDL::JntArray q(n);
  KDL::Frame frame;
  KDL::Jacobian kdl_jac(n);
  std::mt19937 rng(with_feed ? 17 : 19);
  double worst_pos = 0.0, worst_rot = 0.0, worst_jac = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    sk::DofVector x = randomConfig(rng);
    if (!with_feed) x[sk::kFeedIndex] = 0.0;
    for (unsigned j = 0; j < n; ++j) q(j) = x[first + j];
    ASSERT_GE(fk.JntToCart(q, frame), 0);
    ASSERT_GE(jac_solver.JntToJac(q, kdl_jac), 0);
    sk::Pose tool;
    const sk::Jacobian jb = sk::toBaseFrame(sk::toolJacobian(model_, x, &tool), tool);
    const sk::Pose kdl_tool = sk::testing::toEigen(frame);
    worst_pos = std::max(worst_pos, translationDistance(tool, kdl_tool));
    worst_rot = std::max(worst_rot, sk::rotationDistance(tool, kdl_tool));
    for (unsigned j = 0; j < n; ++j) {
      for (int r = 0; r < 6; ++r) worst_jac = std::max(worst_jac, std::abs(kdl_jac(r, j) - jb(r, first + j)));
    }
  }
  // Issue #3 bound; with the URDF's full-precision angles the agreement is ~1e-13.
  EXPECT_LE(worst_pos, 1e-9);
  EXPECT_LE(worst_rot, 1e-9);
  EXPECT_LE(worst_jac, 1e-9);
  std::cout << "KDL comparison (" << (with_feed ? "arm_mount" : "snake_link_0") << " -> tool0): position " << worst_pos
            << " m, rotation " << worst_rot << " rad, Jacobian " << worst_jac << "\n";
}

INSTANTIATE_TEST_SUITE_P(Chains, KdlComparisonTest, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? std::string("ArmMountToTool") : std::string("BaseToTool");
                         });
