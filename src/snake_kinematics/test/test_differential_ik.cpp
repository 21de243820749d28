#include <cmath>
#include <random>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "snake_kinematics/differential_ik.h"

namespace sk = snake_kinematics;

namespace {

constexpr double kDeg = M_PI / 180.0;

class DifferentialIkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = sk::loadArmModel(SNAKE_ARM_YAML);
    options_ = sk::DifferentialIkOptions::withModelWeights(model_);
  }

  sk::DofVector randomConfig(std::mt19937& rng) const {
    const sk::DofVector lo = model_.lowerLimits(), hi = model_.upperLimits();
    sk::DofVector x;
    for (int i = 0; i < sk::kNumDof; ++i) x[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
    return x;
  }

  /// Seed within +-5 deg (joints) / +-10 mm (feed) of @p answer, inside the limits.
  sk::DofVector nearSeed(const sk::DofVector& answer, std::mt19937& rng) const {
    sk::DofVector s = answer;
    s[sk::kFeedIndex] += std::uniform_real_distribution<double>(-0.010, 0.010)(rng);
    for (int i = 1; i < sk::kNumDof; ++i) s[i] += std::uniform_real_distribution<double>(-5 * kDeg, 5 * kDeg)(rng);
    return s.cwiseMax(model_.lowerLimits()).cwiseMin(model_.upperLimits());
  }

  /// Checks the result's bookkeeping and that EVERY path point lies within the limits.
  void checkResult(const sk::IkResult& r, const sk::Pose& target, const sk::DofVector& seed) const {
    ASSERT_FALSE(r.path.empty());
    EXPECT_EQ(r.path.front(), seed);
    EXPECT_EQ(r.path.back(), r.solution);
    EXPECT_EQ(static_cast<int>(r.path.size()), r.iterations + 1);
    for (const sk::DofVector& p : r.path) {
      ASSERT_TRUE(model_.withinLimits(p)) << "limit violated by " << model_.limitViolation(p);
    }
    const sk::Pose reached = sk::forwardKinematics(model_, r.solution);
    EXPECT_NEAR((reached.translation() - target.translation()).norm(), r.position_error, 1e-12);
    EXPECT_NEAR(sk::rotationDistance(reached, target), r.orientation_error, 1e-9);
    if (r.success()) {
      EXPECT_LE(r.position_error, options_.position_tolerance);
      EXPECT_LE(r.orientation_error, options_.orientation_tolerance);
    }
  }

  sk::ArmModel model_;
  sk::DifferentialIkOptions options_;
};

}  // namespace

TEST(IkStatus, Names) {
  EXPECT_STREQ(sk::toString(sk::IkStatus::kSuccess), "SUCCESS");
  EXPECT_STREQ(sk::toString(sk::IkStatus::kMaxIterations), "MAX_ITERATIONS");
  EXPECT_STREQ(sk::toString(sk::IkStatus::kTimeout), "TIMEOUT");
  EXPECT_STREQ(sk::toString(sk::IkStatus::kNoProgress), "NO_PROGRESS");
  EXPECT_STREQ(sk::toString(sk::IkStatus::kInvalidInput), "INVALID_INPUT");
}

TEST(DifferentialIkOptions, ThesisDefaults) {
  const sk::DifferentialIkOptions o;
  EXPECT_DOUBLE_EQ(o.position_tolerance, 0.05e-3);
  EXPECT_DOUBLE_EQ(o.orientation_tolerance, 0.05 * kDeg);
  EXPECT_DOUBLE_EQ(o.step_ang_max, 20 * kDeg);
  EXPECT_DOUBLE_EQ(o.step_pos_max, 0.2);
  EXPECT_DOUBLE_EQ(o.step_coef_min, 1.1);
  EXPECT_DOUBLE_EQ(o.theta_e, 11 * kDeg);
  EXPECT_EQ(o.max_iterations, 200);
  EXPECT_DOUBLE_EQ(o.feed_weight, 200.0);
  EXPECT_GE(o.singularity_threshold, 0.1);
  EXPECT_LE(o.singularity_threshold, 0.2);
  EXPECT_NO_THROW(o.validate());
}

TEST(DifferentialIkOptions, InvalidFieldsAreNamed) {
  const auto expectNamed = [](void (*mutate)(sk::DifferentialIkOptions&), const std::string& field) {
    sk::DifferentialIkOptions o;
    mutate(o);
    try {
      o.validate();
      ADD_FAILURE() << "no exception for " << field;
    } catch (const sk::IkOptionsError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expectNamed([](sk::DifferentialIkOptions& o) { o.position_tolerance = 0; }, "position_tolerance");
  expectNamed([](sk::DifferentialIkOptions& o) { o.orientation_tolerance = NAN; }, "orientation_tolerance");
  expectNamed([](sk::DifferentialIkOptions& o) { o.step_ang_max = -1; }, "step_ang_max");
  expectNamed([](sk::DifferentialIkOptions& o) { o.step_pos_max = INFINITY; }, "step_pos_max");
  expectNamed([](sk::DifferentialIkOptions& o) { o.step_coef_min = 0.9; }, "step_coef_min");
  expectNamed([](sk::DifferentialIkOptions& o) { o.theta_e = 0; }, "theta_e");
  expectNamed([](sk::DifferentialIkOptions& o) { o.feed_margin = 0; }, "feed_margin");
  expectNamed([](sk::DifferentialIkOptions& o) { o.max_iterations = 0; }, "max_iterations");
  expectNamed([](sk::DifferentialIkOptions& o) { o.singularity_threshold = 0; }, "singularity_threshold");
  expectNamed([](sk::DifferentialIkOptions& o) { o.max_damping = 0; }, "max_damping");
  expectNamed([](sk::DifferentialIkOptions& o) { o.feed_weight = -1; }, "feed_weight");
  expectNamed([](sk::DifferentialIkOptions& o) { o.joint_weights[5] = -1; }, "joint_weights[5]");
  expectNamed([](sk::DifferentialIkOptions& o) { o.max_backtracks = -1; }, "max_backtracks");
  expectNamed([](sk::DifferentialIkOptions& o) { o.stall_iterations = 0; }, "stall_iterations");
  expectNamed([](sk::DifferentialIkOptions& o) { o.timeout = -1; }, "timeout");
  expectNamed(
      [](sk::DifferentialIkOptions& o) {
        o.feed_weight = 0;
        o.joint_weights.setZero();
      },
      "every weight");
  // The solver validates on construction.
  sk::DifferentialIkOptions bad;
  bad.theta_e = -1;
  EXPECT_THROW(sk::DifferentialIkSolver(sk::loadArmModel(SNAKE_ARM_YAML), bad), sk::IkOptionsError);
}

TEST(DampedPseudoInverse, EqualsPseudoInverseWhenWellConditioned) {
  std::mt19937 rng(1);
  std::normal_distribution<double> g;
  for (int n = 0; n < 50; ++n) {
    Eigen::Matrix<double, 6, 9> j;
    for (int k = 0; k < j.size(); ++k) j.data()[k] = g(rng);
    sk::Twist dx;
    for (int k = 0; k < 6; ++k) dx[k] = g(rng);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const double smin = svd.singularValues().minCoeff();
    sk::DampedSolveInfo info;
    const Eigen::Matrix<double, 9, 1> dq = sk::dampedPseudoInverseSolve(j, dx, 0.5 * smin, 0.15, &info);
    EXPECT_NEAR(info.sigma_min, smin, 1e-10);
    EXPECT_EQ(info.damping, 0.0);
    const Eigen::VectorXd expected = svd.solve(Eigen::VectorXd(dx));  // minimum-norm least squares = J+ dx
    EXPECT_LT((dq - expected).norm(), 1e-10);
    EXPECT_LT((j * dq - dx).norm(), 1e-10);
  }
}

TEST(DampedPseudoInverse, CholeskyFastPathAgreesWithEigenPath) {
  // Without info the solve decides sigma_min > s by Cholesky of J J^T - s^2 I; with info it always decomposes.
  std::mt19937 rng(12);
  std::normal_distribution<double> g;
  int fast = 0, damped = 0;
  for (int n = 0; n < 400; ++n) {
    Eigen::Matrix<double, 6, 17> j;
    for (int k = 0; k < j.size(); ++k) j.data()[k] = g(rng);
    j.row(n % 6) *= std::pow(10.0, -3.0 * (n % 5) / 4.0);  // sigma_min from ~1 down to ~0.01
    sk::Twist dx;
    for (int k = 0; k < 6; ++k) dx[k] = g(rng);
    sk::DampedSolveInfo info;
    const Eigen::Matrix<double, 17, 1> with_info = sk::dampedPseudoInverseSolve(j, dx, 0.5, 0.3, &info);
    const Eigen::Matrix<double, 17, 1> without = sk::dampedPseudoInverseSolve(j, dx, 0.5, 0.3);
    EXPECT_LT((with_info - without).norm(), 1e-9 * (1 + with_info.norm()));
    (info.damping == 0.0 ? fast : damped)++;
  }
  EXPECT_GT(fast, 50);  // both branches exercised
  EXPECT_GT(damped, 50);
}

TEST(DampedPseudoInverse, WeightedSolveEqualsTheSolveOfTheWeightedJacobian) {
  // weightedDampedPseudoInverseSolve(J, w) never forms J W; it must equal the solve of J W (both branches, zero
  // weights included, as the hybrid solver's frozen spine columns have).
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, 2.0);
  for (int n = 0; n < 200; ++n) {
    Eigen::Matrix<double, 6, 17> j;
    for (int k = 0; k < j.size(); ++k) j.data()[k] = g(rng);
    j.row(n % 6) *= std::pow(10.0, -3.0 * (n % 5) / 4.0);
    Eigen::Matrix<double, 17, 1> w;
    for (int k = 0; k < 17; ++k) w[k] = (n + k) % 7 == 0 ? 0.0 : u(rng);
    sk::Twist dx;
    for (int k = 0; k < 6; ++k) dx[k] = g(rng);
    const Eigen::Matrix<double, 17, 1> weighted = sk::weightedDampedPseudoInverseSolve<17>(j, w, dx, 0.5, 0.3);
    const Eigen::Matrix<double, 6, 17> jw = j * w.asDiagonal();
    const Eigen::Matrix<double, 17, 1> formed = sk::dampedPseudoInverseSolve(jw, dx, 0.5, 0.3);
    EXPECT_LT((weighted - formed).norm(), 1e-9 * (1 + formed.norm())) << n;
    for (int k = 0; k < 17; ++k) {
      if (w[k] == 0.0) {
        EXPECT_EQ(weighted[k], 0.0) << n;
      }
    }
  }
}

TEST(DampedPseudoInverse, DampsBelowThreshold) {
  // Rank-deficient: the last row is zero, so sigma_min = 0 and lambda = lambda_max.
  Eigen::Matrix<double, 6, 8> j = Eigen::Matrix<double, 6, 8>::Zero();
  for (int k = 0; k < 5; ++k) j(k, k) = 1.0 + k;
  sk::Twist dx;
  dx << 1, 1, 1, 1, 1, 1;
  sk::DampedSolveInfo info;
  const Eigen::Matrix<double, 8, 1> dq = sk::dampedPseudoInverseSolve(j, dx, 0.15, 0.2, &info);
  EXPECT_NEAR(info.sigma_min, 0.0, 1e-12);
  EXPECT_NEAR(info.damping, 0.2, 1e-12);
  ASSERT_TRUE(dq.allFinite());
  // DLS solution of a diagonal system: dq_k = s_k / (s_k^2 + lambda^2) * dx_k.
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(dq[k], (1.0 + k) / ((1.0 + k) * (1.0 + k) + 0.04), 1e-12);
  for (int k = 5; k < 8; ++k) EXPECT_NEAR(dq[k], 0.0, 1e-15);
  // Half-way below the threshold: lambda^2 = lambda_max^2 (1 - 0.25).
  j(5, 5) = 0.075;
  sk::dampedPseudoInverseSolve(j, dx, 0.15, 0.2, &info);
  EXPECT_NEAR(info.sigma_min, 0.075, 1e-12);
  EXPECT_NEAR(info.damping, 0.2 * std::sqrt(0.75), 1e-12);
}

TEST_F(DifferentialIkTest, LimitWeightsFollowEq317) {
  const sk::DifferentialIkSolver solver(model_, options_);
  const sk::DofVector wd = options_.defaultWeights();
  const double te = options_.theta_e, lim = 30 * kDeg;
  sk::DofVector q = sk::DofVector::Zero(), dq = sk::DofVector::Zero();
  q[1] = 25 * kDeg;  // within theta_e of the limit
  dq[1] = 0.01;      // towards it
  q[2] = 25 * kDeg;
  dq[2] = -0.01;     // away from it
  q[3] = 10 * kDeg;  // far from the limit
  dq[3] = 0.01;
  q[4] = -lim;       // on the lower limit, moving down
  dq[4] = -0.01;
  q[5] = -29 * kDeg;
  dq[5] = -0.01;
  q[sk::kFeedIndex] = 0.01;  // 10 mm from the lower feed limit, moving down
  dq[sk::kFeedIndex] = -0.001;
  const sk::DofVector w = solver.limitWeights(q, dq, wd);
  EXPECT_NEAR(w[1], (lim - 25 * kDeg) / te, 1e-12);
  EXPECT_DOUBLE_EQ(w[2], 1.0);
  EXPECT_DOUBLE_EQ(w[3], 1.0);
  EXPECT_DOUBLE_EQ(w[4], 0.0);
  EXPECT_NEAR(w[5], (1 * kDeg) / te, 1e-12);
  EXPECT_NEAR(w[sk::kFeedIndex], 200.0 * 0.010 / options_.feed_margin, 1e-9);
  EXPECT_DOUBLE_EQ(w[6], 1.0);  // dq = 0: default weight
  // Default weights scale the result; weight 0 stays 0.
  sk::DofVector wd2 = wd;
  wd2[1] = 0.5;
  wd2[3] = 0.0;
  const sk::DofVector w2 = solver.limitWeights(q, dq, wd2);
  EXPECT_NEAR(w2[1], 0.5 * (lim - 25 * kDeg) / te, 1e-12);
  EXPECT_DOUBLE_EQ(w2[3], 0.0);
  // Eq. 3-18: with |dq| < theta_e, q + w dq stays inside the limit.
  for (double angle = 0; angle <= lim; angle += kDeg) {
    sk::DofVector qa = sk::DofVector::Zero(), da = sk::DofVector::Zero();
    qa[7] = angle;
    da[7] = 0.999 * te;
    const sk::DofVector wa = solver.limitWeights(qa, da, wd);
    EXPECT_LE(qa[7] + wa[7] * da[7], lim + 1e-15) << angle / kDeg;
  }
}

TEST_F(DifferentialIkTest, SeedAtAnswerSucceedsImmediately) {
  const sk::DifferentialIkSolver solver(model_, options_);
  std::mt19937 rng(2);
  const sk::DofVector x = randomConfig(rng);
  const sk::Pose target = sk::forwardKinematics(model_, x);
  const sk::IkResult r = solver.solve(target, x);
  EXPECT_EQ(r.status, sk::IkStatus::kSuccess);
  EXPECT_EQ(r.iterations, 0);
  checkResult(r, target, x);
}

TEST_F(DifferentialIkTest, FromStraightArm) {
  const sk::DifferentialIkSolver solver(model_, options_);
  std::mt19937 rng(20);
  const int n = 1000;
  int ok = 0;
  for (int k = 0; k < n; ++k) {
    const sk::Pose target = sk::forwardKinematics(model_, randomConfig(rng));
    const sk::DofVector seed = sk::DofVector::Zero();
    const sk::IkResult r = solver.solve(target, seed);
    checkResult(r, target, seed);
    ok += r.success();
  }
  // Issue #3 target: >= 99.5 % from the straight arm.
  EXPECT_GE(ok, 995);
}

TEST_F(DifferentialIkTest, FromNearSeedAlwaysSucceeds) {
  const sk::DifferentialIkSolver solver(model_, options_);
  std::mt19937 rng(21);
  for (int k = 0; k < 1000; ++k) {
    const sk::DofVector answer = randomConfig(rng);
    const sk::Pose target = sk::forwardKinematics(model_, answer);
    const sk::DofVector seed = nearSeed(answer, rng);
    const sk::IkResult r = solver.solve(target, seed);
    checkResult(r, target, seed);
    EXPECT_TRUE(r.success()) << k << ": " << sk::toString(r.status) << " pos " << r.position_error << " ang "
                             << r.orientation_error;
  }
}

TEST_F(DifferentialIkTest, GivenSeedJacobianChangesNothing) {
  // The hybrid solver's last stage hands over the Jacobian it already has: the solve must be the same.
  const sk::DifferentialIkSolver solver(model_, options_);
  std::mt19937 rng(33);
  for (int k = 0; k < 50; ++k) {
    const sk::DofVector answer = randomConfig(rng);
    const sk::Pose target = sk::forwardKinematics(model_, answer);
    const sk::DofVector seed = nearSeed(answer, rng);
    sk::Pose tool;
    const sk::Jacobian jac = sk::toolJacobian(model_, seed, &tool);
    const sk::IkResult a = solver.solve(target, seed, options_.defaultWeights(), options_.max_iterations, 0.0);
    const sk::IkResult b =
        solver.solve(target, seed, options_.defaultWeights(), options_.max_iterations, 0.0, &jac, &tool);
    EXPECT_EQ(a.solution, b.solution) << k;
    EXPECT_EQ(a.iterations, b.iterations) << k;
    EXPECT_EQ(a.status, b.status) << k;
    // And it is used: a different Jacobian changes the first step (the solve still converges from there).
    const sk::Jacobian other = 1.2 * jac;
    const sk::IkResult c =
        solver.solve(target, seed, options_.defaultWeights(), options_.max_iterations, 0.0, &other, &tool);
    ASSERT_GE(a.path.size(), 2u);
    ASSERT_GE(c.path.size(), 2u);
    EXPECT_NE(a.path[1], c.path[1]) << k;
  }
}

TEST_F(DifferentialIkTest, ZeroWeightFreezesAxes) {
  const sk::DifferentialIkSolver solver(model_, options_);
  std::mt19937 rng(22);
  for (int k = 0; k < 50; ++k) {
    // Targets reachable with joints 1-2 and the feed at their seed values.
    sk::DofVector answer = randomConfig(rng);
    const sk::DofVector seed = nearSeed(answer, rng);
    answer[sk::kFeedIndex] = seed[sk::kFeedIndex];
    answer[1] = seed[1];
    answer[2] = seed[2];
    const sk::Pose target = sk::forwardKinematics(model_, answer);
    sk::DofVector wd = options_.defaultWeights();
    wd[sk::kFeedIndex] = 0.0;
    wd[1] = 0.0;
    wd[2] = 0.0;
    const sk::IkResult r = solver.solve(target, seed, wd);
    checkResult(r, target, seed);
    EXPECT_TRUE(r.success()) << sk::toString(r.status);
    for (const sk::DofVector& p : r.path) {
      EXPECT_EQ(p[sk::kFeedIndex], seed[sk::kFeedIndex]);
      EXPECT_EQ(p[1], seed[1]);
      EXPECT_EQ(p[2], seed[2]);
    }
  }
}

TEST_F(DifferentialIkTest, UnreachableTargetFailsWithinLimits) {
  const sk::DifferentialIkSolver solver(model_, options_);
  sk::Pose target = sk::Pose::Identity();
  target.translation() << 3.0, 0.5, 0.2;  // beyond arm + feed (~1.7 m)
  const sk::DofVector seed = sk::DofVector::Zero();
  const sk::IkResult r = solver.solve(target, seed);
  EXPECT_FALSE(r.success());
  EXPECT_TRUE(r.status == sk::IkStatus::kNoProgress || r.status == sk::IkStatus::kMaxIterations)
      << sk::toString(r.status);
  checkResult(r, target, seed);
  // It got as close as the arm reaches: fully fed.
  EXPECT_NEAR(r.solution[sk::kFeedIndex], model_.feed.upper, 1e-6);
}

TEST_F(DifferentialIkTest, InvalidInputs) {
  const sk::DifferentialIkSolver solver(model_, options_);
  const sk::Pose good = sk::forwardKinematics(model_, sk::DofVector::Constant(0.1));
  const sk::DofVector seed = sk::DofVector::Zero();
  sk::Pose nan_target = good;
  nan_target.translation().x() = NAN;
  EXPECT_EQ(solver.solve(nan_target, seed).status, sk::IkStatus::kInvalidInput);
  sk::Pose sheared = good;
  sheared.linear()(0, 1) += 0.01;
  EXPECT_EQ(solver.solve(sheared, seed).status, sk::IkStatus::kInvalidInput);
  sk::DofVector outside = seed;
  outside[4] = 31 * kDeg;
  EXPECT_EQ(solver.solve(good, outside).status, sk::IkStatus::kInvalidInput);
  outside = seed;
  outside[sk::kFeedIndex] = -0.001;
  EXPECT_EQ(solver.solve(good, outside).status, sk::IkStatus::kInvalidInput);
  sk::DofVector nan_seed = seed;
  nan_seed[3] = NAN;
  EXPECT_EQ(solver.solve(good, nan_seed).status, sk::IkStatus::kInvalidInput);
  sk::DofVector bad_w = options_.defaultWeights();
  bad_w[2] = -1;
  EXPECT_EQ(solver.solve(good, seed, bad_w).status, sk::IkStatus::kInvalidInput);
  const sk::IkResult r = solver.solve(nan_target, seed);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.solution, seed);
  EXPECT_FALSE(r.success());
}

TEST_F(DifferentialIkTest, IterationAndTimeBudgets) {
  std::mt19937 rng(23);
  const sk::Pose target = sk::forwardKinematics(model_, randomConfig(rng));
  sk::DifferentialIkOptions o = options_;
  o.max_iterations = 1;
  sk::IkResult r = sk::DifferentialIkSolver(model_, o).solve(target, sk::DofVector::Zero());
  EXPECT_EQ(r.status, sk::IkStatus::kMaxIterations);
  EXPECT_EQ(r.iterations, 1);
  o = options_;
  o.timeout = 1e-9;
  r = sk::DifferentialIkSolver(model_, o).solve(target, sk::DofVector::Zero());
  EXPECT_EQ(r.status, sk::IkStatus::kTimeout);
  o = options_;
  o.record_path = false;
  r = sk::DifferentialIkSolver(model_, o).solve(target, sk::DofVector::Zero());
  EXPECT_TRUE(r.path.empty());
  EXPECT_TRUE(r.success());
}

TEST_F(DifferentialIkTest, StepsRespectStepBounds) {
  // Eq. 3-13 bounds the commanded twist dx by step_pos_max and step_ang_max.  The first-order motion of every
  // iteration, J * (x_k+1 - x_k), is dx itself (pseudo-inverse) or a shrunk dx (damped, or cut at a limit), so its
  // norm never exceeds |(step_pos_max, step_ang_max)|.  The achieved translation adds the linearisation error.
  sk::DifferentialIkOptions o = options_;
  o.step_pos_max = 0.05;
  o.step_ang_max = 5 * kDeg;
  const sk::DifferentialIkSolver solver(model_, o);
  const double bound = std::hypot(o.step_pos_max, o.step_ang_max);
  std::mt19937 rng(24);
  for (int k = 0; k < 20; ++k) {
    const sk::Pose target = sk::forwardKinematics(model_, randomConfig(rng));
    const sk::IkResult r = solver.solve(target, sk::DofVector::Zero());
    EXPECT_TRUE(r.success());
    for (std::size_t i = 1; i < r.path.size(); ++i) {
      const sk::Twist predicted = sk::toolJacobian(model_, r.path[i - 1]) * (r.path[i] - r.path[i - 1]);
      EXPECT_LE(predicted.norm(), bound * (1 + 1e-9));
      const sk::Pose a = sk::forwardKinematics(model_, r.path[i - 1]);
      const sk::Pose b = sk::forwardKinematics(model_, r.path[i]);
      EXPECT_LE((a.translation() - b.translation()).norm(), 1.5 * o.step_pos_max);
    }
  }
}

TEST_F(DifferentialIkTest, StepBuildingBlocks) {
  const sk::DifferentialIkSolver solver(model_, options_);
  // Eq. 3-13: step_coef = max(theta / 20 deg, |t| / 200 mm, 1.1).
  sk::Twist e;
  e << 1.0, 0, 0, 0, 0, 0.1;  // 1 m -> coef 5
  EXPECT_TRUE(solver.stepTwist(e).isApprox(e / 5.0, 1e-15));
  e << 0.01, 0, 0, 0, 0, 40 * kDeg;  // 40 deg -> coef 2
  EXPECT_TRUE(solver.stepTwist(e).isApprox(e / 2.0, 1e-15));
  e << 0.001, 0, 0, 0, 0, 0.001;  // small -> coef 1.1
  EXPECT_TRUE(solver.stepTwist(e).isApprox(e / 1.1, 1e-15));
  // limitFraction keeps the direction: the first axis to hit its limit decides.
  sk::DofVector q = sk::DofVector::Zero(), step = sk::DofVector::Zero();
  q[3] = 20 * kDeg;
  step[3] = 20 * kDeg;   // would reach 40 deg: half of it fits
  step[5] = -60 * kDeg;  // would reach -60 deg: half of it fits too
  step[0] = 1.0;         // feed 0 -> 1 m: 0.5 fits
  EXPECT_NEAR(solver.limitFraction(q, step), 0.5, 1e-15);
  step[0] = 2.0;
  EXPECT_NEAR(solver.limitFraction(q, step), 0.25, 1e-15);
  EXPECT_NEAR(solver.limitFraction(q, step, 1), 0.5, 1e-15);  // feed not checked
  // weightedStep: a zero Jacobian column or a zero default weight gives a zero step on that axis.
  std::mt19937 rng(25);
  const sk::DofVector x = randomConfig(rng);
  sk::Jacobian jac = sk::toolJacobian(model_, x);
  jac.col(4).setZero();
  sk::DofVector wd = options_.defaultWeights();
  wd[7] = 0.0;
  e << 0.01, -0.02, 0.005, 0.01, 0.02, -0.01;
  const sk::DofVector s = solver.weightedStep(jac, e, x, wd);
  EXPECT_EQ(s[4], 0.0);
  EXPECT_EQ(s[7], 0.0);
  EXPECT_GT(s.norm(), 0.0);
}
