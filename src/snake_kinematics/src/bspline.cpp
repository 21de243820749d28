#include "snake_kinematics/bspline.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/LU>

namespace snake_kinematics {
namespace {

constexpr int kP = CubicBSpline::kDegree;

// 8-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 8> kGaussX = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                           -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                           0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> kGaussW = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                           0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                           0.2223810344533745, 0.1012285362903763};

bool finite(const Eigen::Vector3d& p) { return p.allFinite(); }

/// 1 / (t[span+1] - t[span]), 1 / (t[span+1] - t[span-1]), 1 / (t[span+2] - t[span]), 1 / (t[span+1] - t[span-2]),
/// 1 / (t[span+2] - t[span-1]), 1 / (t[span+3] - t[span]): the knot differences of cubicBasis().
void spanReciprocals(const double* t, int span, double inv[6]) {
  inv[0] = 1.0 / (t[span + 1] - t[span]);
  inv[1] = 1.0 / (t[span + 1] - t[span - 1]);
  inv[2] = 1.0 / (t[span + 2] - t[span]);
  inv[3] = 1.0 / (t[span + 1] - t[span - 2]);
  inv[4] = 1.0 / (t[span + 2] - t[span - 1]);
  inv[5] = 1.0 / (t[span + 3] - t[span]);
}

/// The degree-1 and degree-2 rows of cubicBasis()'s Cox-de Boor triangle (for the derivatives).
struct CubicBasisTriangle {
  double n1[2], n2[3];
};

/// The four non-zero cubic basis functions N_{span-3+j,3}(u) in closed form (the Cox-de Boor triangle unrolled),
/// with the span's knot reciprocals @p inv (spanReciprocals()): no division.
void cubicBasis(const double* t, int span, double u, const double inv[6], double out[4],
                CubicBasisTriangle* tri = nullptr) {
  CubicBasisTriangle local;
  CubicBasisTriangle& b = tri ? *tri : local;
  const double l1 = u - t[span];
  const double r1 = t[span + 1] - u;
  b.n1[0] = r1 * inv[0];
  b.n1[1] = l1 * inv[0];
  const double l2 = u - t[span - 1];
  const double r2 = t[span + 2] - u;
  const double c0 = b.n1[0] * inv[1], c1 = b.n1[1] * inv[2];
  b.n2[0] = r1 * c0;
  b.n2[1] = l2 * c0 + r2 * c1;
  b.n2[2] = l1 * c1;
  const double l3 = u - t[span - 2];
  const double r3 = t[span + 3] - u;
  const double a0 = b.n2[0] * inv[3];
  const double a1 = b.n2[1] * inv[4];
  const double a2 = b.n2[2] * inv[5];
  out[0] = r1 * a0;
  out[1] = l3 * a0 + r2 * a1;
  out[2] = l2 * a1 + r3 * a2;
  out[3] = l1 * a2;
}

/**
 * Basis functions N_{span-3+j,3}(u) and their derivatives up to n_der (Piegl & Tiller, The NURBS Book, A2.3),
 * specialised to degree 3: ders[k][j] = d^k N_{span-3+j} / du^k.
 */
void basisDerivatives(int span, double u, int n_der, const std::vector<double>& t, double ders[4][4]) {
  double ndu[4][4];
  double left[4];
  double right[4];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= kP; ++j) {
    left[j] = u - t[span + 1 - j];
    right[j] = t[span + j] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= kP; ++j) ders[0][j] = ndu[j][kP];
  double a[2][4];
  for (int r = 0; r <= kP; ++r) {
    int s1 = 0;
    int s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= n_der; ++k) {
      double d = 0.0;
      const int rk = r - k;
      const int pk = kP - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : kP - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      ders[k][r] = d;
      std::swap(s1, s2);
    }
  }
  double factor = kP;
  for (int k = 1; k <= n_der; ++k) {
    for (int j = 0; j <= kP; ++j) ders[k][j] *= factor;
    factor *= (kP - k);
  }
}

/// Knot vector clamped on [0, polygon length] with interior knots at equally spaced fractional polygon indices.
std::vector<double> polygonKnots(const CubicBSpline::Points& cp) {
  const int n = static_cast<int>(cp.size());
  if (n < 4) throw BSplineError("a cubic B-spline needs at least 4 control points, got " + std::to_string(n));
  std::vector<double> cumulative(n, 0.0);
  for (int i = 1; i < n; ++i) {
    const double leg = (cp[i] - cp[i - 1]).norm();
    if (!(leg > 1e-12))
      throw BSplineError("control points " + std::to_string(i - 1) + " and " + std::to_string(i) +
                         " coincide (or are not finite)");
    cumulative[i] = cumulative[i - 1] + leg;
  }
  std::vector<double> knots(n + 4);
  const int spans = n - 3;
  for (int i = 0; i < 4; ++i) {
    knots[i] = 0.0;
    knots[n + i] = cumulative[n - 1];
  }
  for (int j = 1; j < spans; ++j) {
    const double f = static_cast<double>(j) * (n - 1) / spans;
    const int i = std::min(static_cast<int>(f), n - 2);
    knots[kP + j] = cumulative[i] + (f - i) * (cumulative[i + 1] - cumulative[i]);
  }
  return knots;
}

/// Root of f on [a, b] with f(a) < 0 < f(b) (or the reverse) by regula falsi with Illinois halving of the retained
/// side's value, so one side cannot stall; stops at |f| <= tol.  Returns the best point seen and counts evaluations.
template <typename F>
std::pair<double, double> illinoisRoot(F&& f, double a, double fa, double b, double fb, double tol, int max_iter,
                                       int* evaluations) {
  std::pair<double, double> best = std::abs(fa) < std::abs(fb) ? std::make_pair(a, fa) : std::make_pair(b, fb);
  int side = 0;
  for (int iter = 0; iter < max_iter && std::abs(b - a) > 1e-15; ++iter) {
    const double u = (a * fb - b * fa) / (fb - fa);
    const double fu = f(u);
    ++*evaluations;
    if (std::abs(fu) < std::abs(best.second)) best = {u, fu};
    if (std::abs(fu) <= tol) break;
    if ((fu < 0) == (fa < 0)) {
      a = u;
      fa = fu;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = u;
      fb = fu;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
  }
  return best;
}

}  // namespace

Eigen::Isometry3d TnbFrame::pose() const {
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  f.linear().col(0) = tangent;
  f.linear().col(1) = normal;
  f.linear().col(2) = binormal;
  f.translation() = point;
  return f;
}

double SegmentSurface::rMin() const {
  return std::sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * std::cos(max_distal_angle));
}

double SegmentSurface::signedDistance(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = frame.inverse() * p;
  const double radial = std::hypot(q.x(), q.y()) - l1;
  return std::hypot(radial, q.z()) - l2;
}

std::array<double, 2> SegmentSurface::anglesFor(const Eigen::Vector3d& p) const {
  const Angles a = anglesWithCosines(p);
  return {a.ti, a.tj};
}

SegmentSurface::Angles SegmentSurface::anglesWithCosines(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = frame.linear().transpose() * (p - frame.translation());
  Angles a;
  a.sin_tj = std::clamp(sign * q.z() / l2, -1.0, 1.0);
  a.cos_tj = std::sqrt(1.0 - a.sin_tj * a.sin_tj);  // tj = asin(.) lies in [-pi/2, pi/2]
  // atan2 instead of eq. 3-33's arcsin(y / (l1 + cos(tj) l2)): identical on S, and defined off it.
  a.ti = std::atan2(q.y(), q.x());
  a.tj = std::asin(a.sin_tj);
  const double rho = std::sqrt(q.x() * q.x() + q.y() * q.y());
  if (rho > 0.0) {
    a.cos_ti = q.x() / rho;
    a.sin_ti = q.y() / rho;
  }
  return a;
}

Eigen::Vector3d SegmentSurface::distalPoint(double ti, double tj) const {
  const double rho = l1 + std::cos(tj) * l2;
  return frame * Eigen::Vector3d(std::cos(ti) * rho, std::sin(ti) * rho, sign * std::sin(tj) * l2);
}

CubicBSpline::CubicBSpline(Points control_points) : control_points_(std::move(control_points)) {
  knots_ = polygonKnots(control_points_);
  validate();
  buildSpanReciprocals();
}

CubicBSpline::CubicBSpline(Points control_points, std::vector<double> knots)
    : control_points_(std::move(control_points)), knots_(std::move(knots)) {
  validate();
  buildSpanReciprocals();
}

void CubicBSpline::buildSpanReciprocals() {
  const int n = static_cast<int>(control_points_.size()) - 1;
  span_reciprocals_.assign(static_cast<std::size_t>(n + 1) * 6, 0.0);
  for (int k = kP; k <= n; ++k) {
    if (knots_[k + 1] > knots_[k])
      spanReciprocals(knots_.data(), k, &span_reciprocals_[static_cast<std::size_t>(k) * 6]);
  }
}

void CubicBSpline::validate() const {
  const std::size_t n = control_points_.size();
  if (n < 4) throw BSplineError("a cubic B-spline needs at least 4 control points, got " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite(control_points_[i])) throw BSplineError("control point " + std::to_string(i) + " is not finite");
  }
  if (knots_.size() != n + 4) {
    throw BSplineError("knot vector needs " + std::to_string(n + 4) + " values, got " + std::to_string(knots_.size()));
  }
  for (std::size_t i = 0; i < knots_.size(); ++i) {
    if (!std::isfinite(knots_[i])) throw BSplineError("knot " + std::to_string(i) + " is not finite");
    if (i > 0 && knots_[i] < knots_[i - 1]) throw BSplineError("knot vector decreases at " + std::to_string(i));
  }
  for (int i = 1; i <= kP; ++i) {
    if (knots_[i] != knots_[0] || knots_[n + i - 1] != knots_[n + 3]) {
      throw BSplineError("knot vector is not clamped (first and last 4 knots must be equal)");
    }
  }
  if (!(maxParameter() > minParameter())) throw BSplineError("empty parameter range");
}

CubicBSpline CubicBSpline::interpolate(const Points& input, std::vector<double>* parameters) {
  if (input.size() < 2) throw BSplineError("interpolation needs at least 2 points");
  Points pts = input;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!finite(pts[i])) throw BSplineError("interpolation point " + std::to_string(i) + " is not finite");
    if (i > 0 && !((pts[i] - pts[i - 1]).norm() > 1e-12)) {
      throw BSplineError("interpolation points " + std::to_string(i - 1) + " and " + std::to_string(i) + " coincide");
    }
  }
  // Fewer than 4 points: split the longest leg until a cubic is possible (input_index maps back to the input).
  std::vector<int> input_index(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) input_index[i] = static_cast<int>(i);
  while (pts.size() < 4) {
    std::size_t longest = 1;
    for (std::size_t i = 2; i < pts.size(); ++i) {
      if ((pts[i] - pts[i - 1]).norm() > (pts[longest] - pts[longest - 1]).norm()) longest = i;
    }
    pts.insert(pts.begin() + longest, 0.5 * (pts[longest] + pts[longest - 1]));
    input_index.insert(input_index.begin() + longest, -1);
  }
  const int n = static_cast<int>(pts.size());
  std::vector<double> params(n, 0.0);
  for (int i = 1; i < n; ++i) params[i] = params[i - 1] + (pts[i] - pts[i - 1]).norm();
  std::vector<double> knots(n + 4);
  for (int i = 0; i < 4; ++i) {
    knots[i] = 0.0;
    knots[n + i] = params[n - 1];
  }
  for (int j = 1; j <= n - 4; ++j) knots[j + kP] = (params[j] + params[j + 1] + params[j + 2]) / 3.0;

  // The collocation matrix has 4 non-zeros a row, at columns span - 3 ... span, and is totally positive (de Boor),
  // so Gaussian elimination without pivoting is stable: a banded solve (columns i - 3 ... i + 3 of row i) costs
  // O(n) instead of a dense LU's O(n^3); spineFromConfiguration() runs inside IK solves.
  constexpr int kBand = 3;
  constexpr int kWidth = 2 * kBand + 1;
  // Row i, column c at [i * kWidth + c - i + kBand].
  std::vector<double> band(static_cast<std::size_t>(n) * kWidth, 0.0);
  const auto at = [&](int row, int col) -> double& { return band[row * kWidth + col - row + kBand]; };
  // The result's knots are known before its control points: its span table (no further division) serves the
  // collocation rows.  The parameters increase, so each one's knot span follows from the previous one's (the last
  // lies in the last non-empty span, n - 1).
  CubicBSpline result(pts, std::move(knots));  // control points: the right-hand side, solved in place below
  const double* t = result.knots_.data();
  int span = kP;
  for (int i = 0; i < n; ++i) {
    while (span < n - 1 && params[i] >= t[span + 1]) ++span;
    double basis[4];
    cubicBasis(t, span, params[i], &result.span_reciprocals_[static_cast<std::size_t>(span) * 6], basis);
    for (int j = 0; j <= kP; ++j) {
      const int col = span - kP + j;
      if (std::abs(col - i) > kBand) {
        if (basis[j] != 0.0) throw BSplineError("interpolation: collocation matrix outside its band");
        continue;
      }
      at(i, col) = basis[j];
    }
  }
  Points& cp = result.control_points_;
  std::vector<double> inv_pivot(n);
  for (int k = 0; k < n; ++k) {
    const double pivot = at(k, k);
    if (!(std::abs(pivot) > 1e-300)) throw BSplineError("interpolation: singular collocation matrix");
    inv_pivot[k] = 1.0 / pivot;
    for (int i = k + 1; i <= std::min(n - 1, k + kBand); ++i) {
      const double f = at(i, k) * inv_pivot[k];
      if (f == 0.0) continue;
      for (int c = k; c <= std::min(n - 1, k + kBand); ++c) at(i, c) -= f * at(k, c);
      cp[i] -= f * cp[k];
    }
  }
  for (int k = n - 1; k >= 0; --k) {
    for (int c = k + 1; c <= std::min(n - 1, k + kBand); ++c) cp[k] -= at(k, c) * cp[c];
    cp[k] *= inv_pivot[k];
  }
  for (int i = 0; i < n; ++i) {
    if (!finite(cp[i])) throw BSplineError("interpolation: control point " + std::to_string(i) + " is not finite");
  }
  if (parameters) {
    parameters->clear();
    for (int i = 0; i < n; ++i) {
      if (input_index[i] >= 0) parameters->push_back(params[i]);
    }
  }
  return result;
}

namespace {

/// Index k of the knot span [t_k, t_{k+1}) holding u for n + 1 control points, kP <= k <= n; the last (first)
/// non-empty span for u at or past the end (start).
int knotSpan(const double* t, int n, double u) {
  if (u >= t[n + 1]) {
    int k = n;
    while (k > kP && t[k] >= t[n + 1]) --k;  // last non-empty span
    return k;
  }
  if (u <= t[kP]) {
    int k = kP;
    while (k < n && t[k + 1] <= t[kP]) ++k;
    return k;
  }
  // The last k with t_k <= u (t_kP <= u < t_(n+1) here), by a branch-free bisection: the comparison becomes a
  // conditional move, so a search costs no mispredicted branches (it runs in every evaluation).
  int lo = kP;
  int len = n + 1 - kP;
  while (len > 1) {
    const int half = len / 2;
    lo = u < t[lo + half] ? lo : lo + half;
    len -= half;
  }
  return lo;
}

}  // namespace

int CubicBSpline::findSpan(double u) const {
  return knotSpan(knots_.data(), static_cast<int>(control_points_.size()) - 1, u);
}

std::vector<double> clampedUniformKnots(int control_points, double u_min, double u_max) {
  if (control_points < 4)
    throw BSplineError("a cubic B-spline needs at least 4 control points, got " + std::to_string(control_points));
  if (!(std::isfinite(u_min) && std::isfinite(u_max) && u_max > u_min))
    throw BSplineError("the parameter range must be finite and non-empty");
  std::vector<double> t(static_cast<std::size_t>(control_points) + 4);
  const int spans = control_points - kP;
  for (int i = 0; i < static_cast<int>(t.size()); ++i) {
    const int k = std::clamp(i - kP, 0, spans);
    t[static_cast<std::size_t>(i)] = k == spans ? u_max : u_min + (u_max - u_min) * k / spans;
  }
  return t;
}

CubicBasis cubicBasisAt(const std::vector<double>& knots, double u, int order) {
  const int n = static_cast<int>(knots.size()) - 5;  // n + 1 control points
  if (n < kP) throw BSplineError("a cubic basis needs at least 8 knots, got " + std::to_string(knots.size()));
  CubicBasis b;
  u = std::clamp(u, knots[kP], knots[static_cast<std::size_t>(n) + 1]);
  const int span = knotSpan(knots.data(), n, u);
  b.first = span - kP;
  double ders[4][4] = {};
  basisDerivatives(span, u, std::clamp(order, 0, 3), knots, ders);
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j) b.value[k][j] = k <= order ? ders[k][j] : 0.0;
  return b;
}

void CubicBSpline::derivatives(double u, int order, Eigen::Vector3d* out) const {
  order = std::clamp(order, 0, 3);
  u = std::clamp(u, minParameter(), maxParameter());
  const int span = findSpan(u);
  if (order <= 2) {
    // Hot path of every intersection, closest point, Frenet frame and arc-length quadrature: the cubic basis by the
    // Cox-de Boor triangle, the first derivative from the degree-2 functions (C' = sum_k N_{k,2} R_k with
    // R_k = 3 (P_{k+1} - P_k) / (t_{k+4} - t_{k+1})) and the second from the degree-1 functions
    // (C'' = sum_k N_{k,1} 2 (R_{k+1} - R_k) / (t_{k+3} - t_{k+1}), degree-2 knot indexing).
    const double* inv = &span_reciprocals_[static_cast<std::size_t>(span) * 6];
    CubicBasisTriangle b;
    double n3[4];
    cubicBasis(knots_.data(), span, u, inv, n3, &b);
    const double *n1 = b.n1, *n2 = b.n2;
    const Eigen::Vector3d* p = control_points_.data() + (span - kP);
    out[0] = n3[0] * p[0] + n3[1] * p[1] + n3[2] * p[2] + n3[3] * p[3];
    if (order == 0) return;
    const Eigen::Vector3d r0 = (3.0 * inv[3]) * (p[1] - p[0]);
    const Eigen::Vector3d r1 = (3.0 * inv[4]) * (p[2] - p[1]);
    const Eigen::Vector3d r2 = (3.0 * inv[5]) * (p[3] - p[2]);
    out[1] = n2[0] * r0 + n2[1] * r1 + n2[2] * r2;
    if (order == 2) out[2] = (2.0 * n1[0] * inv[1]) * (r1 - r0) + (2.0 * n1[1] * inv[2]) * (r2 - r1);
    return;
  }
  double ders[4][4];
  basisDerivatives(span, u, order, knots_, ders);
  for (int k = 0; k <= order; ++k) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int j = 0; j <= kP; ++j) v += ders[k][j] * control_points_[span - kP + j];
    out[k] = v;
  }
}

Eigen::Vector3d CubicBSpline::point(double u) const {
  Eigen::Vector3d p;
  derivatives(u, 0, &p);
  return p;
}

double CubicBSpline::spanArcLength(double a, double b) const {
  const double half = 0.5 * (b - a);
  const double mid = 0.5 * (b + a);
  double sum = 0.0;
  Eigen::Vector3d d[2];
  for (int i = 0; i < 8; ++i) {
    derivatives(mid + half * kGaussX[i], 1, d);
    sum += kGaussW[i] * d[1].norm();
  }
  return sum * half;
}

void CubicBSpline::ensureArcTable() const {
  if (arc_table_valid_) return;
  const int n = static_cast<int>(control_points_.size()) - 1;
  arc_table_.assign(n - kP + 2, 0.0);
  for (int k = kP; k <= n; ++k) {
    const double a = knots_[k];
    const double b = knots_[k + 1];
    // The same single quadrature per span as arcLength() uses for partial spans, so both stay consistent.
    const double len = b > a ? spanArcLength(a, b) : 0.0;
    arc_table_[k - kP + 1] = arc_table_[k - kP] + len;
  }
  arc_table_valid_ = true;
}

double CubicBSpline::length() const {
  ensureArcTable();
  return arc_table_.back();
}

double CubicBSpline::arcLength(double u0, double u1) const {
  u0 = std::clamp(u0, minParameter(), maxParameter());
  u1 = std::clamp(u1, minParameter(), maxParameter());
  if (u1 < u0) return -arcLength(u1, u0);
  const int s0 = findSpan(u0);
  const int s1 = findSpan(u1);
  if (s0 == s1) return spanArcLength(u0, u1);
  ensureArcTable();
  return (arc_table_[s1 - kP] - arc_table_[s0 - kP + 1]) + spanArcLength(u0, knots_[s0 + 1]) +
         spanArcLength(knots_[s1], u1);
}

double CubicBSpline::parameterAtArcLength(double s) const {
  ensureArcTable();
  if (s <= 0.0) return minParameter();
  if (s >= arc_table_.back()) return maxParameter();
  const auto it = std::upper_bound(arc_table_.begin(), arc_table_.end(), s);
  const int k = static_cast<int>(it - arc_table_.begin()) - 1 + kP;  // span holding s
  double lo = knots_[k];
  double hi = knots_[k + 1];
  const double s_lo = arc_table_[k - kP];
  const double s_hi = arc_table_[k - kP + 1];
  double u = lo + (hi - lo) * (s - s_lo) / std::max(s_hi - s_lo, 1e-300);
  for (int iter = 0; iter < 30; ++iter) {
    const double f = s_lo + spanArcLength(knots_[k], u) - s;
    if (std::abs(f) < 1e-12) break;
    if (f > 0) {
      hi = u;
    } else {
      lo = u;
    }
    Eigen::Vector3d d[2];
    derivatives(u, 1, d);
    const double speed = d[1].norm();
    double next = speed > 0 ? u - f / speed : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    if (std::abs(next - u) < 1e-15 * std::max(1.0, std::abs(u))) {
      u = next;
      break;
    }
    u = next;
  }
  return u;
}

double CubicBSpline::advance(double u, double ds) const {
  u = std::clamp(u, minParameter(), maxParameter());
  return parameterAtArcLength(arcLength(minParameter(), u) + ds);
}

double CubicBSpline::curvature(double u) const {
  Eigen::Vector3d d[3];
  derivatives(u, 2, d);
  const double speed = d[1].norm();
  if (speed <= 0.0) return 0.0;
  return d[1].cross(d[2]).norm() / (speed * speed * speed);
}

TnbFrame CubicBSpline::tnbFrame(double u, const Eigen::Vector3d& fallback_normal, double straight_tolerance) const {
  Eigen::Vector3d d[3];
  derivatives(u, 2, d);
  TnbFrame f;
  f.point = d[0];
  const double speed = d[1].norm();
  f.tangent = speed > 0 ? Eigen::Vector3d(d[1] / speed) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d b = d[1].cross(d[2]);
  const double k = speed > 0 ? b.norm() / (speed * speed * speed) : 0.0;
  if (k > straight_tolerance) {
    f.curvature = k;
    f.binormal = b.normalized();
    f.normal = f.binormal.cross(f.tangent);
  } else {
    f.curvature = 0.0;
    Eigen::Vector3d n = fallback_normal - fallback_normal.dot(f.tangent) * f.tangent;
    if (n.norm() < 1e-9) n = f.tangent.unitOrthogonal();
    f.normal = n.normalized();
    f.binormal = f.tangent.cross(f.normal);
  }
  return f;
}

CurveHit CubicBSpline::closestPoint(const Eigen::Vector3d& q, double u_guess) const {
  const double umin = minParameter();
  const double umax = maxParameter();
  double u = u_guess;
  if (!std::isfinite(u)) {
    double best = std::numeric_limits<double>::infinity();
    const int n = static_cast<int>(control_points_.size()) - 1;
    for (int k = kP; k <= n; ++k) {
      if (!(knots_[k + 1] > knots_[k])) continue;
      // Three samples per span (plus the curve end below) seed Newton; a cubic span rarely turns by more.
      for (int i = 0; i < 3; ++i) {
        const double v = knots_[k] + (knots_[k + 1] - knots_[k]) * i / 3.0;
        const double dist = (point(v) - q).squaredNorm();
        if (dist < best) {
          best = dist;
          u = v;
        }
      }
    }
    if ((control_points_.back() - q).squaredNorm() < best) u = umax;
  }
  u = std::clamp(u, umin, umax);
  CurveHit hit;
  Eigen::Vector3d d[3];
  for (int iter = 0; iter < 50; ++iter) {
    hit.iterations = iter + 1;
    derivatives(u, 2, d);
    const Eigen::Vector3d r = d[0] - q;
    const double f = r.dot(d[1]);
    const double fp = d[1].squaredNorm() + r.dot(d[2]);
    // Away from a minimum (fp <= 0) Newton would climb: take a gradient step scaled by the speed instead.
    const double step = fp > 0 ? f / fp : f / std::max(d[1].squaredNorm(), 1e-300);
    const double next = std::clamp(u - step, umin, umax);
    // Converged when the point moves by less than 0.1 nm (or the parameter by rounding only).
    const double du = std::abs(next - u);
    const bool done = du * d[1].norm() < 1e-10 || du < 1e-14 * std::max(1.0, std::abs(u));
    u = next;
    if (done) break;
  }
  hit.u = u;
  hit.point = point(u);
  hit.residual = (hit.point - q).norm();
  return hit;
}

std::optional<CurveHit> CubicBSpline::intersectSphere(const Eigen::Vector3d& centre, double radius, double u_from,
                                                      double tolerance, double u_guess) const {
  const double umax = maxParameter();
  u_from = std::clamp(u_from, minParameter(), umax);
  auto h = [&](double u) { return (point(u) - centre).norm() - radius; };
  Eigen::Vector3d d[2];
  // Warm start: Newton on |P - c| - r from the guess, accepted only if it converges ahead of u_from.
  if (std::isfinite(u_guess) && u_guess > u_from) {
    double u = std::min(u_guess, umax);
    for (int iter = 1; iter <= 8; ++iter) {
      derivatives(u, 1, d);
      const Eigen::Vector3d r = d[0] - centre;
      const double dist = r.norm();
      const double f = dist - radius;
      if (std::abs(f) <= tolerance) {
        CurveHit hit{u, d[0], std::abs(f), iter};
        return hit;
      }
      const double fp = dist > 0 ? r.dot(d[1]) / dist : 0.0;
      if (!(fp > 0)) break;  // moving towards the centre: not the outward crossing
      u -= f / fp;
      if (!(u > u_from && u <= umax)) break;
    }
  }
  // March forward in steps of about radius / 4 of arc length until h changes sign, then Illinois regula falsi.
  double ua = u_from;
  double ha = h(ua);
  if (ha >= 0.0) {
    if (ha <= tolerance) return CurveHit{ua, point(ua), ha, 0};
  }
  double ub = ua;
  double hb = ha;
  int iterations = 0;
  while (true) {
    derivatives(ua, 1, d);
    const double speed = std::max(d[1].norm(), 1e-9);
    ub = std::min(ua + 0.25 * radius / speed, umax);
    hb = h(ub);
    ++iterations;
    if ((ha < 0) != (hb < 0)) break;
    if (ub >= umax) return std::nullopt;
    ua = ub;
    ha = hb;
  }
  const auto root = illinoisRoot(h, ua, ha, ub, hb, tolerance, 200, &iterations);
  return CurveHit{root.first, point(root.first), std::abs(root.second), iterations};
}

std::optional<CurveHit> CubicBSpline::intersectSegmentSurface(const SegmentSurface& surface, double u_from,
                                                              double tolerance, int max_iterations,
                                                              double u_guess) const {
  const Eigen::Vector3d origin = surface.frame.translation();
  const Eigen::Isometry3d to_segment = surface.frame.inverse();
  auto g = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = to_segment * p;
    // sqrt rather than std::hypot: metre-scale values cannot overflow, and hypot's care costs 20 ns a call here.
    const double radial = std::sqrt(q.x() * q.x() + q.y() * q.y()) - surface.l1;
    return std::sqrt(radial * radial + q.z() * q.z()) - surface.l2;
  };
  const double sphere_tolerance = std::max(0.25 * tolerance, 1e-9);
  int iterations = 0;
  // Warm start (our addition): Newton on g(P(u)) from u_guess.  Inside the FTL and hybrid loops the guess is the
  // node of a nearby configuration, so this converges in one or two steps; the thesis's bracketing below runs only
  // when it does not (no guess, no convergence, or a root outside the r_min ... r_max shell, i.e. another crossing).
  if (std::isfinite(u_guess) && u_guess > u_from) {
    const Eigen::Matrix3d rt = to_segment.linear();
    double u = std::min(u_guess, maxParameter());
    Eigen::Vector3d d[2];
    for (int k = 0; k < 6; ++k) {
      derivatives(u, 1, d);
      const Eigen::Vector3d q = to_segment * d[0];
      const double rho = std::sqrt(q.x() * q.x() + q.y() * q.y());
      const double h = std::sqrt((rho - surface.l1) * (rho - surface.l1) + q.z() * q.z());
      if (!(rho > 1e-12 && h > 1e-12)) break;
      const double gu = h - surface.l2;
      ++iterations;
      if (std::abs(gu) <= tolerance) {
        const double r = (d[0] - origin).norm();
        if (u > u_from && r <= surface.rMax() + tolerance && r >= surface.rMin() - tolerance) {
          return CurveHit{u, d[0], std::abs(gu), iterations};
        }
        break;
      }
      const double c = (rho - surface.l1) / (h * rho);
      const Eigen::Vector3d grad_q(c * q.x(), c * q.y(), q.z() / h);
      const double slope = grad_q.dot(rt * d[1]);  // dg/du
      if (!(std::abs(slope) > 1e-12)) break;
      const double u_next = u - gu / slope;
      if (!(u_next > u_from && u_next <= maxParameter())) break;
      u = u_next;
    }
  }
  // Outer bracket: the r_max sphere (every point there lies outside the torus tube, so g >= 0).
  double u_hi;
  double g_hi;
  std::optional<CurveHit> hi = intersectSphere(origin, surface.rMax(), u_from, sphere_tolerance, u_guess);
  if (hi) {
    u_hi = hi->u;
    g_hi = g(hi->point);
    iterations += hi->iterations;
  } else {
    u_hi = maxParameter();
    g_hi = g(point(u_hi));
    if (g_hi < -tolerance) return std::nullopt;  // the curve ends inside the reachable shell
    if (g_hi <= tolerance) return CurveHit{u_hi, point(u_hi), std::abs(g_hi), iterations};
  }
  // Inner bracket: the r_min sphere, if the curve is inside the tube there; otherwise it climbs steeper than the
  // distal joint can follow and the crossing lies between the segment origin and the r_min sphere.
  double u_lo = u_from;
  double g_lo = g(point(u_from));
  const double guess_lo =
      std::isfinite(u_guess) ? u_from + (u_guess - u_from) * surface.rMin() / surface.rMax() : u_guess;
  std::optional<CurveHit> lo = intersectSphere(origin, surface.rMin(), u_from, sphere_tolerance, guess_lo);
  if (lo && lo->u < u_hi) {
    iterations += lo->iterations;
    const double g_min = g(lo->point);
    if (g_min <= 0) {
      u_lo = lo->u;
      g_lo = g_min;
    }
  }
  if (std::abs(g_hi) <= tolerance) return CurveHit{u_hi, point(u_hi), std::abs(g_hi), iterations};
  if (std::abs(g_lo) <= tolerance) return CurveHit{u_lo, point(u_lo), std::abs(g_lo), iterations};
  if (g_lo > 0) return std::nullopt;  // not bracketed: the segment origin is outside the tube
  // Secant rule of eq. 3-32, u3 = (u1 d2 + u2 d1) / (d1 + d2) with d the distances to S (regula falsi).
  const auto root = illinoisRoot([&](double u) { return g(point(u)); }, u_lo, g_lo, u_hi, g_hi, tolerance,
                                 max_iterations, &iterations);
  return CurveHit{root.first, point(root.first), std::abs(root.second), iterations};
}

void CubicBSpline::appendControlPoint(const Eigen::Vector3d& p) {
  if (!finite(p)) throw BSplineError("appended control point is not finite");
  const double leg = (p - control_points_.back()).norm();
  if (!(leg > 1e-12)) throw BSplineError("appended control point coincides with the last one");
  const double end = knots_.back();
  knots_.push_back(end + leg);
  // The old end knot stays once, now interior; the three before the new last one move to the new end.
  for (int i = 1; i <= kP; ++i) knots_[knots_.size() - 1 - i] = end + leg;
  control_points_.push_back(p);
  arc_table_valid_ = false;
  buildSpanReciprocals();
}

void CubicBSpline::removeLastControlPoint() {
  if (control_points_.size() <= 4) throw BSplineError("cannot remove a control point: 4 is the minimum");
  const std::size_t n = control_points_.size();
  const double last_interior = knots_[n - 1];
  control_points_.pop_back();
  knots_.erase(knots_.begin() + static_cast<long>(n - 1));
  for (int i = 0; i <= kP; ++i) knots_[knots_.size() - 1 - i] = last_interior;
  arc_table_valid_ = false;
  buildSpanReciprocals();
}

void CubicBSpline::setControlPoint(std::size_t index, const Eigen::Vector3d& p) {
  if (index >= control_points_.size())
    throw BSplineError("control point index " + std::to_string(index) + " out of range");
  if (!finite(p)) throw BSplineError("control point " + std::to_string(index) + " is not finite");
  control_points_[index] = p;
  arc_table_valid_ = false;
}

}  // namespace snake_kinematics
