#include "snake_kinematics/hybrid_ik.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <utility>

namespace snake_kinematics {
namespace {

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
  if (!(std::isfinite(slide_tolerance_ratio) && slide_tolerance_ratio >= 0.0 && slide_tolerance_ratio < 1.0)) {
    throw IkOptionsError("HybridIkOptions.slide_tolerance_ratio must be in [0, 1)");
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
    : model_(model),
      options_((options.validate(), options)),
      weights_(model, options.ik),
      ftl_(model, options.ftl),
      spine_segments_(options.spine_joints / 2) {}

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
                                   const FtlNodes* seed_nodes,
                                   std::chrono::steady_clock::time_point deadline) const {
  // This attempt's budget: what is left of the solve's timeout (the monitor runs its own clock).
  DifferentialIkOptions o = options_.ik;
  if (o.timeout > 0.0) {
    o.timeout = std::max(1e-9, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
  }
  const int m = options_.spine_joints;
  const int ns = spine_segments_;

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

  for (int it = 0; !monitor.stop(it, err, &result); ++it) {
    const Twist dx = weights_.stepTwist(err);  // eq. 3-13

    // Eq. 3-44 in the 17-column layout: the virtual joint in column 0, joints 1 ... m zero.
    Jacobian reduced = jac;
    reduced.col(kFeedIndex) = virtualJointColumn(spine, nodes.u[ns - 1], tool);
    reduced.middleCols(1, m).setZero();

    // Algorithm 2 lines 9-16 on the reduced Jacobian: step[0] = W_v ds, step[m+1 ...] = W dq.
    const DofVector step = weights_.weightedStep(reduced, dx, x, default_weights);
    // Joints m+1 ... 16 stay inside their limits on every iterate (direction kept); the feed is limited by FTL.
    double alpha = weights_.limitFraction(x, step, m + 1);

    DofVector x_new;
    FtlNodes nodes_new;
    Pose tool_new;
    Jacobian jac_new;
    Twist err_new;
    double metric_new = 0.0;
    for (int b = 0;; ++b) {
      DofVector moved = x;
      moved.tail(kNumJoints - m) = (x + alpha * step).tail(kNumJoints - m).cwiseMax(lower.tail(kNumJoints - m))
                                       .cwiseMin(upper.tail(kNumJoints - m));
      // Algorithm 4 line 17: the spine part slides by W_v ds along the spine (FTL moves the feed and joints 1 ... m).
      const double slide = alpha * step[kFeedIndex];
      const FtlResult slid =
          ftl_.advance(spine, moved, slide, ns, &nodes, options_.slide_tolerance_ratio * std::abs(slide));
      if (slid.status == FtlStatus::kSpineEnd || slid.status == FtlStatus::kInvalidInput) {
        x_new = moved;  // cannot slide further this way: keep the spine part, move the rest
        nodes_new = nodes;
      } else {
        x_new = slid.solution;  // success, feed limit (clamped) or out of iterations: the best FTL reached
        nodes_new = slid.nodes;
      }
      jac_new = toolJacobian(model_, x_new, &tool_new);
      err_new = poseError(tool_new, target);
      metric_new = monitor.measure(err_new);
      if (metric_new <= metric || b >= o.max_backtracks) break;
      alpha *= 0.5;
    }
    x = x_new;
    nodes = nodes_new;
    tool = tool_new;
    jac = jac_new;
    err = err_new;
    metric = metric_new;
    if (o.record_path) result.path.push_back(x);
  }
  result.solution = x;
  return result;
}

}  // namespace snake_kinematics
