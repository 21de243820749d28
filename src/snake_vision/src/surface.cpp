#include "snake_vision/surface.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "snake_kinematics/bspline.h"

namespace snake_vision {

namespace {

using snake_common::require;
using Vec3 = Eigen::Vector3d;

std::string key(const std::string& prefix, const std::string& k) { return prefix.empty() ? k : prefix + "." + k; }

void requireFinite(const std::vector<Vec3>& points, std::size_t minimum, const std::string& what) {
  if (points.size() < minimum)
    throw SurfaceError(what + " needs at least " + std::to_string(minimum) + " points, got " +
                       std::to_string(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite()) throw SurfaceError(what + ": point " + std::to_string(i) + " is not finite");
}

// Centroid and principal axes (columns, ascending variance) of a cloud.
void principalAxes(const std::vector<Vec3>& points, Vec3* centroid, Eigen::Matrix3d* axes, Vec3* variances) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : points) c += p;
  c /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& p : points) cov += (p - c) * (p - c).transpose();
  cov /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  *centroid = c;
  *axes = es.eigenvectors();
  *variances = es.eigenvalues();
}

// Two unit vectors completing a unit vector to a right-handed frame (b1 x b2 = a).
void completeFrame(const Vec3& a, Vec3* b1, Vec3* b2) {
  const Vec3 t = std::fabs(a.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  *b1 = (t - t.dot(a) * a).normalized();
  *b2 = a.cross(*b1);
}

struct Cylinder {
  Vec3 point = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  double radius = 0.0;
};

double cylinderCost(const std::vector<Vec3>& points, const Cylinder& c) {
  double s = 0.0;
  for (const Vec3& p : points) {
    const Vec3 d = p - c.point;
    const double r = (d - d.dot(c.axis) * c.axis).norm() - c.radius;
    s += r * r;
  }
  return s;
}

// Circle through the points projected on the plane normal to `axis` (Kasa's algebraic fit): the start of LM.
bool initialCylinder(const std::vector<Vec3>& points, const Vec3& axis, Cylinder* out) {
  Vec3 b1, b2;
  completeFrame(axis, &b1, &b2);
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (const Vec3& p : points) {
    const double x = p.dot(b1), y = p.dot(b2);
    const Eigen::Vector3d row(x, y, 1.0);
    ata += row * row.transpose();
    atb += row * (-(x * x + y * y));
  }
  const Eigen::Vector3d s = ata.ldlt().solve(atb);
  const double cx = -0.5 * s[0], cy = -0.5 * s[1];
  const double r2 = cx * cx + cy * cy - s[2];
  if (!(r2 > 0.0) || !std::isfinite(r2)) return false;
  out->axis = axis;
  out->point = cx * b1 + cy * b2;
  out->radius = std::sqrt(r2);
  return true;
}

// Levenberg-Marquardt on (axis tilt a1, a2, axis shift s1, s2, radius), re-linearised about the current cylinder.
Cylinder refineCylinder(const std::vector<Vec3>& points, Cylinder c, int iterations) {
  double lambda = 1e-3;
  double cost = cylinderCost(points, c);
  const auto moved = [&](const Cylinder& base, const Eigen::Matrix<double, 5, 1>& x) {
    Vec3 b1, b2;
    completeFrame(base.axis, &b1, &b2);
    Cylinder n;
    n.axis = (base.axis + x[0] * b1 + x[1] * b2).normalized();
    n.point = base.point + x[2] * b1 + x[3] * b2;
    n.radius = base.radius + x[4];
    return n;
  };
  for (int it = 0; it < iterations; ++it) {
    Vec3 b1, b2;
    completeFrame(c.axis, &b1, &b2);
    Eigen::Matrix<double, 5, 5> jtj = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> jtr = Eigen::Matrix<double, 5, 1>::Zero();
    for (const Vec3& p : points) {
      // Analytic derivatives of r = |d - (d.a) a| - R at the current cylinder (d = p - c).
      const Vec3 d = p - c.point;
      const double along = d.dot(c.axis);
      const Vec3 radial = d - along * c.axis;
      const double rho = radial.norm();
      if (!(rho > 1e-12)) continue;
      const Vec3 unit = radial / rho;
      Eigen::Matrix<double, 5, 1> j;
      j[0] = -along * unit.dot(b1);  // axis tilt towards b1
      j[1] = -along * unit.dot(b2);
      j[2] = -unit.dot(b1);  // axis shift
      j[3] = -unit.dot(b2);
      j[4] = -1.0;
      const double r = rho - c.radius;
      jtj += j * j.transpose();
      jtr += j * r;
    }
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::Matrix<double, 5, 5> a = jtj;
      a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12);
      const Eigen::Matrix<double, 5, 1> step = -a.ldlt().solve(jtr);
      const Cylinder n = moved(c, step);
      const double nc = cylinderCost(points, n);
      if (std::isfinite(nc) && nc < cost) {
        const double gain = (cost - nc) / std::max(cost, 1e-300);
        c = n;
        cost = nc;
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
        if (gain < 1e-12) return c;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  return c;
}

// Basis of one direction at a parameter (values and derivatives up to 2).
snake_kinematics::CubicBasis basis(const std::vector<double>& knots, double t) {
  return snake_kinematics::cubicBasisAt(knots, t, 2);
}

// The height of a control net (nv controls per u row, index i * nv + j) on knots uk, vk at (u, v).
double netHeight(const std::vector<double>& uk, const std::vector<double>& vk, const std::vector<double>& control,
                 int nv, double u, double v) {
  const snake_kinematics::CubicBasis bu = snake_kinematics::cubicBasisAt(uk, u, 0);
  const snake_kinematics::CubicBasis bv = snake_kinematics::cubicBasisAt(vk, v, 0);
  double h = 0.0;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      h += bu.value[0][a] * bv.value[0][b] * control[static_cast<std::size_t>(bu.first + a) * nv + bv.first + b];
  return h;
}

// A control net on given knot vectors (cubic, clamped; interior knots may be triple: C0 creases).
struct ControlNet {
  std::vector<double> uk, vk;
  int nu = 0, nv = 0;
  std::vector<double> control;  // nu x nv, index i * nv + j

  double height(double u, double v) const { return netHeight(uk, vk, control, nv, u, v); }
};

// Greville abscissae of the controls (where each control's basis function peaks, about).
std::vector<double> greville(const std::vector<double>& t) {
  std::vector<double> g(t.size() - 4);
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = (t[i + 1] + t[i + 2] + t[i + 3]) / 3.0;
  return g;
}

// Controls that sit on a crease: an interior knot of multiplicity 3, where the surface is only C0.
std::vector<char> creaseControls(const std::vector<double>& t) {
  std::vector<char> c(t.size() - 4, 0);
  for (std::size_t i = 1; i + 1 < c.size(); ++i) c[i] = t[i + 1] == t[i + 2] && t[i + 2] == t[i + 3];
  return c;
}

// Coefficients of the m-th divided difference over the abscissae x[0..m], scaled by m! h^m: on uniform abscissae
// h apart the binomial differences (1, -1; 1, -2, 1; -1, 3, -3, 1), and on any spacing zero for a polynomial of
// degree < m (so a plane, or a constant curvature, is not pulled flat next to a crease's shorter spans).
void dividedDifference(const double* x, int m, double h, double* w) {
  double scale = 1.0;
  for (int k = 1; k <= m; ++k) scale *= k * h;
  for (int j = 0; j <= m; ++j) {
    double prod = 1.0;
    for (int l = 0; l <= m; ++l)
      if (l != j) prod *= x[j] - x[l];
    w[j] = scale / prod;
  }
}

// Whether the stencil over controls first ... first + m crosses a crease (a crease control inside it, not at an
// end): such a difference would penalise the kink the crease is there to allow.
bool crossesCrease(const std::vector<char>& crease, int first, int m) {
  for (int i = first + 1; i < first + m; ++i)
    if (crease[static_cast<std::size_t>(i)]) return true;
  return false;
}

// Least squares of the heights with the bending term on the net's knots (nu, nv and control are set); @p used gets
// the number of points used.
void solveNet(const std::vector<Vec3>& uvh, const std::vector<char>& use, double smoothing, ControlNet* net,
              std::size_t* used_out) {
  net->nu = static_cast<int>(net->uk.size()) - 4;
  net->nv = static_cast<int>(net->vk.size()) - 4;
  const int nu = net->nu, nv = net->nv, n = nu * nv;
  // The differences' scale: the mean span (the spacing of uniform knots).
  const double hu = (net->uk.back() - net->uk.front()) / (nu - 3), hv = (net->vk.back() - net->vk.front()) / (nv - 3);
  // Bending term: third differences (the change of curvature) of the control net over the controls' Greville
  // abscissae: a surface of constant curvature, a plane, a saddle, the wall of a pipe about any base, is not pulled
  // flat; noise and ripples are. Differences across a crease are left out.
  const std::vector<double> gu = greville(net->uk), gv = greville(net->vk);
  const std::vector<char> cu = creaseControls(net->uk), cv = creaseControls(net->vk);
  std::vector<Eigen::Triplet<double>> bend_terms;  // summed by setFromTriplets
  double wu[4][4], wv[4][4];                       // [m][j]: m-th difference at the current i / j
  for (int i = 0; i < nu; ++i) {
    for (int m = 1; m <= 3; ++m)
      if (i + m < nu) dividedDifference(&gu[static_cast<std::size_t>(i)], m, hu, wu[m]);
    for (int j = 0; j < nv; ++j) {
      for (int m = 1; m <= 3; ++m)
        if (j + m < nv) dividedDifference(&gv[static_cast<std::size_t>(j)], m, hv, wv[m]);
      const int k = i * nv + j;
      // A stencil of (mu + 1) x (mv + 1) controls from (i, j), weight w.
      const auto add = [&](int mu, int mv, double w) {
        if (i + mu >= nu || j + mv >= nv || crossesCrease(cu, i, mu) || crossesCrease(cv, j, mv)) return;
        for (int a = 0; a <= mu * (mv + 1) + mv; ++a) {
          const int ai = a / (mv + 1), aj = a % (mv + 1);
          const double ca = (mu ? wu[mu][ai] : 1.0) * (mv ? wv[mv][aj] : 1.0);
          for (int b = 0; b <= mu * (mv + 1) + mv; ++b) {
            const int bi = b / (mv + 1), bj = b % (mv + 1);
            const double cb = (mu ? wu[mu][bi] : 1.0) * (mv ? wv[mv][bj] : 1.0);
            bend_terms.emplace_back(k + ai * nv + aj, k + bi * nv + bj, w * ca * cb);
          }
        }
      };
      add(3, 0, 1.0);
      add(0, 3, 1.0);
      add(2, 1, 3.0);  // d3 / du2 dv
      add(1, 2, 3.0);  // d3 / du dv2
    }
  }
  Eigen::SparseMatrix<double> bend(n, n);
  bend.setFromTriplets(bend_terms.begin(), bend_terms.end());
  // Normal equations in band form: control k = i nv + j couples only with (i + di, j + dj), |di|, |dj| <= 3, so
  // row k keeps 7 x 7 slots (a dense n x n matrix was most of the fit's time and memory at 5 mm knots).
  constexpr int kSlots = 49;
  std::vector<double> band(static_cast<std::size_t>(n) * kSlots, 0.0);
  Eigen::VectorXd atb = Eigen::VectorXd::Zero(n);
  std::size_t used = 0;
  for (std::size_t p = 0; p < uvh.size(); ++p) {
    if (!use[p]) continue;
    ++used;
    const snake_kinematics::CubicBasis bu = snake_kinematics::cubicBasisAt(net->uk, uvh[p].x(), 0);
    const snake_kinematics::CubicBasis bv = snake_kinematics::cubicBasisAt(net->vk, uvh[p].y(), 0);
    double w[16];
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) w[a * 4 + b] = bu.value[0][a] * bv.value[0][b];
    for (int a = 0; a < 16; ++a) {
      const int row = (bu.first + a / 4) * nv + bv.first + a % 4;
      atb[row] += w[a] * uvh[p].z();
      double* slots = &band[static_cast<std::size_t>(row) * kSlots];
      for (int b = 0; b < 16; ++b) slots[(b / 4 - a / 4 + 3) * 7 + (b % 4 - a % 4 + 3)] += w[a] * w[b];
    }
  }
  if (used < 16) throw SurfaceError("fewer than 16 points left after outlier removal");
  *used_out = used;
  const double weight = smoothing * static_cast<double>(used) / n;
  double diagonal_mean = 0.0;
  for (int k = 0; k < n; ++k) diagonal_mean += band[static_cast<std::size_t>(k) * kSlots + 24];
  diagonal_mean /= n;
  std::vector<Eigen::Triplet<double>> terms;
  terms.reserve(static_cast<std::size_t>(n) * 16);
  for (int k = 0; k < n; ++k) {
    const int i = k / nv, j = k % nv;
    // Controls with no data and no neighbours: a tiny diagonal keeps the system definite.
    terms.emplace_back(k, k, 1e-9 * (diagonal_mean + 1e-30));
    for (int slot = 0; slot < kSlots; ++slot) {
      const double a = band[static_cast<std::size_t>(k) * kSlots + slot];
      if (a == 0.0) continue;
      const int i2 = i + slot / 7 - 3, j2 = j + slot % 7 - 3;
      terms.emplace_back(k, i2 * nv + j2, a);
    }
  }
  Eigen::SparseMatrix<double> sparse(n, n);
  sparse.setFromTriplets(terms.begin(), terms.end());
  sparse += weight * bend;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(sparse);
  if (solver.info() != Eigen::Success) throw SurfaceError("the least-squares system is singular");
  const Eigen::VectorXd c = solver.solve(atb);
  if (!c.allFinite()) throw SurfaceError("the least-squares solution is not finite");
  net->control.assign(c.data(), c.data() + n);
}

// Clamped knots of @p controls uniform controls over [lo, hi], with a triple knot at each crease (the nearest
// uniform interior knot, when within half a span, moved there): the surface is C0 across it, the spans stay about
// as long as the others. Creases within half a span of an end are left out.
std::vector<double> knotsWithCreases(int controls, double lo, double hi, const std::vector<double>& creases) {
  std::vector<double> t = snake_kinematics::clampedUniformKnots(controls, lo, hi);
  if (creases.empty()) return t;
  const int spans = controls - 3;
  const double h = (hi - lo) / spans;
  std::vector<double> interior(t.begin() + 4, t.end() - 4);
  std::vector<double> added;
  for (const double c : creases) {
    if (c < lo + 0.5 * h || c > hi - 0.5 * h) continue;
    auto nearest = std::min_element(interior.begin(), interior.end(),
                                    [&](double a, double b) { return std::fabs(a - c) < std::fabs(b - c); });
    if (nearest != interior.end() && std::fabs(*nearest - c) <= 0.5 * h) interior.erase(nearest);
    added.insert(added.end(), 3, c);
  }
  interior.insert(interior.end(), added.begin(), added.end());
  std::sort(interior.begin(), interior.end());
  std::vector<double> out(4, lo);
  out.insert(out.end(), interior.begin(), interior.end());
  out.insert(out.end(), 4, hi);
  return out;
}

// One toe of a cap whose cross-section arc (centre (xc, hc), radius^2 r2; x across the band from @p c) is known:
// its distance from the arc's centre on @p side (+1, -1). An arc meets the base where its extrapolation does: on a
// flat-topped cap (steep or vertical sides, as pipe_girth_weld's band) 2-3 mm beyond the sides, over base metal the
// data show level, and a crease there bends that base metal. So the toe is where the data reach the base: first the
// step of the profile "the arc inside, the base outside" that fits the heights on that side best (least squares
// over the points from the centre to 4 mm past the arc's toe, strays above the cap and points below the base's
// noise left out), then out to the last point above the noise, and beyond it as far as a flank at the arc's toe
// angle takes to rise to the noise. On a round cap that is the arc's toe or just inside it. Never beyond the arc's
// toe, so stray points beside the cap cannot move it out.
double toeWhereDataLeaveBase(const std::vector<Vec3>& uvh, const std::vector<double>& off, const Eigen::Vector2d& c,
                             const Eigen::Vector2d& across, double xc, double hc, double r2, int side, double threshold,
                             double stray) {
  const double half = std::sqrt(r2 - hc * hc);
  // (distance from the centre on this side, height), nearest first.
  std::vector<std::pair<double, double>> profile;
  for (std::size_t p = 0; p < uvh.size(); ++p) {
    const double d = side * ((uvh[p].head<2>() - c).dot(across) - xc);
    if (d >= 0.0 && d <= half + 0.004 && off[p] >= -threshold && off[p] <= stray) profile.emplace_back(d, off[p]);
  }
  std::sort(profile.begin(), profile.end());
  const auto arc = [&](double d) { return d < half ? hc + std::sqrt(r2 - d * d) : 0.0; };
  // The cost of a step at t: the points nearer than t against the arc, the others against the base (0). Steps at
  // the points' distances (within the arc's toe), from the outermost in: the cost changes by one point at a time.
  double cost = 0.0;
  for (const auto& q : profile) cost += q.second * q.second;  // every point against the base: a step at 0
  std::vector<double> prefix(profile.size() + 1, 0.0);        // prefix[k]: the change of the k nearest to the arc
  for (std::size_t k = 0; k < profile.size(); ++k) {
    const double on_arc = profile[k].second - arc(profile[k].first);
    prefix[k + 1] = prefix[k] + on_arc * on_arc - profile[k].second * profile[k].second;
  }
  double best_t = half, best = std::numeric_limits<double>::infinity();
  for (std::size_t k = profile.size() + 1; k-- > 0;) {
    // The step just beyond point k - 1 (k points on the arc), at the midpoint to the next point, not beyond half.
    const double t = k == 0                ? 0.0
                     : k == profile.size() ? half
                                           : std::min(half, 0.5 * (profile[k - 1].first + profile[k].first));
    if (t > half) continue;
    const double c_k = cost + prefix[k];
    if (c_k < best - 1e-15) {
      best = c_k;
      best_t = t;
    }
  }
  // The step lies partway down the side (the voxels smear a steep side over their width), and the heights within
  // the noise of the base cannot be told from it: the toe is the outermost point still above the noise beyond the
  // step (within the arc's toe), and then as far again as a flank at the arc's toe angle takes to rise to the noise
  // (threshold / tan(angle), the arc's slope at its toe being half / |hc|).
  double toe = best_t;
  for (const auto& q : profile)
    if (q.first > best_t && q.first <= half && q.second > threshold) toe = q.first;
  toe += threshold * std::fabs(hc) / half;
  return std::clamp(toe, 0.5 * half, half);
}

// The bead's line, refined against its cross-section: the turn (within +-1.5 deg) and the shift across that fit the
// heights of the points within 4 mm of the arc's toes best, the model being the arc (centre (xc, hc), radius^2 r2,
// x across from @p c) above the base and the base (0) beyond it; a grid search, then a finer one round the best.
// The band's centre line (centreLine) leans where one flank is seen more obliquely than the other along the bead:
// 0.33 deg off the plate's weld in make bench-vision, which put one toe line's end 0.5 mm onto the flank and the
// flank's last 0.5 mm on the base metal's side of the crease, bending the base metal there (2.3 deg at 2 mm from the
// toe). The fit of the whole profile is not led by the middle of the band. @p c and @p across are updated.
void alignToArc(const std::vector<Vec3>& uvh, const std::vector<double>& off, double xc, double hc, double r2,
                double threshold, double stray, Eigen::Vector2d* c, Eigen::Vector2d* across) {
  const double half = std::sqrt(r2 - hc * hc);
  const Eigen::Vector2d along(-across->y(), across->x());
  // (along, across) of the points in the band, and their heights.
  std::vector<Eigen::Vector3d> band;
  for (std::size_t p = 0; p < uvh.size(); ++p) {
    const Eigen::Vector2d d = uvh[p].head<2>() - *c;
    const double x = d.dot(*across) - xc;
    if (std::fabs(x) <= half + 0.004 && off[p] >= -3.0 * threshold && off[p] <= stray)
      band.emplace_back(d.dot(along), x, off[p]);
  }
  if (band.size() < 50) return;
  const double radius = std::sqrt(r2);
  const auto cost = [&](double turn, double shift) {
    double sum = 0.0;
    for (const Eigen::Vector3d& q : band) {
      const double x = q.y() - turn * q.x() - shift;  // small turns: across' = across - turn * along
      const double model = std::fabs(x) < half ? hc + std::sqrt(radius * radius - x * x) : 0.0;
      sum += (q.z() - model) * (q.z() - model);
    }
    return sum;
  };
  double best_turn = 0.0, best_shift = 0.0, best = cost(0.0, 0.0);
  const auto search = [&](double turn0, double turn_span, double turn_step, double shift0, double shift_span,
                          double shift_step) {
    for (double t = turn0 - turn_span; t <= turn0 + turn_span + 1e-12; t += turn_step)
      for (double sh = shift0 - shift_span; sh <= shift0 + shift_span + 1e-12; sh += shift_step) {
        const double k = cost(t, sh);
        if (k < best) {
          best = k;
          best_turn = t;
          best_shift = sh;
        }
      }
  };
  constexpr double kDeg = M_PI / 180.0;
  search(0.0, 1.5 * kDeg, 0.05 * kDeg, 0.0, 0.001, 1e-4);
  search(best_turn, 0.05 * kDeg, 0.005 * kDeg, best_shift, 1e-4, 1e-5);
  *c += best_shift * *across;
  *across = (*across - best_turn * along).normalized();
}

// The bead's centre line, through the middles (between the 5th and 95th percentiles across) of 10 mm slices along
// it, least squares over the slices with 5 points or more within @p margin of the line. The band's principal axis
// leans towards its diagonal where its ends are cut obliquely (by the views' or the crop's edges): 0.63 deg off the
// plate's weld in make bench-vision, which took one end of each toe line 0.5 mm across the true toe (0.33 deg with
// the slices). @p c (a point on the line) and @p across (its unit normal) are updated.
void centreLine(const std::vector<Vec3>& uvh, const std::vector<std::size_t>& bead, double margin, Eigen::Vector2d* c,
                Eigen::Vector2d* across) {
  constexpr double kSlice = 0.01;
  const Eigen::Vector2d along(-across->y(), across->x());
  std::map<long, std::vector<double>> slices;
  for (const std::size_t p : bead) {
    const Eigen::Vector2d d = uvh[p].head<2>() - *c;
    if (std::fabs(d.dot(*across)) <= margin)
      slices[std::lround(std::floor(d.dot(along) / kSlice))].push_back(d.dot(*across));
  }
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atb = Eigen::Vector2d::Zero();
  int used = 0;
  for (auto& [slice, xs] : slices) {
    if (xs.size() < 5) continue;
    std::sort(xs.begin(), xs.end());
    const double middle = 0.5 * (xs[xs.size() / 20] + xs[xs.size() - 1 - xs.size() / 20]);
    const Eigen::Vector2d row(1.0, (static_cast<double>(slice) + 0.5) * kSlice);
    ata += row * row.transpose();
    atb += row * middle;
    ++used;
  }
  if (used < 3) return;
  const Eigen::Vector2d ab = ata.ldlt().solve(atb);  // across = ab[0] + ab[1] along
  if (!ab.allFinite()) return;
  *c += ab[0] * *across;
  *across = (*across - ab[1] * along).normalized();
}

// Toes of a bead (a weld cap, raised or sunken) found in the heights: the points well off the base (the median
// height) form a long straight thin band; a circular arc fitted to its cross-section meets the base level at the
// toes, creases where the arc's slope there is steeper than crease_angle_deg. @p across gets the unit direction
// across the band in (u, v); the toes are positions along it (u, v dotted with it). None: no bead, or a bead too
// flat, too short or too wide to be one.
std::vector<double> findBeadToes(const std::vector<Vec3>& uvh, const SurfaceFitOptions& o, Eigen::Vector2d* across) {
  std::vector<double> h(uvh.size());
  for (std::size_t p = 0; p < uvh.size(); ++p) h[p] = uvh[p].z();
  std::vector<double> sorted = h;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double base = sorted[sorted.size() / 2];
  for (double& x : sorted) x = std::fabs(x - base);
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double sigma = 1.4826 * sorted[sorted.size() / 2];
  const double threshold = std::max(5.0 * sigma, 3e-4);
  for (const int sign : {1, -1}) {  // a raised bead, then a sunken one
    // The bead's points: above the noise and above a third of the bead's height (the 99th percentile of the
    // points above the noise), so that stray points beside it do not widen the band; points more than 4 times the
    // median of those above the noise off the base are stray returns (a cap is not that much higher at its crown).
    std::vector<double> off(uvh.size()), above;
    for (std::size_t p = 0; p < uvh.size(); ++p) {
      off[p] = sign * (h[p] - base);
      if (off[p] > threshold) above.push_back(off[p]);
    }
    if (above.size() < 30) continue;
    std::nth_element(above.begin(), above.begin() + static_cast<long>(above.size() / 2), above.end());
    const double stray = 4.0 * above[above.size() / 2];
    above.erase(std::remove_if(above.begin(), above.end(), [&](double x) { return x > stray; }), above.end());
    const std::size_t k99 = above.size() - 1 - above.size() / 100;
    std::nth_element(above.begin(), above.begin() + static_cast<long>(k99), above.end());
    const double peak = above[k99];
    const double level = std::max(threshold, peak / 3.0);
    std::vector<std::size_t> bead;
    for (std::size_t p = 0; p < uvh.size(); ++p)
      if (off[p] > level && off[p] <= stray) bead.push_back(p);
    if (bead.size() < 30 || bead.size() < uvh.size() / 50) continue;
    // Its line: principal axes, then again over the points within 3 sigma of the line (strays left out).
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
    for (int round = 0; round < 2; ++round) {
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
      std::size_t m = 0;
      for (const std::size_t p : bead) {
        if (round == 1 &&
            std::fabs((uvh[p].head<2>() - c).dot(es.eigenvectors().col(0))) > 3.0 * std::sqrt(es.eigenvalues()[0]))
          continue;
        mean += uvh[p].head<2>();
        cov += uvh[p].head<2>() * uvh[p].head<2>().transpose();
        ++m;
      }
      if (m < 30) break;
      mean /= static_cast<double>(m);
      cov = cov / static_cast<double>(m) - mean * mean.transpose();
      c = mean;
      es.compute(cov);
    }
    if (!(es.eigenvalues()[1] > 25.0 * es.eigenvalues()[0])) continue;  // not a long thin band
    *across = es.eigenvectors().col(0);
    centreLine(uvh, bead, 3.0 * std::sqrt(es.eigenvalues()[0]), &c, across);
    // The cross-section: a circular arc (a weld cap) fitted to the bead's points above a fifth of its height
    // within 3 sigma of its band's line (algebraic circle fit of (x, h), x across the band), then again without the
    // points more than 3 times their median distance off the first arc (strays beside the bead): the toes are
    // where it meets the base level.
    const double bottom = std::max(threshold, 0.2 * peak), margin = 3.0 * std::sqrt(es.eigenvalues()[0]);
    double xc = 0.0, hc = 0.0, r2 = 0.0, keep = std::numeric_limits<double>::infinity();
    for (int round = 0; round < 2; ++round) {
      Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
      Eigen::Vector3d atb = Eigen::Vector3d::Zero();
      std::vector<double> distances;
      for (std::size_t p = 0; p < uvh.size(); ++p) {
        if (off[p] < bottom || off[p] > stray) continue;
        const double x = (uvh[p].head<2>() - c).dot(*across);
        if (std::fabs(x) > margin) continue;
        const double d = round == 0 ? 0.0 : std::fabs(std::hypot(x - xc, off[p] - hc) - std::sqrt(r2));
        if (d > keep) continue;
        distances.push_back(d);
        const Eigen::Vector3d row(x, off[p], 1.0);
        ata += row * row.transpose();
        atb += row * (-(x * x + off[p] * off[p]));
      }
      if (distances.size() < 20) break;
      const Eigen::Vector3d def = ata.ldlt().solve(atb);
      xc = -0.5 * def[0];
      hc = -0.5 * def[1];
      r2 = xc * xc + hc * hc - def[2];
      if (!(r2 > 0.0) || !std::isfinite(r2)) break;
      // The distances of the points to this arc: the second round keeps those within 3 times their median.
      std::vector<double> dist;
      for (std::size_t p = 0; p < uvh.size(); ++p) {
        if (off[p] < bottom || off[p] > stray) continue;
        const double x = (uvh[p].head<2>() - c).dot(*across);
        if (std::fabs(x) <= margin) dist.push_back(std::fabs(std::hypot(x - xc, off[p] - hc) - std::sqrt(r2)));
      }
      std::nth_element(dist.begin(), dist.begin() + static_cast<long>(dist.size() / 2), dist.end());
      keep = std::max(3.0 * dist[dist.size() / 2], 1e-5);
    }
    if (!(r2 > hc * hc) || !std::isfinite(r2)) continue;
    const double half = std::sqrt(r2 - hc * hc), radius = std::sqrt(r2);
    // The flank's slope at the toe: the angle of the kink (the base is level there).
    if (std::asin(std::min(1.0, half / radius)) < o.crease_angle_deg * M_PI / 180.0) continue;
    alignToArc(uvh, off, xc, hc, r2, threshold, stray, &c, across);
    const double at = c.dot(*across) + xc;
    return {at - toeWhereDataLeaveBase(uvh, off, c, *across, xc, hc, r2, -1, threshold, stray),
            at + toeWhereDataLeaveBase(uvh, off, c, *across, xc, hc, r2, 1, threshold, stray)};
  }
  return {};
}

}  // namespace

void SurfaceFitOptions::validate(const std::string& prefix) const {
  require(snake_common::finiteIn(knot_spacing, 1e-3, 1.0), key(prefix, "knot_spacing"), "must be in [0.001, 1] m");
  require(max_control_points >= 4 && max_control_points <= 200, key(prefix, "max_control_points"),
          "must be in [4, 200]");
  require(snake_common::finiteIn(smoothing, 0.0, 1e3), key(prefix, "smoothing"), "must be in [0, 1000]");
  require(axis_hint.allFinite(), key(prefix, "axis_hint"), "must be finite");
  require(cylinder_iterations >= 1 && cylinder_iterations <= 1000, key(prefix, "cylinder_iterations"),
          "must be in [1, 1000]");
  require(snake_common::finiteIn(support_cell, 1e-3, 0.5), key(prefix, "support_cell"), "must be in [0.001, 0.5] m");
  require(snake_common::finiteIn(crease_angle_deg, 0.0, 80.0), key(prefix, "crease_angle_deg"),
          "must be in [0, 80] deg (0: no creases)");
}

SurfaceFitOptions loadSurfaceFitOptions(const snake_common::OptionsReader& r) {
  SurfaceFitOptions o;
  o.base = r.getChoice("base", {{"plane", BaseShape::kPlane}, {"cylinder", BaseShape::kCylinder}}, o.base);
  o.knot_spacing = r.getInRange("knot_spacing", 1e-3, 1.0, o.knot_spacing);
  o.max_control_points = r.getInt("max_control_points", 4, 200, o.max_control_points);
  o.smoothing = r.getInRange("smoothing", 0.0, 1e3, o.smoothing);
  if (r.has("axis_hint")) {
    const std::vector<double> v = r.getFiniteList("axis_hint", 3);
    o.axis_hint = Vec3(v[0], v[1], v[2]);
  }
  o.cylinder_iterations = r.getInt("cylinder_iterations", 1, 1000, o.cylinder_iterations);
  o.support_cell = r.getInRange("support_cell", 1e-3, 0.5, o.support_cell);
  o.crease_angle_deg = r.getInRange("crease_angle_deg", 0.0, 80.0, o.crease_angle_deg);
  snake_common::validateIn(r, [&] { o.validate(r.path()); });
  return o;
}

Vec3 SurfaceBase::coordinates(const Vec3& p) const {
  const Vec3 d = p - origin;
  if (shape == BaseShape::kPlane) return Vec3(d.dot(e1), d.dot(e2), d.dot(normal));
  const double x = d.dot(e1), y = d.dot(e2);
  return Vec3(radius * std::atan2(y, x), d.dot(normal), std::hypot(x, y) - radius);
}

Vec3 SurfaceBase::point(double u, double v, double h) const {
  if (shape == BaseShape::kPlane) return origin + u * e1 + v * e2 + h * normal;
  const double t = u / radius;
  return origin + v * normal + (radius + h) * (std::cos(t) * e1 + std::sin(t) * e2);
}

SurfaceBase fitBasePlane(const std::vector<Vec3>& points, const Vec3& viewpoint) {
  requireFinite(points, 3, "a base plane");
  if (!viewpoint.allFinite()) throw SurfaceError("the viewpoint is not finite");
  Vec3 c, var;
  Eigen::Matrix3d axes;
  principalAxes(points, &c, &axes, &var);
  if (!(var[1] > 1e-12)) throw SurfaceError("the points lie on a line: no plane");
  SurfaceBase b;
  b.shape = BaseShape::kPlane;
  b.origin = c;
  b.normal = axes.col(0);
  if ((viewpoint - c).dot(b.normal) < 0.0) b.normal = -b.normal;
  b.e1 = axes.col(2);
  b.e2 = b.normal.cross(b.e1);
  return b;
}

SurfaceBase fitBaseCylinder(const std::vector<Vec3>& points, const Vec3& axis_hint, int iterations) {
  requireFinite(points, 6, "a base cylinder");
  if (!axis_hint.allFinite()) throw SurfaceError("the axis hint is not finite");
  Vec3 c, var;
  Eigen::Matrix3d axes;
  principalAxes(points, &c, &axes, &var);
  std::vector<Vec3> starts;
  if (axis_hint.norm() > 1e-9) {
    starts.push_back(axis_hint.normalized());
  } else {
    for (int k = 2; k >= 0; --k) starts.push_back(axes.col(k));  // the cloud's axes, widest spread first
  }
  // Centre the cloud for conditioning.
  std::vector<Vec3> local(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) local[i] = points[i] - c;
  bool found = false;
  Cylinder best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const Vec3& axis : starts) {
    Cylinder init;
    if (!initialCylinder(local, axis, &init)) continue;
    const Cylinder fit = refineCylinder(local, init, iterations);
    const double cost = cylinderCost(local, fit);
    if (std::isfinite(cost) && fit.radius > 0.0 && std::isfinite(fit.radius) && cost < best_cost) {
      best = fit;
      best_cost = cost;
      found = true;
    }
  }
  if (!found) throw SurfaceError("no cylinder fits the points (are they on a pipe?)");
  // A cylinder must explain the cloud better than a plane does, else the cloud is flat (or too little of a pipe).
  const double cylinder_rms = std::sqrt(best_cost / static_cast<double>(points.size()));
  const double plane_rms = std::sqrt(std::max(var[0], 0.0));
  if (cylinder_rms > 0.8 * plane_rms) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the points are flat: a cylinder (radius %.3f m) fits them no better than a plane (rms %.3f vs %.3f "
                  "mm): use base: plane",
                  best.radius, cylinder_rms * 1e3, plane_rms * 1e3);
    throw SurfaceError(buf);
  }
  SurfaceBase b;
  b.shape = BaseShape::kCylinder;
  b.radius = best.radius;
  b.normal = best.axis;
  // Axis point nearest the centroid; e1 towards the cloud's mean radial direction (angles centred on 0).
  Vec3 p0 = best.point + c;
  p0 += (c - p0).dot(b.normal) * b.normal;
  b.origin = p0;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) {
    const Vec3 d = p - p0;
    mean += (d - d.dot(b.normal) * b.normal).normalized();
  }
  Vec3 b1, b2;
  completeFrame(b.normal, &b1, &b2);
  b.e1 = mean.norm() > 1e-9 ? Vec3(mean - mean.dot(b.normal) * b.normal).normalized() : b1;
  b.e2 = b.normal.cross(b.e1);
  return b;
}

BSplineSurface BSplineSurface::fit(const std::vector<Vec3>& points, const SurfaceFitOptions& options,
                                   const Vec3& viewpoint, FitReport* report) {
  options.validate();
  requireFinite(points, 16, "a B-spline surface");
  BSplineSurface s;
  s.base_ = options.base == BaseShape::kPlane ? fitBasePlane(points, viewpoint)
                                              : fitBaseCylinder(points, options.axis_hint, options.cylinder_iterations);
  std::vector<Vec3> uvh(points.size());
  double u0 = 0.0, u1 = 0.0, v0 = 0.0, v1 = 0.0;
  // The points' (u, v, h) on the base and their (u, v) range.
  const auto toParameters = [&]() {
    u0 = v0 = std::numeric_limits<double>::infinity();
    u1 = v1 = -u0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      uvh[i] = s.base_.coordinates(points[i]);
      u0 = std::min(u0, uvh[i].x());
      u1 = std::max(u1, uvh[i].x());
      v0 = std::min(v0, uvh[i].y());
      v1 = std::max(v1, uvh[i].y());
    }
  };
  toParameters();
  if (!(u1 - u0 > 1e-4 && v1 - v0 > 1e-4)) throw SurfaceError("the points span less than 0.1 mm in one direction");
  const auto count = [&](double span, double spacing) {
    return std::clamp(static_cast<int>(std::ceil(span / spacing)) + 3, 4, options.max_control_points);
  };
  std::vector<char> use(points.size(), 1);
  std::size_t used = 0;
  FitReport rep;
  if (options.crease_angle_deg > 0.0) {
    // Creases (weld toes) from the heights: on a plane the (u, v) axes are turned first so that v runs along the
    // bead (the toes then lie along constant u); on a cylinder the bead must run along u or v (a girth or a seam
    // weld) and the toes are lines of constant v or u.
    Eigen::Vector2d across;
    const std::vector<double> toes = findBeadToes(uvh, options, &across);
    if (!toes.empty()) {
      if (s.base_.shape == BaseShape::kPlane) {
        const Vec3 e1 = across.x() * s.base_.e1 + across.y() * s.base_.e2;
        s.base_.e1 = e1.normalized();
        s.base_.e2 = s.base_.normal.cross(s.base_.e1);
        // The toes were positions along `across` from the old origin: u of the new axes (same origin).
        rep.creases_u = toes;
        toParameters();
      } else if (std::fabs(across.x()) > std::cos(5.0 * M_PI / 180.0)) {
        rep.creases_u = toes;
        if (across.x() < 0)
          for (double& t : rep.creases_u) t = -t;
      } else if (std::fabs(across.y()) > std::cos(5.0 * M_PI / 180.0)) {
        rep.creases_v = toes;
        if (across.y() < 0)
          for (double& t : rep.creases_v) t = -t;
      }
    }
  }
  ControlNet net;
  net.uk = knotsWithCreases(count(u1 - u0, options.knot_spacing), u0, u1, rep.creases_u);
  net.vk = knotsWithCreases(count(v1 - v0, options.knot_spacing), v0, v1, rep.creases_v);
  for (int pass = 0; pass < 2; ++pass) {
    solveNet(uvh, use, options.smoothing, &net, &used);
    // Residuals along the height direction; the second pass leaves out points beyond 3 RMS (stray returns).
    std::vector<double> res;
    res.reserve(used);
    double ss = 0.0;
    for (std::size_t p = 0; p < points.size(); ++p) {
      if (!use[p]) continue;
      const double r = uvh[p].z() - net.height(uvh[p].x(), uvh[p].y());
      res.push_back(std::fabs(r));
      ss += r * r;
    }
    rep.points = used;
    rep.rms = std::sqrt(ss / static_cast<double>(used));
    std::vector<double> sorted = res;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(0.95 * (sorted.size() - 1)), sorted.end());
    rep.p95 = sorted[static_cast<std::size_t>(0.95 * (sorted.size() - 1))];
    rep.max = *std::max_element(res.begin(), res.end());
    if (pass == 0) {
      const double limit = std::max(3.0 * rep.rms, 1e-4);
      std::size_t k = 0;
      bool any = false;
      for (std::size_t p = 0; p < points.size(); ++p) {
        if (!use[p]) continue;
        if (res[k++] > limit) use[p] = 0, any = true;
      }
      if (!any) break;
    }
  }
  s.u_knots_ = std::move(net.uk);
  s.v_knots_ = std::move(net.vk);
  s.nu_ = net.nu;
  s.nv_ = net.nv;
  s.control_ = std::move(net.control);
  rep.control_u = s.nu_;
  rep.control_v = s.nv_;
  // Support mask: the cells (support_cell square in (u, v)) that hold data.
  s.cell_ = options.support_cell;
  s.mask_nu_ = std::max(1, static_cast<int>(std::ceil((u1 - u0) / s.cell_)));
  s.mask_nv_ = std::max(1, static_cast<int>(std::ceil((v1 - v0) / s.cell_)));
  s.mask_.assign(static_cast<std::size_t>(s.mask_nu_) * s.mask_nv_, 0);
  for (std::size_t p = 0; p < points.size(); ++p) {
    if (!use[p]) continue;
    const int i = std::clamp(static_cast<int>((uvh[p].x() - u0) / s.cell_), 0, s.mask_nu_ - 1);
    const int j = std::clamp(static_cast<int>((uvh[p].y() - v0) / s.cell_), 0, s.mask_nv_ - 1);
    s.mask_[static_cast<std::size_t>(i) * s.mask_nv_ + j] = 1;
  }
  if (report) *report = rep;
  return s;
}

void BSplineSurface::heightDerivatives(double u, double v, double out[6]) const {
  const snake_kinematics::CubicBasis bu = basis(u_knots_, u), bv = basis(v_knots_, v);
  for (int k = 0; k < 6; ++k) out[k] = 0.0;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) {
      const double c = control_[static_cast<std::size_t>(bu.first + a) * nv_ + bv.first + b];
      out[0] += bu.value[0][a] * bv.value[0][b] * c;
      out[1] += bu.value[1][a] * bv.value[0][b] * c;
      out[2] += bu.value[0][a] * bv.value[1][b] * c;
      out[3] += bu.value[2][a] * bv.value[0][b] * c;
      out[4] += bu.value[1][a] * bv.value[1][b] * c;
      out[5] += bu.value[0][a] * bv.value[2][b] * c;
    }
}

double BSplineSurface::height(double u, double v) const { return netHeight(u_knots_, v_knots_, control_, nv_, u, v); }

bool BSplineSurface::supported(double u, double v) const {
  if (u < uMin() || u > uMax() || v < vMin() || v > vMax()) return false;
  const int i = std::clamp(static_cast<int>((u - uMin()) / cell_), 0, mask_nu_ - 1);
  const int j = std::clamp(static_cast<int>((v - vMin()) / cell_), 0, mask_nv_ - 1);
  return mask_[static_cast<std::size_t>(i) * mask_nv_ + j] != 0;
}

SurfacePoint BSplineSurface::at(double u, double v) const {
  if (!std::isfinite(u) || !std::isfinite(v)) throw SurfaceError("at(): the parameters are not finite");
  SurfacePoint sp;
  sp.supported = supported(u, v);
  u = std::clamp(u, uMin(), uMax());
  v = std::clamp(v, vMin(), vMax());
  sp.u = u;
  sp.v = v;
  double h[6];
  heightDerivatives(u, v, h);
  Vec3 su, sv, suu, suv, svv, outward;
  const SurfaceBase& b = base_;
  if (b.shape == BaseShape::kPlane) {
    sp.point = b.point(u, v, h[0]);
    su = b.e1 + h[1] * b.normal;
    sv = b.e2 + h[2] * b.normal;
    suu = h[3] * b.normal;
    suv = h[4] * b.normal;
    svv = h[5] * b.normal;
    outward = b.normal;
  } else {
    const double r0 = b.radius, t = u / r0, radial = r0 + h[0];
    const Vec3 rho = std::cos(t) * b.e1 + std::sin(t) * b.e2;
    const Vec3 drho = -std::sin(t) * b.e1 + std::cos(t) * b.e2;
    sp.point = b.origin + v * b.normal + radial * rho;
    su = h[1] * rho + radial * drho / r0;
    sv = b.normal + h[2] * rho;
    suu = h[3] * rho + 2.0 * h[1] * drho / r0 - radial * rho / (r0 * r0);
    suv = h[4] * rho + h[2] * drho / r0;
    svv = h[5] * rho;
    outward = rho;
  }
  sp.du = su;
  sp.dv = sv;
  Vec3 n = su.cross(sv);
  if (!(n.norm() > 1e-12)) throw SurfaceError("degenerate tangent plane at u = " + std::to_string(u));
  n.normalize();
  if (n.dot(outward) < 0.0) n = -n;
  sp.normal = n;
  // Principal curvatures: II x = kappa I x; with the outward normal a convex surface has kappa < 0, so k = -kappa.
  Eigen::Matrix2d first, second;
  first << su.dot(su), su.dot(sv), su.dot(sv), sv.dot(sv);
  second << suu.dot(n), suv.dot(n), suv.dot(n), svv.dot(n);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> es(second, first);
  Eigen::Vector2d k = -es.eigenvalues();
  Eigen::Matrix2d dirs = es.eigenvectors();
  int i1 = std::fabs(k[0]) >= std::fabs(k[1]) ? 0 : 1;
  sp.k1 = k[i1];
  sp.k2 = k[1 - i1];
  sp.dir1 = (dirs(0, i1) * su + dirs(1, i1) * sv).normalized();
  sp.dir2 = (dirs(0, 1 - i1) * su + dirs(1, 1 - i1) * sv).normalized();
  return sp;
}

SurfacePoint BSplineSurface::closest(const Vec3& p, double* distance) const {
  if (!p.allFinite()) throw SurfaceError("closest(): the point is not finite");
  const Vec3 c = base_.coordinates(p);
  double u = std::clamp(c.x(), uMin(), uMax()), v = std::clamp(c.y(), vMin(), vMax());
  SurfacePoint sp = at(u, v);
  for (int it = 0; it < 12; ++it) {
    const Vec3 r = sp.point - p;
    Eigen::Matrix<double, 3, 2> j;
    j.col(0) = sp.du;
    j.col(1) = sp.dv;
    const Eigen::Vector2d step = -(j.transpose() * j).ldlt().solve(j.transpose() * r);
    const double nu = std::clamp(u + step[0], uMin(), uMax()), nv = std::clamp(v + step[1], vMin(), vMax());
    const bool small = std::fabs(nu - u) + std::fabs(nv - v) < 1e-10;
    u = nu;
    v = nv;
    sp = at(u, v);
    if (small) break;
  }
  if (distance) *distance = (p - sp.point).dot(sp.normal);
  return sp;
}

SurfaceMesh BSplineSurface::mesh(double step) const {
  if (!(step > 1e-4) || !std::isfinite(step)) throw SurfaceError("mesh(): the step must be > 0.1 mm");
  SurfaceMesh m;
  const int nu = std::max(2, static_cast<int>(std::ceil((uMax() - uMin()) / step)) + 1);
  const int nv = std::max(2, static_cast<int>(std::ceil((vMax() - vMin()) / step)) + 1);
  std::vector<int> index(static_cast<std::size_t>(nu) * nv, -1);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = uMin() + (uMax() - uMin()) * i / (nu - 1), v = vMin() + (vMax() - vMin()) * j / (nv - 1);
      if (!supported(u, v)) continue;
      const SurfacePoint sp = at(u, v);
      index[static_cast<std::size_t>(i) * nv + j] = static_cast<int>(m.vertices.size());
      m.vertices.push_back(sp.point);
      m.normals.push_back(sp.normal);
    }
  for (int i = 0; i + 1 < nu; ++i)
    for (int j = 0; j + 1 < nv; ++j) {
      const int a = index[static_cast<std::size_t>(i) * nv + j], b = index[static_cast<std::size_t>(i + 1) * nv + j];
      const int c = index[static_cast<std::size_t>(i + 1) * nv + j + 1],
                d = index[static_cast<std::size_t>(i) * nv + j + 1];
      if (a < 0 || b < 0 || c < 0 || d < 0) continue;
      // (u, v) -> du x dv is the outward side for both bases (the normal is oriented that way in at()).
      const Vec3 nrm = (m.vertices[b] - m.vertices[a]).cross(m.vertices[d] - m.vertices[a]);
      if (nrm.dot(m.normals[a]) >= 0.0) {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      } else {
        m.triangles.push_back({a, c, b});
        m.triangles.push_back({a, d, c});
      }
    }
  return m;
}

}  // namespace snake_vision
