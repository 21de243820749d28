/**
 * @file differential_ik.h
 * @brief Weighted / damped differential IK of the snake arm: thesis section 3.4.1, Algorithms 1-2 (SPEC section 5).
 *
 * One iteration (Algorithm 2, with the changes listed below):
 *  1. e = poseError(F_now, F_exp) = [t; theta n] in the tool frame; stop when |t| <= position_tolerance and
 *     theta <= orientation_tolerance.
 *  2. step_coef = max(theta / step_ang_max, |t| / step_pos_max, step_coef_min) (eq. 3-13), dx = e / step_coef.
 *  3. dq = J+ dx when sigma_min(J) > s, else damped least squares dq = J^T (J J^T + lambda^2 I)^-1 dx.
 *  4. W = GetWeight(q, dq) (eq. 3-17), J' = J W, re-solve step 3 with J' -> dq', q += W dq' (eq. 3-16).
 *
 * Changes against the thesis, each to make the guarantees of the API hold:
 *  - The first solve (step 3) already uses J W_d (default weights), so the directions that GetWeight tests are those
 *    of the prioritised motion (with a feed weight of 200 the unweighted directions differ a lot).
 *  - Eq. 3-17 is applied as w_i = w_di * min(1, r_i / theta_e), r_i = distance to the limit the joint moves towards.
 *    For symmetric limits and theta_i * dtheta_i > 0 this is the thesis formula wherever it is <= w_di; the literal
 *    formula would jump to 1.73 w_di just past |theta_i| = theta_e, against w in [0, 1] of eq. 3-15.  The feed uses
 *    the same rule with feed_margin (m) in place of theta_e.
 *  - The damping is continuous at the switch: lambda^2 = lambda_max^2 (1 - (sigma_min / s)^2) below s (Chiaverini).
 *  - Hard limit guarantee: the step W dq' is scaled uniformly (direction kept) so that no joint leaves its limits.
 *    Together with the weights this means limits hold on EVERY path point without clamping.
 *  - Backtracking: a step that increases the normalised error is halved (up to max_backtracks times).
 *  - After the re-solve, an axis that now moves towards a limit is weighed for that direction too (weights only
 *    decrease; at most a few passes).  Otherwise an axis resting on a limit can block every step.
 *  - Stagnation is reported as NO_PROGRESS instead of running to max_iterations.
 */
#ifndef SNAKE_KINEMATICS_DIFFERENTIAL_IK_H
#define SNAKE_KINEMATICS_DIFFERENTIAL_IK_H

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/kinematics.h"

namespace snake_kinematics {

/// @brief Outcome of an IK solve.
enum class IkStatus {
  kSuccess,        ///< both tolerances met, all limits held
  kMaxIterations,  ///< max_iterations reached
  kTimeout,        ///< the wall-clock budget ran out
  kNoProgress,     ///< the error stopped decreasing (local minimum, limits or singularity)
  kInvalidInput,   ///< non-finite / non-rigid target, seed outside the limits or wrong weights
};

/// @brief Upper-case name of a status ("SUCCESS", "MAX_ITERATIONS", ...).
const char* toString(IkStatus status);

/// @brief Thrown by DifferentialIkOptions::validate(); what() names the offending field.
class IkOptionsError : public std::invalid_argument {
 public:
  explicit IkOptionsError(const std::string& what) : std::invalid_argument(what) {}
};

/// @brief Parameters of Algorithm 2.  Defaults are the thesis values (SPEC section 5).
struct DifferentialIkOptions {
  double position_tolerance = 0.05e-3;                 ///< m
  double orientation_tolerance = 0.05 * M_PI / 180.0;  ///< rad
  double step_ang_max = 20.0 * M_PI / 180.0;           ///< rad, largest tool rotation per step
  double step_pos_max = 0.200;                         ///< m, largest tool translation per step
  double step_coef_min = 1.1;                          ///< step_coef_def of eq. 3-13 (>= 1)
  double theta_e = 11.0 * M_PI / 180.0;                ///< rad, weight ramp width of eq. 3-17
  double feed_margin = 0.050;                          ///< m, the feed's theta_e
  int max_iterations = 200;                            ///< iterations per solve
  double singularity_threshold = 0.15;                 ///< s: pseudo-inverse when sigma_min > s (SI units)
  double max_damping = 0.15;                           ///< lambda_max of the damped least squares
  double feed_weight = 200.0;                          ///< default weight of the feed
  JointVector joint_weights = JointVector::Ones();     ///< default weights W_d of the joints (0 freezes)
  int max_backtracks = 4;                              ///< step halvings when the error grows (0 = off)
  int stall_iterations = 25;                           ///< NO_PROGRESS after this many without improvement
  double timeout = 0.0;                                ///< s, wall clock per solve (0 = no limit)
  bool record_path = true;                             ///< keep every iterate in IkResult::path

  /// @brief Throws IkOptionsError naming the first invalid field.
  void validate() const;
  /// @brief The defaults with the feed and joint weights of @p model (arm.yaml).
  static DifferentialIkOptions withModelWeights(const ArmModel& model);
  /// @brief Default weights as a DofVector (feed first).
  DofVector defaultWeights() const;
};

/// @brief Result of a solve.
struct IkResult {
  IkStatus status = IkStatus::kInvalidInput;  ///< outcome
  DofVector solution = DofVector::Zero();     ///< last iterate (the answer when status is kSuccess)
  int iterations = 0;                         ///< iterations performed
  double position_error = 0.0;                ///< m, at the last iterate
  double orientation_error = 0.0;             ///< rad, at the last iterate
  std::vector<DofVector> path;                ///< seed followed by every iterate (if record_path)
  /// Hybrid solver only: joints 1 ... k still on the spine at the last iterate (k < spine_joints after a spine
  /// release, 0 when the arm left the spine entirely); -1 for the other solvers.
  int spine_joints = -1;

  /// @brief True when status is kSuccess.
  bool success() const { return status == IkStatus::kSuccess; }
};

/**
 * @brief Termination book-keeping shared by the iterative solvers (this one and the hybrid): tolerances, iteration
 *        and time budgets, and stagnation of the normalised error |t| / step_pos_max + theta / step_ang_max.
 */
class IkIterationMonitor {
 public:
  /// @param options tolerances and budgets (referenced, must outlive the monitor); starts the clock
  explicit IkIterationMonitor(const DifferentialIkOptions& options);

  /**
   * @brief Call once per iterate (the seed is iteration 0).  Writes iterations and errors into @p result and
   *        returns true, with result->status set, when the solve must stop here.
   * @param iteration index of this iterate
   * @param error poseError(current, target)
   * @param[out] result receives iterations, position_error, orientation_error and, on stop, status
   */
  bool stop(int iteration, const Twist& error, IkResult* result);

  /// @brief The normalised error of @p error (1 at one full step); a step that raises it is backtracked.
  double measure(const Twist& error) const;

 private:
  const DifferentialIkOptions& options_;
  std::chrono::steady_clock::time_point deadline_;
  double best_ = 0.0;
  int since_best_ = 0;
};

/// @brief Diagnostics of one damped pseudo-inverse solve.
struct DampedSolveInfo {
  double sigma_min = 0.0;  ///< smallest singular value of the Jacobian solved
  double damping = 0.0;    ///< lambda used (0 = plain pseudo-inverse)
};

/**
 * @brief Lines 9-13 of Algorithm 2 for a 6 x N Jacobian with column weights W: dq = (J W)^+ dx, damped.
 *
 * dq = (J W)^T (J W^2 J^T + lambda^2 I)^-1 dx with lambda = 0 (the pseudo-inverse) when sigma_min(J W) > s,
 * otherwise lambda^2 = lambda_max^2 (1 - (sigma_min / s)^2).  sigma_min > s is decided by a Cholesky factorisation
 * of J W^2 J^T - s^2 I (it exists iff every sigma_i > s), so the eigen-decomposition is only paid for near
 * singularities, or when @p info asks for sigma_min.  J W is never formed: J W^2 J^T is the sum of the columns'
 * outer products scaled by w_c^2 (measured 49 ns against 228 ns for lazyProduct(), 6 x 17 on Zen 1, -O3; Eigen's
 * general product would take its blocked GEMM path at this size), and (J W)^T y = W (J^T y).  Allocates nothing.
 * @param jac 6 x N Jacobian
 * @param weights N column weights (>= 0)
 * @param dx desired twist [v; w]
 * @param singularity_threshold s (> 0)
 * @param max_damping lambda_max (> 0)
 * @param[out] info if not null, sigma_min and lambda
 */
template <int N>
Eigen::Matrix<double, N, 1> weightedDampedPseudoInverseSolve(const Eigen::Matrix<double, 6, N>& jac,
                                                             const Eigen::Matrix<double, N, 1>& weights,
                                                             const Twist& dx, double singularity_threshold,
                                                             double max_damping, DampedSolveInfo* info = nullptr) {
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  Matrix6d jjt = Matrix6d::Zero();
  for (int c = 0; c < jac.cols(); ++c) {
    // Zero weights (frozen axes: the hybrid solver's spine joints) add nothing.
    if (weights[c] != 0.0) jjt.noalias() += (weights[c] * weights[c]) * (jac.col(c) * jac.col(c).transpose());
  }
  const double s2 = singularity_threshold * singularity_threshold;
  if (!info) {
    const Eigen::LLT<Matrix6d> shifted(jjt - s2 * Matrix6d::Identity());
    if (shifted.info() == Eigen::Success) {
      const Eigen::LLT<Matrix6d> llt(jjt);  // sigma_min > s: the plain pseudo-inverse
      return weights.cwiseProduct(jac.transpose() * llt.solve(dx));
    }
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(jjt);  // eigenvalues ascending: sigma_i^2
  const double sigma_min = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
  double lambda2 = 0.0;
  if (sigma_min <= singularity_threshold) {
    const double ratio = sigma_min / singularity_threshold;
    lambda2 = max_damping * max_damping * (1.0 - ratio * ratio);
  }
  Twist y = eig.eigenvectors().transpose() * dx;
  for (int k = 0; k < 6; ++k) {
    const double denom = std::max(eig.eigenvalues()[k], 0.0) + lambda2;
    y[k] = denom > 1e-300 ? y[k] / denom : 0.0;
  }
  if (info) {
    info->sigma_min = sigma_min;
    info->damping = std::sqrt(lambda2);
  }
  return weights.cwiseProduct(jac.transpose() * (eig.eigenvectors() * y));
}

/**
 * @brief weightedDampedPseudoInverseSolve() with unit weights, for any 6 x N Jacobian expression (evaluated once).
 * @param jac 6 x N Jacobian  @param dx desired twist  @param singularity_threshold s (> 0)
 * @param max_damping lambda_max (> 0)  @param[out] info if not null, sigma_min and lambda
 */
template <typename Derived>
Eigen::Matrix<double, Derived::ColsAtCompileTime, 1> dampedPseudoInverseSolve(const Eigen::MatrixBase<Derived>& jac,
                                                                              const Twist& dx,
                                                                              double singularity_threshold,
                                                                              double max_damping,
                                                                              DampedSolveInfo* info = nullptr) {
  static_assert(Derived::RowsAtCompileTime == 6, "the Jacobian must have 6 rows");
  constexpr int kCols = Derived::ColsAtCompileTime;
  const Eigen::Matrix<double, 6, kCols> j = jac;
  return weightedDampedPseudoInverseSolve<kCols>(j, Eigen::Matrix<double, kCols, 1>::Ones(), dx, singularity_threshold,
                                                 max_damping, info);
}

/**
 * @brief Differential IK solver for the feed + 16 joints (Algorithm 2 with the changes in the file comment).
 *
 * Thread-safe: solve() is const and keeps no state between calls.  Targets are tool0 poses in the mount frame
 * (arm_mount), i.e. forwardKinematics(model, x) == target at the answer.
 */
class DifferentialIkSolver {
 public:
  /**
   * @param model arm model (copied)
   * @param options parameters (validated here)
   * @throws IkOptionsError when an option is invalid
   */
  explicit DifferentialIkSolver(const ArmModel& model, const DifferentialIkOptions& options = DifferentialIkOptions());

  /**
   * @brief Solves from @p seed with the default weights of the options.
   * @param target desired tool0 pose in the mount frame
   * @param seed start configuration; must lie within the limits
   */
  IkResult solve(const Pose& target, const DofVector& seed) const;

  /**
   * @brief Solves with explicit default weights W_d (feed first; >= 0, 0 freezes that axis).
   */
  IkResult solve(const Pose& target, const DofVector& seed, const DofVector& default_weights) const;

  /**
   * @brief As solve(target, seed, default_weights) with a smaller budget: at most @p max_iterations iterations and
   *        @p timeout seconds (0 = none) instead of the options' (the hybrid solver's last stage uses what is left).
   * @param seed_jacobian optional toolJacobian(model, seed) (spares computing it again; nullptr: computed here)
   * @param seed_tool the tool pose that toolJacobian() returned with @p seed_jacobian (used only with it)
   */
  IkResult solve(const Pose& target, const DofVector& seed, const DofVector& default_weights, int max_iterations,
                 double timeout, const Jacobian* seed_jacobian = nullptr, const Pose* seed_tool = nullptr) const;

  /**
   * @brief Eq. 3-13: the error twist scaled to one step, dx = e / step_coef.
   * @param error poseError(current, target)
   */
  Twist stepTwist(const Twist& error) const;

  /**
   * @brief Lines 9-16 of Algorithm 2: first solve on J W_d, GetWeight, re-solve on J W (weights re-checked for the
   *        re-solved directions), and the joint step W dq' of eq. 3-16.
   *
   * Columns of @p jac may be zero (the hybrid solver passes its reduced Jacobian in this layout); such axes get a zero
   * step.  The step is NOT yet scaled to the limits: see limitFraction().
   * @param jac 6 x 17 tool-frame Jacobian at @p q
   * @param dx desired twist (stepTwist())
   * @param q current configuration
   * @param default_weights W_d
   */
  DofVector weightedStep(const Jacobian& jac, const Twist& dx, const DofVector& q,
                         const DofVector& default_weights) const;

  /**
   * @brief Largest alpha in [0, 1] with q + alpha * step inside the limits for the axes first ... kNumDof - 1.
   * @param q current configuration (inside the limits)
   * @param step proposed step
   * @param first first axis checked (0 = feed included)
   */
  double limitFraction(const DofVector& q, const DofVector& step, int first = 0) const;

  /**
   * @brief GetWeight of Algorithm 2 (eq. 3-17, as modified above).
   * @param q current configuration
   * @param dq motion direction of the first solve
   * @param default_weights W_d
   * @return the weights W (diagonal)
   */
  DofVector limitWeights(const DofVector& q, const DofVector& dq, const DofVector& default_weights) const;

  /// @brief The options in use.
  const DifferentialIkOptions& options() const { return options_; }
  /// @brief The arm model in use.
  const ArmModel& model() const { return model_; }

 private:
  ArmModel model_;
  DifferentialIkOptions options_;
  DofVector lower_;
  DofVector upper_;
  DofVector ramp_;  ///< theta_e per axis (feed_margin for the feed)
};

}  // namespace snake_kinematics

#endif  // SNAKE_KINEMATICS_DIFFERENTIAL_IK_H
