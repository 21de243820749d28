#include "snake_kinematics/differential_ik.h"

#include <algorithm>
#include <limits>

namespace snake_kinematics {
namespace {

constexpr int kWeightPasses = 4;

void requirePositive(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0.0)) {
    throw IkOptionsError(std::string("DifferentialIkOptions.") + name + " must be > 0");
  }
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
    case IkStatus::kSuccess: return "SUCCESS";
    case IkStatus::kMaxIterations: return "MAX_ITERATIONS";
    case IkStatus::kTimeout: return "TIMEOUT";
    case IkStatus::kNoProgress: return "NO_PROGRESS";
    case IkStatus::kInvalidInput: return "INVALID_INPUT";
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

Twist DifferentialIkSolver::stepTwist(const Twist& error) const {
  // Eq. 3-13: bound the step to the region where the Jacobian is valid.
  const double step_coef = std::max({error.tail<3>().norm() / options_.step_ang_max,
                                     error.head<3>().norm() / options_.step_pos_max, options_.step_coef_min});
  return error / step_coef;
}

DofVector DifferentialIkSolver::weightedStep(const Jacobian& jac, const Twist& dx, const DofVector& q,
                                             const DofVector& default_weights) const {
  const double s = options_.singularity_threshold, lambda = options_.max_damping;
  // Lines 9-13 on J W_d, then GetWeight and the re-solve with J' = J W (lines 14-16).
  const DofVector dq0 = weightedDampedPseudoInverseSolve<kNumDof>(jac, default_weights, dx, s, lambda);
  DofVector w = limitWeights(q, default_weights.cwiseProduct(dq0), default_weights);
  // No axis inside its limit ramp: the re-solve would repeat dq0 exactly (and the passes below would stop at once).
  if (w == default_weights) return w.cwiseProduct(dq0);
  DofVector dq = weightedDampedPseudoInverseSolve<kNumDof>(jac, w, dx, s, lambda);
  // The re-solve can reverse an axis that GetWeight saw moving away from its limit; weigh such an axis for its new
  // direction too (weights only ever decrease, so this settles in a few passes).  Without it an axis resting on a
  // limit can block every step.
  for (int pass = 0; pass < kWeightPasses; ++pass) {
    const DofVector w_new = w.cwiseMin(limitWeights(q, w.cwiseProduct(dq), default_weights));
    if (w_new == w) break;
    w = w_new;
    dq = weightedDampedPseudoInverseSolve<kNumDof>(jac, w, dx, s, lambda);
  }
  return w.cwiseProduct(dq);  // eq. 3-16: q += W dq'
}

double DifferentialIkSolver::limitFraction(const DofVector& q, const DofVector& step, int first) const {
  // The direction is kept, never clamped per axis.
  double alpha = 1.0;
  for (int i = first; i < kNumDof; ++i) {
    if (step[i] > 0.0) alpha = std::min(alpha, (upper_[i] - q[i]) / step[i]);
    if (step[i] < 0.0) alpha = std::min(alpha, (lower_[i] - q[i]) / step[i]);
  }
  return std::max(alpha, 0.0);
}

IkResult DifferentialIkSolver::solve(const Pose& target, const DofVector& seed) const {
  return solve(target, seed, options_.defaultWeights());
}

IkResult DifferentialIkSolver::solve(const Pose& target, const DofVector& seed,
                                     const DofVector& default_weights) const {
  return solve(target, seed, default_weights, options_.max_iterations, options_.timeout);
}

IkResult DifferentialIkSolver::solve(const Pose& target, const DofVector& seed, const DofVector& default_weights,
                                     int max_iterations, double timeout, const Jacobian* seed_jacobian,
                                     const Pose* seed_tool) const {
  DifferentialIkOptions budget = options_;  // the monitor keeps a reference: it must outlive the loop
  budget.max_iterations = std::max(0, std::min(max_iterations, options_.max_iterations));
  budget.timeout = timeout;
  IkIterationMonitor monitor(budget);
  IkResult result;
  result.solution = seed;
  if (!isRigid(target) || !seed.allFinite() || !model_.withinLimits(seed) || !default_weights.allFinite() ||
      (default_weights.array() < 0.0).any()) {
    result.status = IkStatus::kInvalidInput;
    return result;
  }
  const bool record = options_.record_path;
  if (record) {
    result.path.reserve(budget.max_iterations + 1);
    result.path.push_back(seed);
  }

  DofVector x = seed;
  Pose tool;
  Jacobian jac;
  if (seed_jacobian && seed_tool) {
    jac = *seed_jacobian;
    tool = *seed_tool;
  } else {
    jac = toolJacobian(model_, x, &tool);
  }
  Twist err = poseError(tool, target);
  double metric = monitor.measure(err);

  for (int it = 0; !monitor.stop(it, err, &result); ++it) {
    const DofVector step = weightedStep(jac, stepTwist(err), x, default_weights);
    double alpha = limitFraction(x, step);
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
      metric_new = monitor.measure(err_new);
      if (metric_new <= metric || b >= options_.max_backtracks) break;
      alpha *= 0.5;
    }
    x = x_new;
    tool = tool_new;
    jac = jac_new;
    err = err_new;
    metric = metric_new;
    if (record) result.path.push_back(x);
  }
  result.solution = x;
  return result;
}

IkIterationMonitor::IkIterationMonitor(const DifferentialIkOptions& options)
    : options_(options),
      deadline_(std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                       std::chrono::duration<double>(options.timeout))) {}

double IkIterationMonitor::measure(const Twist& error) const {
  return error.head<3>().norm() / options_.step_pos_max + error.tail<3>().norm() / options_.step_ang_max;
}

bool IkIterationMonitor::stop(int iteration, const Twist& error, IkResult* result) {
  const double metric = measure(error);
  if (iteration == 0 || metric < best_ * (1.0 - 1e-3)) {
    best_ = metric;
    since_best_ = 0;
  } else {
    ++since_best_;
  }
  result->iterations = iteration;
  result->position_error = error.head<3>().norm();
  result->orientation_error = error.tail<3>().norm();
  if (result->position_error <= options_.position_tolerance &&
      result->orientation_error <= options_.orientation_tolerance) {
    result->status = IkStatus::kSuccess;
  } else if (iteration >= options_.max_iterations) {
    result->status = IkStatus::kMaxIterations;
  } else if (options_.timeout > 0.0 && std::chrono::steady_clock::now() >= deadline_) {
    result->status = IkStatus::kTimeout;
  } else if (since_best_ >= options_.stall_iterations) {
    result->status = IkStatus::kNoProgress;
  } else {
    return false;
  }
  return true;
}

}  // namespace snake_kinematics
