/**
 * @file hybrid_ik.h
 * @brief Hybrid IK of the snake arm: thesis section 3.4.3, Algorithm 4 (SPEC section 5).
 *
 * Joints 1 ... m (m even) follow a spine by FTL (ftl.h); that part acts as one virtual joint sliding along the spine.
 * Its differential motion is a rotation about the curvature axis B of the spine's Frenet frame at the node of joint
 * m + 1 (eq. 3-36 ... 3-43): for an arc-length step ds, the tool moves with v = (T + k B x (p_tool - p_node)) ds and
 * turns by w = k B ds (both expressed in the tool frame here, like toolJacobian()).  The reduced Jacobian of
 * eq. 3-44, [J_v, J_(m+1) ... J_16], is solved exactly as in Algorithm 2, with the differential solver's own pieces
 * (DifferentialIkSolver::stepTwist(), weightedStep(), limitFraction() and IkIterationMonitor); then
 * Algorithm 3 moves the spine part by W_v ds and joints m+1 ... 16 change by W dq (eq. 3-16).  The slide is one FTL
 * pass (FtlSolver::place()) at the feed that a secant ratio predicts for it (the tip node's arc per unit feed,
 * measured on the previous slide; 1 at the start, exact while the spine part keeps its shape) instead of
 * Algorithm 3's feed iteration to the exact slide: the slide need not be exact, since the next iteration starts
 * from the true pose, and one pass per iteration is what makes the solver fast.
 *
 * The virtual joint's coordinate, for its limit weight and in the weight vector, is the feed (index 0 of the
 * DofVector): sliding the spine part by ds moves the base by about ds, so the feed's limits and feed_margin bound it.
 * Implementation note: the reduced Jacobian is kept in the 17-column layout with zero columns for joints 1 ... m, so
 * J J^T (and every solve) is exactly that of the 6 x (17 - m) matrix of eq. 3-44 while staying fixed-size.
 *
 * Differences from the thesis, each to keep the API's guarantees: joints m+1 ... 16 keep their limits on every
 * iterate by scaling the step (as the differential solver does); a step that makes the error worse is halved up to
 * max_backtracks times; stagnation ends an attempt as kNoProgress, after which up to `restarts` further attempts
 * start from other tails (HybridIkOptions::restarts).
 *
 * Spine release (our addition, HybridIkOptions::min_spine_joints): Algorithm 4 reaches only targets that the tail
 * joints can reach while joints 1 ... m lie on the given spine.  When a stage stops converging (its error does not
 * fall fast enough over release_window iterations, or over one iteration near the target), while the tail touches its
 * limits (or a step made the error worse there: release_on_worse_step), spine joints are released (the two most
 * distal ones, and down to the first one that a whole-arm step would move much: release_share) and the solve goes
 * on from the current iterate, down to min_spine_joints; a stage with m = 0 is Algorithm 2 on the whole arm.
 * IkResult::spine_joints reports how many joints stayed on the spine.  With min_spine_joints = spine_joints the
 * solver is the thesis's Algorithm 4 alone (use it when the spine threads an obstacle and leaving it is not allowed).
 */
#ifndef SNAKE_KINEMATICS_HYBRID_IK_H
#define SNAKE_KINEMATICS_HYBRID_IK_H

#include <chrono>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/bspline.h"
#include "snake_kinematics/differential_ik.h"
#include "snake_kinematics/ftl.h"
#include "snake_kinematics/kinematics.h"

namespace snake_kinematics {

/// @brief Parameters of Algorithm 4.
struct HybridIkOptions {
  /// Tolerances, step limits, damping, limit ramps, iteration/time budget and the weights of joints m+1 ... 16
  /// (joint_weights; feed_weight is not used: the feed follows the spine).  Defaults: defaultIk().
  DifferentialIkOptions ik = defaultIk();
  FtlOptions ftl;                ///< Algorithm 3 parameters used for the spine part
  int spine_joints = 8;          ///< m: joints 1 ... m follow the spine (even, 2 ... 14); the real arm uses 8
  double virtual_weight = 75.0;  ///< W_v of the virtual joint (the real arm uses 75)
  /// Further attempts when one ends without success (NO_PROGRESS / MAX_ITERATIONS): the straight tail, then
  /// reproducible pseudo-random tails in half the joint range (joints m+1 ... 16; the spine part and the feed stay
  /// the seed's).  The best attempt is returned; iterations count all attempts; the timeout covers all of them.
  /// Measured on bench_ik-style near seeds: 3 of 4 failures of a single attempt were local minima that a restart
  /// solves.  0 = one attempt (the thesis).
  int restarts = 4;
  /// Spine release floor (even, 0 ... spine_joints; see the file comment).  0: the arm may leave the spine entirely
  /// when the target needs it; spine_joints: never released (the thesis).
  int min_spine_joints = 0;
  /// A stage that may still release must bring its normalised error below release_ratio times the value it had
  /// release_window iterations before, else it ends and releases two joints.  Ignored when no release is left.
  int release_window = 2;
  double release_ratio = 0.5;  ///< see release_window (0, 1)
  /// Near the target (normalised error below one step) a stage must divide its error by 1 / release_ratio_near
  /// every iteration.  Lower releases sooner (faster, but more often where the spine would have held): measured on
  /// 200 hybrid-reachable targets from a straight tail on a straight / curved spine, 0.5 kept the whole spine part
  /// in 86 / 93 %, 0.8 in 90 / 96 %, 0.95 in 92 / 99 %, with bench_ik-style near-seed medians of 40, 46 and 48 us
  /// (CPU time, this machine).
  double release_ratio_near = 0.8;
  /// A release frees at least two joints, and every spine joint from the first one that Algorithm 2's step on the
  /// whole arm moves by more than release_share of its largest joint motion (whole segments; 1: two at a time).
  double release_share = 0.2;
  /// A stage that may release also ends at once when its step, with the tail touching its limits, makes the error
  /// worse (instead of halving it up to max_backtracks times).  Measured on bench_ik's near seeds: 99 % of the
  /// backtracks happened in such iterations of stages that released afterwards; ending there cuts the median total
  /// (spine included) from 33.7 to 29.5 us while the whole spine part is kept in 437 instead of 444 of 1,000 solves.
  bool release_on_worse_step = true;

  /**
   * @brief The differential defaults with singularity_threshold = max_damping = 0.05 (instead of 0.15).
   *
   * The reduced Jacobian has 17 - m columns, so its smallest singular value is lower than the full arm's at equally
   * good configurations; with 0.15 nearly every step was damped (measured on 500 reachable targets from the straight
   * arm: 15.8 iterations on average against 6.2 with 0.05, same success).
   */
  static DifferentialIkOptions defaultIk();
  /// @brief Throws IkOptionsError (or FtlError) naming the first invalid field.
  void validate() const;
  /// @brief Defaults with the joint weights of @p model (arm.yaml).
  static HybridIkOptions withModelWeights(const ArmModel& model);
};

/**
 * @brief Hybrid FTL + differential IK solver (Algorithm 4).  Thread-safe (const, stateless between calls).
 *
 * Targets are tool0 poses in the mount frame; the spine is in the mount frame as well (ftl.h).
 */
class HybridIkSolver {
 public:
  /**
   * @param model arm model (copied)
   * @param options parameters (validated here)
   * @throws IkOptionsError / FtlError when an option is invalid or the arm lacks the FTL geometry
   */
  explicit HybridIkSolver(const ArmModel& model, const HybridIkOptions& options = HybridIkOptions());

  /**
   * @brief Solves for @p target.  Joints 1 ... m of @p seed are first placed on the spine at the seed's feed
   *        (FtlSolver::place()); joints m+1 ... 16 start from the seed.
   * @param spine spine in the mount frame; it must extend beyond the seed's spine part by the slide needed
   * @param target desired tool0 pose in the mount frame
   * @param seed start configuration within the limits
   * @param seed_nodes optional spine parameters of the seed's base and nodes (warm start, e.g. from
   *        spineFromConfiguration(); nullptr: found by projection)
   * @return typed result as the differential solver's; kInvalidInput also when the seed's spine part cannot be
   *         placed on the spine; path holds the seed and every iterate when options.ik.record_path
   */
  IkResult solve(const CubicBSpline& spine, const Pose& target, const DofVector& seed,
                 const FtlNodes* seed_nodes = nullptr) const;

  /**
   * @brief The virtual joint's Jacobian column J_v (eq. 3-43) in the tool frame.
   * @param spine spine in the mount frame
   * @param u_node spine parameter of the node of joint m + 1
   * @param tool_pose tool0 pose in the mount frame
   */
  Twist virtualJointColumn(const CubicBSpline& spine, double u_node, const Pose& tool_pose) const;

  /// @brief The options in use.
  const HybridIkOptions& options() const { return options_; }
  /// @brief The FTL solver used for the spine part.
  const FtlSolver& ftl() const { return ftl_; }

 private:
  using TimePoint = std::chrono::steady_clock::time_point;
  /// One attempt from seed: Algorithm 4 with spine_joints, then the release stages; until deadline (used only when
  /// options.ik.timeout > 0).
  IkResult solveOnce(const CubicBSpline& spine, const Pose& target, const DofVector& seed, const FtlNodes* seed_nodes,
                     TimePoint deadline) const;
  /// True when one of joints m+1 ... 16 is within theta_e of a limit.
  bool nearLimit(const DofVector& x, int m) const;
  /// How many spine joints stay on the spine after a release from m at x (see HybridIkOptions::release_share).
  int releasedSpineJoints(const Pose& target, const DofVector& x, int m, const Jacobian& jac, const Pose& tool) const;
  /// Where a stage ended: the spine parameters of its last iterate's nodes, and that iterate's Jacobian and pose.
  struct StageEnd {
    FtlNodes nodes;
    Jacobian jac;
    Pose tool;
  };
  /// One stage of Algorithm 4 with m joints on the spine and at most max_iterations iterations; may_release enables
  /// the stage's convergence test.  *end receives the last iterate's nodes, Jacobian and tool pose.
  IkResult solveStage(const CubicBSpline& spine, const Pose& target, const DofVector& seed, const FtlNodes* seed_nodes,
                      TimePoint deadline, int m, int max_iterations, bool may_release, StageEnd* end) const;

  ArmModel model_;
  HybridIkOptions options_;
  DifferentialIkSolver weights_;  ///< Algorithm 2's pieces (step, weights, limits) with the hybrid's options
  FtlSolver ftl_;
};

}  // namespace snake_kinematics

#endif  // SNAKE_KINEMATICS_HYBRID_IK_H
