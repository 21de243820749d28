#include "snake_kinematics/hybrid_ik.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <utility>

namespace snake_kinematics {
namespace {

/// Seconds left until @p deadline, at least 1 ns (a budget of 0 would mean "no limit" to the monitor).
double secondsLeft(std::chrono::steady_clock::time_point deadline) {
  return std::max(1e-9, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
}

bool isRigid(const Pose& p) {
  if (!p.matrix().allFinite()) return false;
  const Eigen::Matrix3d& r = p.linear();
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 && r.determinant() > 0.0;
}

}  // namespace

void HybridIkOptions::validate() const {
  ik.validate();
  ftl.validate();
  if (spine_joints < 2 || spine_joints > kNumJoints - 2 || spine_joints % 2 != 0) {
    throw IkOptionsError("HybridIkOptions.spine_joints must be even and in [2, 14]");
  }
  if (!(std::isfinite(virtual_weight) && virtual_weight > 0.0)) {
    throw IkOptionsError("HybridIkOptions.virtual_weight must be > 0");
  }
  if (restarts < 0) throw IkOptionsError("HybridIkOptions.restarts must be >= 0");
  if (min_spine_joints < 0 || min_spine_joints > spine_joints || min_spine_joints % 2 != 0) {
    throw IkOptionsError("HybridIkOptions.min_spine_joints must be even and in [0, spine_joints]");
  }
  if (release_window < 1) throw IkOptionsError("HybridIkOptions.release_window must be >= 1");
  if (!(std::isfinite(release_ratio_near) && release_ratio_near > 0.0 && release_ratio_near < 1.0)) {
    throw IkOptionsError("HybridIkOptions.release_ratio_near must be in (0, 1)");
  }
  if (!(std::isfinite(release_share) && release_share >= 0.0 && release_share <= 1.0)) {
    throw IkOptionsError("HybridIkOptions.release_share must be in [0, 1]");
  }
  if (!(std::isfinite(release_ratio) && release_ratio > 0.0 && release_ratio < 1.0)) {
    throw IkOptionsError("HybridIkOptions.release_ratio must be in (0, 1)");
  }
}

DifferentialIkOptions HybridIkOptions::defaultIk() {
  DifferentialIkOptions o;
  o.singularity_threshold = 0.05;
  o.max_damping = 0.05;
  return o;
}

HybridIkOptions HybridIkOptions::withModelWeights(const ArmModel& model) {
  HybridIkOptions o;
  o.ik.joint_weights = model.defaultWeights().tail<kNumJoints>();
  return o;
}

HybridIkSolver::HybridIkSolver(const ArmModel& model, const HybridIkOptions& options)
    : model_(model), options_((options.validate(), options)), weights_(model, options.ik), ftl_(model, options.ftl) {}

Twist HybridIkSolver::virtualJointColumn(const CubicBSpline& spine, double u_node, const Pose& tool_pose) const {
  const TnbFrame f = spine.tnbFrame(u_node);
  // Eq. 3-41/3-43: sliding ds along the spine turns everything beyond the node by k ds about B through the centre
  // of curvature, so the tool point moves by T + k B x (p_tool - p_node) per metre of arc.
  const Eigen::Vector3d w = f.curvature * f.binormal;
  const Eigen::Vector3d v = f.tangent + w.cross(tool_pose.translation() - f.point);
  const Eigen::Matrix3d rt = tool_pose.linear().transpose();
  Twist column;
  column.head<3>() = rt * v;
  column.tail<3>() = rt * w;
  return column;
}

IkResult HybridIkSolver::solve(const CubicBSpline& spine, const Pose& target, const DofVector& seed,
                               const FtlNodes* seed_nodes) const {
  using Clock = std::chrono::steady_clock;
  const DifferentialIkOptions& o = options_.ik;
  const Clock::time_point deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.timeout));
  IkResult best = solveOnce(spine, target, seed, seed_nodes, deadline);
  if (best.status == IkStatus::kInvalidInput) return best;
  int total_iterations = best.iterations;
  // Restarts from other tails (joints m+1 ... 16) when the first attempt ends in a local minimum: first the straight
  // tail, then reproducible pseudo-random tails within half the joint range.  The spine part stays the seed's.
  std::mt19937 rng(12345);
  const int m = options_.spine_joints;
  for (int attempt = 1; attempt <= options_.restarts && !best.success(); ++attempt) {
    if (o.timeout > 0.0 && Clock::now() >= deadline) break;
    DofVector restart = seed;
    for (int i = m + 1; i < kNumDof; ++i) {
      const DhRow& row = model_.dh[i - 1];
      restart[i] = attempt == 1 ? std::clamp(0.0, row.lower, row.upper)
                                : std::uniform_real_distribution<double>(0.5 * row.lower, 0.5 * row.upper)(rng);
    }
    IkResult r = solveOnce(spine, target, restart, seed_nodes, deadline);
    total_iterations += r.iterations;
    const auto metric = [&](const IkResult& x) {
      return x.position_error / o.step_pos_max + x.orientation_error / o.step_ang_max;
    };
    const bool better = r.success() || metric(r) < metric(best);
    if (better) {
      if (o.record_path && !r.path.empty()) r.path.front() = seed;
      best = std::move(r);
    }
  }
  best.iterations = total_iterations;
  return best;
}

IkResult HybridIkSolver::solveOnce(const CubicBSpline& spine, const Pose& target, const DofVector& seed,
                                   const FtlNodes* seed_nodes, TimePoint deadline) const {
  const DifferentialIkOptions& o = options_.ik;
  int m = options_.spine_joints;
  int used = 0;
  std::vector<DofVector> path;
  DofVector x = seed;
  StageEnd stage_end;
  const FtlNodes* guess = seed_nodes;
  IkResult r;
  for (;;) {
    const bool may_release = m > options_.min_spine_joints;
    if (m > 0) {
      r = solveStage(spine, target, x, guess, deadline, m, o.max_iterations - used, may_release, &stage_end);
    } else {
      // Every joint released: Algorithm 2 on the whole arm, the feed a joint again, for what is left of the budget.
      const double timeout = o.timeout > 0.0 ? secondsLeft(deadline) : 0.0;
      // From the last stage's iterate, whose Jacobian and tool pose that stage left (x is that iterate).
      r = weights_.solve(target, x, o.defaultWeights(), o.max_iterations - used, timeout, &stage_end.jac,
                         &stage_end.tool);
    }
    if (r.status == IkStatus::kInvalidInput && used == 0) return r;  // the seed itself is unusable
    used += r.iterations;
    if (o.record_path) path.insert(path.end(), r.path.begin() + (path.empty() ? 0 : 1), r.path.end());
    r.spine_joints = m;
    const bool budget_left =
        used < o.max_iterations && (o.timeout <= 0.0 || std::chrono::steady_clock::now() < deadline);
    if (r.success() || !may_release || !budget_left || r.status == IkStatus::kInvalidInput) break;
    // Release: at least the two most distal spine joints, and down to the first spine joint that Algorithm 2's step
    // on the whole arm would move by more than release_share of its largest joint motion (releasing two at a time
    // would retry stages that cannot succeed either).  The nodes of the joints kept are the warm start.
    x = r.solution;
    guess = &stage_end.nodes;
    m = std::max(options_.min_spine_joints, releasedSpineJoints(target, x, m, stage_end.jac, stage_end.tool));
  }
  r.iterations = used;
  r.path = std::move(path);
  return r;
}

bool HybridIkSolver::nearLimit(const DofVector& x, int m) const {
  const double margin = options_.ik.theta_e;  // where eq. 3-17 starts to shrink a joint's weight
  for (int i = m + 1; i < kNumDof; ++i) {
    const DhRow& row = model_.dh[i - 1];
    if (x[i] - row.lower < margin || row.upper - x[i] < margin) return true;
  }
  return false;
}

int HybridIkSolver::releasedSpineJoints(const Pose& target, const DofVector& x, int m, const Jacobian& jac,
                                        const Pose& tool) const {
  const DofVector step =
      weights_.weightedStep(jac, weights_.stepTwist(poseError(tool, target)), x, options_.ik.defaultWeights());
  const double largest = step.tail<kNumJoints>().cwiseAbs().maxCoeff();
  int keep = m - 2;
  for (int i = 1; i <= keep; ++i) {
    if (std::abs(step[i]) > options_.release_share * largest) {
      keep = 2 * ((i - 1) / 2);  // whole segments below joint i stay on the spine
      break;
    }
  }
  return keep;
}

IkResult HybridIkSolver::solveStage(const CubicBSpline& spine, const Pose& target, const DofVector& seed,
                                    const FtlNodes* seed_nodes, TimePoint deadline, int m, int max_iterations,
                                    bool may_release, StageEnd* end) const {
  // This stage's budget: what is left of the solve's iterations and timeout (the monitor runs its own clock).
  DifferentialIkOptions o = options_.ik;
  o.max_iterations = std::max(0, max_iterations);
  if (o.timeout > 0.0) {
    o.timeout = secondsLeft(deadline);
  }
  const int ns = m / 2;

  IkResult result;
  result.solution = seed;
  if (!isRigid(target) || !seed.allFinite() || !model_.withinLimits(seed)) {
    result.status = IkStatus::kInvalidInput;
    return result;
  }
  FtlResult placed = ftl_.place(spine, seed, ns, seed_nodes);
  if (placed.status == FtlStatus::kSpineEnd || placed.status == FtlStatus::kInvalidInput) {
    result.status = IkStatus::kInvalidInput;
    return result;
  }
  DofVector x = placed.solution;
  FtlNodes nodes = placed.nodes;
  if (o.record_path) {
    result.path.reserve(o.max_iterations + 2);
    result.path.push_back(seed);
    result.path.push_back(x);
  }

  // W_d of the reduced problem: virtual joint in the feed slot, joints 1 ... m frozen (they follow the spine).
  DofVector default_weights = makeDof(options_.virtual_weight, o.joint_weights);
  default_weights.segment(1, m).setZero();
  const DofVector lower = model_.lowerLimits();
  const DofVector upper = model_.upperLimits();

  IkIterationMonitor monitor(o);
  Pose tool;
  Jacobian jac = toolJacobian(model_, x, &tool);
  Twist err = poseError(tool, target);
  double metric = monitor.measure(err);
  // Normalised errors of the last release_window + 1 iterates (ring), for the stage's convergence test.
  const int window = options_.release_window;
  std::vector<double> history(window + 1, metric);
  int limited_since = -1;      // last iteration whose step or iterate touched the tail's limits
  double node_per_feed = 1.0;  // d(arc of the tip node) / d(feed): 1 where the spine part keeps its shape

  for (int it = 0;; ++it) {
    if (monitor.stop(it, err, &result)) break;
    // Convergence test of a stage that may still release, only while the tail touches its limits: over the window
    // the normalised error must fall to release_ratio of its value or, while steps are still clipped to one unit, by
    // release_ratio per iteration.  Near the target (error below one step, where a Newton step should divide the
    // error several times) one iteration is the window, with release_ratio_near.
    const double last = history[it % (window + 1)];
    const double prev = it >= 1 ? history[(it + window) % (window + 1)] : last;  // iterate it - 1
    const double before = history[(it + 1) % (window + 1)];                      // iterate it - window
    const bool tail_limited = limited_since >= 0 && it - limited_since <= window;
    const bool slow_near = it >= 1 && prev < 1.0 && last > options_.release_ratio_near * prev;
    const bool slow_far =
        it >= window && last > std::max(options_.release_ratio * before, before - options_.release_ratio * window);
    if (may_release && tail_limited && (slow_near || slow_far)) {
      result.status = IkStatus::kNoProgress;  // not converging with m joints on the spine: the caller releases
      break;
    }
    const Twist dx = weights_.stepTwist(err);  // eq. 3-13

    // Eq. 3-44 in the 17-column layout: the virtual joint in column 0, joints 1 ... m zero.
    Jacobian reduced = jac;
    reduced.col(kFeedIndex) = virtualJointColumn(spine, nodes.u[ns - 1], tool);
    reduced.middleCols(1, m).setZero();

    // Algorithm 2 lines 9-16 on the reduced Jacobian: step[0] = W_v ds, step[m+1 ...] = W dq.
    const DofVector step = weights_.weightedStep(reduced, dx, x, default_weights);
    // Joints m+1 ... 16 stay inside their limits on every iterate (direction kept); the feed is limited by FTL.
    double alpha = weights_.limitFraction(x, step, m + 1);
    // A stage cannot reach its target when the tail runs into its limits: only then may it release (slow progress
    // far from the target, with the tail free, is not a reason to leave the spine).
    if (alpha < 1.0 || nearLimit(x, m)) limited_since = it;

    DofVector x_new;
    FtlNodes nodes_new;
    Pose tool_new;
    Jacobian jac_new;
    Twist err_new;
    double metric_new = 0.0;
    double feed_step = 0.0;
    bool worse_on_limits = false;
    for (int b = 0;; ++b) {
      DofVector moved = x;
      moved.tail(kNumJoints - m) = (x + alpha * step)
                                       .tail(kNumJoints - m)
                                       .cwiseMax(lower.tail(kNumJoints - m))
                                       .cwiseMin(upper.tail(kNumJoints - m));
      // Algorithm 4 line 17: the spine part slides by W_v ds along the spine.  One FTL pass at the feed that the
      // secant ratio (node arc per feed, measured on the last slide) predicts for that slide; a miss shows in the
      // next iterate's true pose and is corrected there.
      feed_step = alpha * step[kFeedIndex] / node_per_feed;
      moved[kFeedIndex] = std::clamp(x[kFeedIndex] + feed_step, lower[kFeedIndex], upper[kFeedIndex]);
      // The last nodes, shifted by the feed change (chord-length spine: du = ds), start the intersections.
      const FtlResult slid = ftl_.place(spine, moved, ns, &nodes, moved[kFeedIndex] - x[kFeedIndex]);
      if (slid.status == FtlStatus::kSpineEnd || slid.status == FtlStatus::kInvalidInput) {
        moved[kFeedIndex] = x[kFeedIndex];  // cannot slide this way: keep the spine part, move the rest
        x_new = moved;
        x_new.segment(1, m) = x.segment(1, m);
        nodes_new = nodes;
      } else {
        x_new = slid.solution;  // joints 1 ... m on the spine at the new feed (clamped to their limits)
        nodes_new = slid.nodes;
      }
      jac_new = toolJacobian(model_, x_new, &tool_new);
      err_new = poseError(tool_new, target);
      metric_new = monitor.measure(err_new);
      if (metric_new <= metric || b >= o.max_backtracks) break;
      // A tail that touches its limits and a step that makes the error worse: halving it would only creep along
      // the limits, so a stage that may still release ends here (HybridIkOptions::release_on_worse_step).
      if (options_.release_on_worse_step && may_release && limited_since == it) {
        worse_on_limits = true;
        break;
      }
      alpha *= 0.5;
    }
    if (worse_on_limits) {
      result.status = IkStatus::kNoProgress;  // the caller releases from the current (better) iterate
      break;
    }
    const double fed = x_new[kFeedIndex] - x[kFeedIndex];
    if (std::abs(fed) > 1e-6) {
      // Secant update of the node's arc per unit feed, from the tip node's motion along the spine's tangent.
      Eigen::Vector3d d0[2];
      spine.derivatives(nodes.u[ns - 1], 1, d0);
      const double arc = d0[1].normalized().dot(spine.point(nodes_new.u[ns - 1]) - d0[0]);
      node_per_feed = std::clamp(arc / fed, 0.25, 4.0);
    }
    x = x_new;
    nodes = nodes_new;
    tool = tool_new;
    jac = jac_new;
    err = err_new;
    metric = metric_new;
    history[(it + 1) % (window + 1)] = metric;
    if (o.record_path) result.path.push_back(x);
  }
  result.solution = x;
  end->nodes = nodes;
  end->jac = jac;
  end->tool = tool;
  return result;
}

}  // namespace snake_kinematics
