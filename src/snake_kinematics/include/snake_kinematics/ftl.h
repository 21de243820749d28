/**
 * @file ftl.h
 * @brief Follow-the-leader motion of the snake arm along a cubic B-spline spine: thesis section 3.4.2, Algorithm 3
 *        (SPEC section 5).
 *
 * The spine is given in the mount frame (arm_mount, the frame forwardKinematics() answers in).  The arm base can only
 * feed along the mount's x axis, so the spine should run along that axis where the base is.  Segment s (0-based)
 * is joints 2s+1 (yaw, proximal) and 2s+2 (pitch, distal); its "node" is its distal point (the origin of joint
 * 2s+3, or tool0 for the last segment).  One placement pass, for a given feed, puts the nodes on the spine from the
 * base to the tip: the spine crosses the segment's reachable surface S (eq. 3-29), bracketed by the spheres r_min and
 * r_max (eq. 3-30, 3-31) and refined by the secant rule (eq. 3-32); the joint angles follow from eq. 3-33 and are
 * limited to the joint range.  Algorithm 3 repeats passes with the feed changed by k_b times the remaining tip
 * displacement (eq. 3-28) until the last node is within tip_tolerance (arc length) of its target.
 *
 * Only the first num_segments segments are placed; the joints after them keep their values and ride along (the
 * hybrid solver, Algorithm 4, uses this with num_segments = m / 2).
 */
#ifndef SNAKE_KINEMATICS_FTL_H
#define SNAKE_KINEMATICS_FTL_H

#include <array>
#include <stdexcept>
#include <string>

#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/bspline.h"
#include "snake_kinematics/kinematics.h"

namespace snake_kinematics {

/// @brief Outcome of an FTL motion.
enum class FtlStatus {
  kSuccess,        ///< the tip node reached its target within tip_tolerance; every joint within its limits
  kMaxIterations,  ///< max_base_iterations passes without reaching the tolerance
  kFeedLimit,      ///< the feed hit its limit before the tip reached the target
  kSpineEnd,       ///< the target lies beyond an end of the spine, or a segment found no crossing with it
  kInvalidInput,   ///< non-finite input, seed outside the limits, or num_segments out of range
};

/// @brief Upper-case name of a status ("SUCCESS", "FEED_LIMIT", ...).
const char* toString(FtlStatus status);

/// @brief Thrown by FtlOptions::validate() (what() names the field) or for an arm the FTL geometry cannot handle.
class FtlError : public std::invalid_argument {
 public:
  /// @param what description naming the field
  explicit FtlError(const std::string& what) : std::invalid_argument(what) {}
};

/// @brief Parameters of Algorithm 3; defaults are the thesis values (SPEC section 5).
struct FtlOptions {
  double feed_gain = 1.1;                   ///< k_b of eq. 3-28 (> 0)
  double tip_tolerance = 0.02e-3;           ///< tole_1: tip displacement error accepted, m (arc length)
  double intersection_tolerance = 0.02e-3;  ///< tole_2: distance to S accepted for a node, m
  int max_base_iterations = 100;            ///< feed updates (outer loop of Algorithm 3)
  int max_intersection_iterations = 300;    ///< secant iterations per segment crossing

  /// @brief Throws FtlError naming the first invalid field ("FtlOptions.feed_gain ...").
  void validate() const;
};

/// @brief Curve parameters of the nodes of the placed segments (warm start for the next motion).
struct FtlNodes {
  double base_u = 0.0;                   ///< spine parameter closest to the arm base (joint 1's origin)
  std::array<double, kNumSegments> u{};  ///< u[s] = spine parameter of segment s's node
  int count = 0;                         ///< number of valid entries in u
};

/// @brief Result of an FTL placement or motion.
struct FtlResult {
  FtlStatus status = FtlStatus::kInvalidInput;  ///< outcome
  DofVector solution = DofVector::Zero();       ///< configuration after the motion (always within the limits)
  FtlNodes nodes;                               ///< spine parameters of the placed nodes
  double tip_error = 0.0;                       ///< signed arc length still to go from the last node to its target, m
  double max_node_residual = 0.0;               ///< largest distance of a node from the spine, m
  int base_iterations = 0;                      ///< feed updates used
  bool joints_limited = false;                  ///< a joint angle had to be limited (the spine is tighter than the arm)

  /// @brief True when status is kSuccess.
  bool success() const { return status == FtlStatus::kSuccess; }
};

/**
 * @brief FTL along a spine for the arm of an ArmModel (Algorithm 3).
 *
 * Thread-safe: the methods are const and keep no state between calls.
 */
class FtlSolver {
 public:
  /**
   * @param model arm model (copied); every segment must have the geometry of eq. 3-29 (d = 0, distal joint
   *        alpha = +-90 deg, the next joint / tool along the distal link's x axis)
   * @param options parameters (validated here)
   * @throws FtlError for an invalid option or an arm model without the eq. 3-29 geometry
   */
  explicit FtlSolver(const ArmModel& model, const FtlOptions& options = FtlOptions());

  /**
   * @brief One placement pass: with the feed of @p x, puts the nodes of segments 0 ... num_segments-1 on the spine
   *        (Algorithm 3 lines 5-15).  status is kSuccess when every node is within intersection tolerance and no
   *        angle was limited; tip_error is 0.
   * @param spine spine in the mount frame
   * @param x configuration (its feed is used; joints after the placed segments are kept)
   * @param num_segments 1 ... 8
   * @param guess optional node parameters of a nearby placement (warm start; nullptr: none)
   * @param guess_shift added to every parameter of @p guess: where the arm slid along the spine since the guess,
   *        about the feed change divided by the spine's speed |dC/du| (1 for a chord-length spine)
   */
  FtlResult place(const CubicBSpline& spine, const DofVector& x, int num_segments = kNumSegments,
                  const FtlNodes* guess = nullptr, double guess_shift = 0.0) const;

  /**
   * @brief Algorithm 3: moves the arm along the spine so that the last placed node advances by @p distance of arc
   *        length (negative: backwards), changing the feed and the joints of the placed segments.
   * @param spine spine in the mount frame
   * @param x current configuration; its placed segments should lie on the spine (as after place())
   * @param distance signed arc length, m
   * @param num_segments 1 ... 8
   * @param guess optional node parameters of @p x on the spine (nullptr: found by projection)
   * @param tip_tolerance tip displacement error accepted for this motion, m; never below options().tip_tolerance
   *        (0: the option).  The nodes are on the spine within intersection_tolerance whatever this is.
   */
  FtlResult advance(const CubicBSpline& spine, const DofVector& x, double distance, int num_segments = kNumSegments,
                    const FtlNodes* guess = nullptr, double tip_tolerance = 0.0) const;

  /**
   * @brief The reachable surface of segment @p s with the joints before it as in @p frames.
   * @param frames link frames (linkFrames()) of the configuration
   * @param s segment 0 ... 7
   */
  SegmentSurface segmentSurface(const LinkFrames& frames, int s) const;

  /**
   * @brief Spine parameters of the nodes of @p x (closest points, searched along the spine from the base).
   * @param spine spine in the mount frame  @param x configuration  @param num_segments 1 ... 8
   */
  FtlNodes projectNodes(const CubicBSpline& spine, const DofVector& x, int num_segments = kNumSegments) const;

  /// @brief Position of segment @p s's node in the mount frame.
  Eigen::Vector3d nodePoint(const LinkFrames& frames, int s) const;

  /// @brief The options in use.
  const FtlOptions& options() const { return options_; }
  /// @brief The arm model in use.
  const ArmModel& model() const { return model_; }

 private:
  /// Places segments [0, num_segments) for the feed of x (inputs already validated); guess parameters are shifted
  /// by guess_shift before use.
  FtlResult placeImpl(const CubicBSpline& spine, const DofVector& x, int num_segments, const FtlNodes* guess,
                      double guess_shift) const;
  /// Common input checks; fills result and returns false when invalid.
  bool validInput(const DofVector& x, int num_segments, FtlResult* result) const;

  ArmModel model_;
  FtlOptions options_;
  std::array<double, kNumSegments> l1_{};
  std::array<double, kNumSegments> l2_{};
  std::array<double, kNumSegments> sign_{};
  std::array<Pose, kNumSegments> surface_offset_;  ///< proximal D-H transform at theta = 0: segment frame from frame 2s
};

}  // namespace snake_kinematics

#endif  // SNAKE_KINEMATICS_FTL_H
