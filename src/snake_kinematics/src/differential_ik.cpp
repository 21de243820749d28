#include "snake_kinematics/differential_ik.h"

#include <algorithm>
#include <chrono>
#include <limits>

namespace snake_kinematics {
namespace {

constexpr int kWeightPasses = 4;

void requirePositive(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0.0)) throw IkOptionsError(std::string("DifferentialIkOptions.") + name + " must be > 0");
}

void requireNonNegative(double v, const char* name) {
  if (!(std::isfinite(v) && v >= 0.0)) {
    throw IkOptionsError(std::string("DifferentialIkOptions.") + name + " must be finite and >= 0");
  }
}

bool isRigid(const Pose& p) {
  if (!p.matrix().allFinite()) return false;
  const Eigen::Matrix3d& r = p.linear();
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 && r.determinant() > 0.0;
}

}  // namespace

const char* toString(IkStatus status) {
  switch (status) {
    case IkStatus::kSuccess:
      return "SUCCESS";
    case IkStatus::kMaxIterations:
      return "MAX_ITERATIONS";
    case IkStatus::kTimeout:
      return "TIMEOUT";
    case IkStatus::kNoProgress:
      return "NO_PROGRESS";
    case IkStatus::kInvalidInput:
      return "INVALID_INPUT";
  }
  return "UNKNOWN";
}

void DifferentialIkOptions::validate() const {
  requirePositive(position_tolerance, "position_tolerance");
  requirePositive(orientation_tolerance, "orientation_tolerance");
  requirePositive(step_ang_max, "step_ang_max");
  requirePositive(step_pos_max, "step_pos_max");
  if (!(std::isfinite(step_coef_min) && step_coef_min >= 1.0)) {
    // Below 1 a step would overshoot the linearised target (thesis Fig. 3.14: no convergence below 0.5).
    throw IkOptionsError("DifferentialIkOptions.step_coef_min must be >= 1");
  }
  requirePositive(theta_e, "theta_e");
  requirePositive(feed_margin, "feed_margin");
  if (max_iterations < 1) throw IkOptionsError("DifferentialIkOptions.max_iterations must be >= 1");
  requirePositive(singularity_threshold, "singularity_threshold");
  requirePositive(max_damping, "max_damping");
  requireNonNegative(feed_weight, "feed_weight");
  for (int i = 0; i < kNumJoints; ++i) {
    if (!(std::isfinite(joint_weights[i]) && joint_weights[i] >= 0.0)) {
      throw IkOptionsError("DifferentialIkOptions.joint_weights[" + std::to_string(i) + "] must be finite and >= 0");
    }
  }
  if (feed_weight == 0.0 && joint_weights.isZero()) throw IkOptionsError("DifferentialIkOptions: every weight is 0");
  if (max_backtracks < 0) throw IkOptionsError("DifferentialIkOptions.max_backtracks must be >= 0");
  if (stall_iterations < 1) throw IkOptionsError("DifferentialIkOptions.stall_iterations must be >= 1");
  requireNonNegative(timeout, "timeout");
}

DifferentialIkOptions DifferentialIkOptions::withModelWeights(const ArmModel& model) {
  DifferentialIkOptions o;
  const DofVector w = model.defaultWeights();
  o.feed_weight = w[kFeedIndex];
  o.joint_weights = w.tail<kNumJoints>();
  return o;
}

DofVector DifferentialIkOptions::defaultWeights() const { return makeDof(feed_weight, joint_weights); }

DifferentialIkSolver::DifferentialIkSolver(const ArmModel& model, const DifferentialIkOptions& options)
    : model_(model), options_(options), lower_(model.lowerLimits()), upper_(model.upperLimits()) {
  options_.validate();
  ramp_.setConstant(options_.theta_e);
  ramp_[kFeedIndex] = options_.feed_margin;
}

DofVector DifferentialIkSolver::limitWeights(const DofVector& q, const DofVector& dq,
                                             const DofVector& default_weights) const {
  DofVector w = default_weights;
  for (int i = 0; i < kNumDof; ++i) {
    if (dq[i] == 0.0) continue;
    // Room left towards the limit this axis moves to; eq. 3-17 with theta_lim - |theta| generalised to both signs.
    const double room = dq[i] > 0.0 ? upper_[i] - q[i] : q[i] - lower_[i];
    w[i] *= std::clamp(room / ramp_[i], 0.0, 1.0);
  }
  return w;
}

IkResult DifferentialIkSolver::solve(const Pose& target, const DofVector& seed) const {
  return solve(target, seed, options_.defaultWeights());
}

IkResult DifferentialIkSolver::solve(const Pose& target, const DofVector& seed,
                                     const DofVector& default_weights) const {
  using Clock = std::chrono::steady_clock;
  const DifferentialIkOptions& o = options_;
  const Clock::time_point deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.timeout));

  IkResult result;
  result.solution = seed;
  if (!isRigid(target) || !seed.allFinite() || !model_.withinLimits(seed) || !default_weights.allFinite() ||
      (default_weights.array() < 0.0).any()) {
    result.status = IkStatus::kInvalidInput;
    return result;
  }
  if (o.record_path) {
    result.path.reserve(o.max_iterations + 1);
    result.path.push_back(seed);
  }

  // Normalised error used for backtracking and stagnation: each term is 1 at one full step.
  const auto measure = [&](const Twist& e) {
    return e.head<3>().norm() / o.step_pos_max + e.tail<3>().norm() / o.step_ang_max;
  };

  DofVector x = seed;
  Pose tool;
  Jacobian jac = toolJacobian(model_, x, &tool);
  Twist err = poseError(tool, target);
  double metric = measure(err);
  double best_metric = metric;
  int since_best = 0;

  for (int it = 0;; ++it) {
    result.iterations = it;
    result.position_error = err.head<3>().norm();
    result.orientation_error = err.tail<3>().norm();
    if (result.position_error <= o.position_tolerance && result.orientation_error <= o.orientation_tolerance) {
      result.status = IkStatus::kSuccess;
      break;
    }
    if (it >= o.max_iterations) {
      result.status = IkStatus::kMaxIterations;
      break;
    }
    if (o.timeout > 0.0 && Clock::now() >= deadline) {
      result.status = IkStatus::kTimeout;
      break;
    }
    if (since_best >= o.stall_iterations) {
      result.status = IkStatus::kNoProgress;
      break;
    }

    // Eq. 3-13: bound the step to the region where the Jacobian is valid.
    const double step_coef = std::max({result.orientation_error / o.step_ang_max,
                                       result.position_error / o.step_pos_max, o.step_coef_min});
    const Twist dx = err / step_coef;

    // Lines 9-13 on J W_d, then GetWeight and the re-solve with J' = J W (lines 14-16).
    const Jacobian jw_default = jac * default_weights.asDiagonal();
    const DofVector dq0 = dampedPseudoInverseSolve(jw_default, dx, o.singularity_threshold, o.max_damping);
    DofVector w = limitWeights(x, default_weights.cwiseProduct(dq0), default_weights);
    Jacobian jw = jac * w.asDiagonal();
    DofVector dq = dampedPseudoInverseSolve(jw, dx, o.singularity_threshold, o.max_damping);
    // The re-solve can reverse an axis that GetWeight saw moving away from its limit; weigh such an axis for its new
    // direction too (weights only ever decrease, so this settles in a few passes).  Without it an axis resting on a
    // limit can block every step.
    for (int pass = 0; pass < kWeightPasses; ++pass) {
      const DofVector w_new = w.cwiseMin(limitWeights(x, w.cwiseProduct(dq), default_weights));
      if (w_new == w) break;
      w = w_new;
      jw = jac * w.asDiagonal();
      dq = dampedPseudoInverseSolve(jw, dx, o.singularity_threshold, o.max_damping);
    }
    const DofVector step = w.cwiseProduct(dq);  // eq. 3-16: q += W dq'

    // Largest fraction of the step that keeps every axis inside its limits (the direction is kept, never clamped).
    double alpha = 1.0;
    for (int i = 0; i < kNumDof; ++i) {
      if (step[i] > 0.0) alpha = std::min(alpha, (upper_[i] - x[i]) / step[i]);
      if (step[i] < 0.0) alpha = std::min(alpha, (lower_[i] - x[i]) / step[i]);
    }
    alpha = std::max(alpha, 0.0);

    DofVector x_new;
    Pose tool_new;
    Jacobian jac_new;
    Twist err_new;
    double metric_new = 0.0;
    for (int b = 0;; ++b) {
      // Rounding can leave x + alpha * step an ulp outside; the limits are hard, so project that ulp away.
      x_new = (x + alpha * step).cwiseMax(lower_).cwiseMin(upper_);
      jac_new = toolJacobian(model_, x_new, &tool_new);
      err_new = poseError(tool_new, target);
      metric_new = measure(err_new);
      if (metric_new <= metric || b >= o.max_backtracks) break;
      alpha *= 0.5;
    }
    x = x_new;
    tool = tool_new;
    jac = jac_new;
    err = err_new;
    metric = metric_new;
    if (o.record_path) result.path.push_back(x);
    if (metric < best_metric * (1.0 - 1e-3)) {
      best_metric = metric;
      since_best = 0;
    } else {
      ++since_best;
    }
  }
  result.solution = x;
  return result;
}

}  // namespace snake_kinematics
