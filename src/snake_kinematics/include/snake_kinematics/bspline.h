/**
 * @file bspline.h
 * @brief Cubic B-spline space curves for the spine methods (thesis eq. 3-25 ... 3-33; SPEC section 5).
 *
 * Own implementation (SISL is AGPL and must not be used): Cox-de Boor basis functions and their derivatives,
 * arc length by Gauss-Legendre quadrature per knot span with its inverse by Newton's method, curvature and the
 * Frenet (TNB) frame, closest point, intersections with a sphere and with the reachable surface of one
 * two-joint segment, and control-point append/remove that keeps the knot vector clamped.
 *
 * Units are those of the control points (metres throughout the project).  The parameter u is not arc length;
 * use arcLength() / parameterAtArcLength() to convert.
 */
#ifndef SNAKE_KINEMATICS_BSPLINE_H
#define SNAKE_KINEMATICS_BSPLINE_H

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace snake_kinematics {

/// @brief Thrown for an invalid curve definition (too few control points, bad knot vector, NaN input).
class BSplineError : public std::invalid_argument {
 public:
  /// @param what description of the problem
  explicit BSplineError(const std::string& what) : std::invalid_argument("bspline: " + what) {}
};

/// @brief Frenet frame of a curve point (thesis eq. 3-36, 3-37).
struct TnbFrame {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();      ///< curve point P(u)
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitX();   ///< T = dP/ds
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();    ///< N, towards the centre of curvature
  Eigen::Vector3d binormal = Eigen::Vector3d::UnitZ();  ///< B = T x N, the curvature (rotation) axis
  double curvature = 0.0;                               ///< k = |dT/ds|, 1/m
  /// @brief The frame as a pose: columns [T N B], origin P(u) (eq. 3-37).
  Eigen::Isometry3d pose() const;
};

/**
 * @brief The reachable surface S of one two-joint segment (thesis eq. 3-29, Fig. 3.19).
 *
 * In the segment frame (origin at the proximal joint i, z its axis, x the link direction at theta_i = 0) the
 * distal point is x = cos(ti) (l1 + cos(tj) l2), y = sin(ti) (l1 + cos(tj) l2), z = sign * sin(tj) l2, with
 * ti, tj the angles of joints i and i + 1 and sign = sin(alpha) of joint i + 1 (+1 on this arm).  S is part of a
 * torus (major radius l1, minor radius l2), bracketed by the spheres r_max = l1 + l2 and
 * r_min = sqrt(l1^2 + l2^2 + 2 l1 l2 cos(tj_max)) (eq. 3-30 for tj_max = 30 deg).
 */
struct SegmentSurface {
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();  ///< segment frame in curve coordinates
  double l1 = 0.061;                                        ///< proximal joint to distal joint, m
  double l2 = 0.089;                                        ///< distal joint to distal point, m
  double sign = 1.0;                                        ///< sin(alpha) of the distal joint, +1 or -1
  double max_distal_angle = M_PI / 6;                       ///< |tj| limit used for r_min, rad

  /// @brief Outer bracketing sphere radius l1 + l2.
  double rMax() const { return l1 + l2; }
  /// @brief Inner bracketing sphere radius (eq. 3-30 generalised to max_distal_angle).
  double rMin() const;
  /**
   * @brief Signed distance of a point (curve coordinates) from the torus containing S: < 0 inside the tube.
   * @param p point in curve coordinates
   */
  double signedDistance(const Eigen::Vector3d& p) const;
  /**
   * @brief Joint angles (eq. 3-33) that put the distal point on @p p, not limited; p need not lie exactly on S.
   * @param p point in curve coordinates
   * @return {ti, tj}
   */
  std::array<double, 2> anglesFor(const Eigen::Vector3d& p) const;
  /// @brief anglesFor() with the cosines and sines of both angles (from the geometry, without sin/cos calls).
  struct Angles {
    double ti = 0.0, tj = 0.0;          ///< as anglesFor()
    double cos_ti = 1.0, sin_ti = 0.0;  ///< of ti
    double cos_tj = 1.0, sin_tj = 0.0;  ///< of tj
  };
  /// @brief See Angles. @param p point in curve coordinates
  Angles anglesWithCosines(const Eigen::Vector3d& p) const;
  /**
   * @brief Distal point (curve coordinates) for the joint angles (eq. 3-29).
   * @param ti angle of the proximal joint  @param tj angle of the distal joint
   */
  Eigen::Vector3d distalPoint(double ti, double tj) const;
};

/// @brief Result of an iterative intersection or projection.
struct CurveHit {
  double u = 0.0;                                   ///< curve parameter
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< P(u)
  double residual = 0.0;                            ///< |distance| still left at u (m)
  int iterations = 0;                               ///< iterations used
};

/**
 * @brief Cubic (degree 3) B-spline space curve with a clamped knot vector (eq. 3-25).
 *
 * The curve starts at the first and ends at the last control point.  Every modifier keeps the knot vector
 * clamped (multiplicity 4 at both ends) and non-decreasing, and invalidates the cached arc-length table.
 */
class CubicBSpline {
 public:
  /// Polynomial degree.
  static constexpr int kDegree = 3;
  /// Control points.
  using Points = std::vector<Eigen::Vector3d>;

  /**
   * @brief Curve with the given control points and a clamped knot vector spanning [0, control-polygon length]
   *        whose interior knots sit at equally spaced fractional indices along the polygon (so the spacing follows
   *        the leg lengths and u is roughly arc length in metres).
   * @param control_points at least 4 finite points, consecutive points distinct
   * @throws BSplineError otherwise
   */
  explicit CubicBSpline(Points control_points);

  /**
   * @brief Curve with explicit knots.
   * @param control_points at least 4 finite points
   * @param knots control_points.size() + 4 values, non-decreasing, clamped (first 4 equal, last 4 equal),
   *        with a non-empty parameter range
   * @throws BSplineError otherwise
   */
  CubicBSpline(Points control_points, std::vector<double> knots);

  /**
   * @brief Global cubic interpolation through points (chord-length parameters, averaged knots, Piegl & Tiller
   *        A9.1): the curve passes exactly through every point, and u is roughly arc length.
   * @param points at least 2 finite points, consecutive points distinct (fewer than 4 are padded along the legs)
   * @param[out] parameters if not null, the curve parameter of each input point (P(parameters[i]) = points[i])
   * @throws BSplineError otherwise
   */
  static CubicBSpline interpolate(const Points& points, std::vector<double>* parameters = nullptr);

  /// @brief Control points.
  const Points& controlPoints() const { return control_points_; }
  /// @brief Knot vector (controlPoints().size() + 4 values).
  const std::vector<double>& knots() const { return knots_; }
  /// @brief First parameter value.
  double minParameter() const { return knots_[kDegree]; }
  /// @brief Last parameter value.
  double maxParameter() const { return knots_[control_points_.size()]; }

  /**
   * @brief Curve point P(u); u is clamped to the parameter range.
   * @param u parameter
   */
  Eigen::Vector3d point(double u) const;

  /**
   * @brief P(u) and its derivatives up to @p order (de Boor basis-function derivatives).
   * @param u parameter (clamped to the range)
   * @param order 0 ... 3 (higher derivatives of a cubic are zero)
   * @param[out] out out[k] = d^k P / du^k for k = 0 ... order
   */
  void derivatives(double u, int order, Eigen::Vector3d* out) const;

  /**
   * @brief Arc length from @p u0 to @p u1 (negative when u1 < u0); 8-point Gauss-Legendre per knot span.
   * @param u0 start parameter  @param u1 end parameter
   */
  double arcLength(double u0, double u1) const;
  /// @brief Length of the whole curve.
  double length() const;
  /**
   * @brief Parameter whose arc length from the curve start is @p s (clamped to [0, length()]); Newton's method on
   *        the span found in the cumulative table.
   * @param s arc length from the start, m
   */
  double parameterAtArcLength(double s) const;
  /**
   * @brief Parameter at signed arc length @p ds from @p u (clamped to the curve).
   * @param u start parameter  @param ds signed arc length, m
   */
  double advance(double u, double ds) const;

  /**
   * @brief Curvature |P' x P''| / |P'|^3 at u.
   * @param u parameter
   */
  double curvature(double u) const;

  /**
   * @brief Frenet frame at u (eq. 3-36).  Where the curvature is below @p straight_tolerance the normal is the
   *        component of @p fallback_normal orthogonal to T (or any orthogonal direction) and the curvature is 0.
   * @param u parameter
   * @param fallback_normal hint for straight parts
   * @param straight_tolerance curvature below which the curve counts as straight, 1/m
   */
  TnbFrame tnbFrame(double u, const Eigen::Vector3d& fallback_normal = Eigen::Vector3d::UnitY(),
                    double straight_tolerance = 1e-9) const;

  /**
   * @brief Closest curve point to @p q (Newton on (P - q) . P' from the best of a coarse sampling, or from
   *        @p u_guess when given).
   * @param q query point
   * @param u_guess optional start parameter (NaN: global search)
   */
  CurveHit closestPoint(const Eigen::Vector3d& q, double u_guess = std::numeric_limits<double>::quiet_NaN()) const;

  /**
   * @brief First crossing, for u > @p u_from, of the sphere |P(u) - centre| = radius, going forward.
   * @param centre sphere centre
   * @param radius sphere radius (> 0)
   * @param u_from start parameter; P(u_from) should lie inside the sphere
   * @param tolerance |distance - radius| accepted, m
   * @param u_guess optional warm start (NaN: march from u_from)
   * @return the crossing, or nullopt when the curve ends inside the sphere
   */
  std::optional<CurveHit> intersectSphere(const Eigen::Vector3d& centre, double radius, double u_from, double tolerance,
                                          double u_guess = std::numeric_limits<double>::quiet_NaN()) const;

  /**
   * @brief Where the curve crosses a segment's reachable surface S (Algorithm 3 lines 6-12): the crossing is
   *        bracketed by the curve's intersections with the spheres r_min and r_max about the segment origin, then
   *        refined by the secant rule of eq. 3-32 (Illinois variant, so one side cannot stall).
   * @param surface the segment surface
   * @param u_from parameter of the segment origin on the curve (the search goes forward from it)
   * @param tolerance |signed distance to S| accepted, m
   * @param max_iterations secant iterations at most
   * @param u_guess optional warm start for the sphere intersections (NaN: none)
   * @return the crossing (its residual may exceed tolerance when max_iterations ran out), or nullopt when the
   *         curve ends before reaching the outer sphere
   */
  std::optional<CurveHit> intersectSegmentSurface(const SegmentSurface& surface, double u_from, double tolerance,
                                                  int max_iterations,
                                                  double u_guess = std::numeric_limits<double>::quiet_NaN()) const;

  /**
   * @brief Appends a control point at the end; the previous end knot becomes interior and the new end knot lies
   *        one leg length (|p - last|) further, so the earlier spans keep their parameters.
   * @param p the new last control point (finite, distinct from the current last)
   */
  void appendControlPoint(const Eigen::Vector3d& p);
  /**
   * @brief Removes the last control point (the last interior knot becomes the end knot).
   * @throws BSplineError if only 4 control points are left
   */
  void removeLastControlPoint();
  /**
   * @brief Moves control point @p index (knots unchanged).
   * @param index 0 ... size-1  @param p new position (finite)
   */
  void setControlPoint(std::size_t index, const Eigen::Vector3d& p);

 private:
  /// Index k of the knot span [t_k, t_{k+1}) holding u, kDegree <= k <= n.
  int findSpan(double u) const;
  /// Cumulative arc length at each distinct span start; rebuilt lazily.
  void ensureArcTable() const;
  /// Arc length of [a, b] inside one span by 8-point Gauss-Legendre.
  double spanArcLength(double a, double b) const;
  void validate() const;
  /// Fills span_reciprocals_ from the knots (after every knot change).
  void buildSpanReciprocals();

  Points control_points_;
  std::vector<double> knots_;
  std::vector<double> span_reciprocals_;   // [span * 6 + i]: the 6 knot-difference reciprocals of span (0: empty)
  mutable std::vector<double> arc_table_;  // arc_table_[k - kDegree] = length from start to t_k
  mutable bool arc_table_valid_ = false;
};

/**
 * @brief The four non-zero cubic basis functions of a clamped knot vector at one parameter, with derivatives:
 *        the building block of tensor-product surfaces (snake_vision's B-spline surface) beside CubicBSpline.
 */
struct CubicBasis {
  int first = 0;                 ///< index of the first non-zero function: N_first ... N_first+3
  double value[4][4] = {{0.0}};  ///< value[k][j] = d^k N_{first+j,3} / du^k, k = 0 ... 3 (zero above the order asked)
};

/**
 * @brief Clamped knot vector with uniformly spaced interior knots over [u_min, u_max].
 * @param control_points number of control points (>= 4) @param u_min first parameter @param u_max last parameter
 * @return control_points + 4 knots
 * @throws BSplineError for fewer than 4 control points or an empty / non-finite range
 */
std::vector<double> clampedUniformKnots(int control_points, double u_min, double u_max);

/**
 * @brief Basis functions and derivatives up to @p order at @p u (clamped to the knots' range), Piegl & Tiller A2.3
 *        as CubicBSpline uses it.
 * @param knots clamped knot vector (n + 4 values for n >= 4 control points) @param u parameter @param order 0 ... 3
 * @throws BSplineError for fewer than 8 knots
 */
CubicBasis cubicBasisAt(const std::vector<double>& knots, double u, int order);

}  // namespace snake_kinematics

#endif  // SNAKE_KINEMATICS_BSPLINE_H
