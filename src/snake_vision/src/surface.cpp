#include "snake_vision/surface.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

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
  double u0 = std::numeric_limits<double>::infinity(), u1 = -u0, v0 = u0, v1 = -u0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    uvh[i] = s.base_.coordinates(points[i]);
    u0 = std::min(u0, uvh[i].x());
    u1 = std::max(u1, uvh[i].x());
    v0 = std::min(v0, uvh[i].y());
    v1 = std::max(v1, uvh[i].y());
  }
  if (!(u1 - u0 > 1e-4 && v1 - v0 > 1e-4)) throw SurfaceError("the points span less than 0.1 mm in one direction");
  const auto count = [&](double span) {
    return std::clamp(static_cast<int>(std::ceil(span / options.knot_spacing)) + 3, 4, options.max_control_points);
  };
  s.nu_ = count(u1 - u0);
  s.nv_ = count(v1 - v0);
  s.u_knots_ = snake_kinematics::clampedUniformKnots(s.nu_, u0, u1);
  s.v_knots_ = snake_kinematics::clampedUniformKnots(s.nv_, v0, v1);
  const int n = s.nu_ * s.nv_;
  // Bending term: squared second differences of the control net (a discrete thin-plate energy).
  std::vector<Eigen::Triplet<double>> bend_terms;  // summed by setFromTriplets
  const auto addDifference = [&](const std::vector<std::pair<int, double>>& terms, double w) {
    for (const auto& [a, ca] : terms)
      for (const auto& [b, cb] : terms) bend_terms.emplace_back(a, b, w * ca * cb);
  };
  // Third differences (the change of curvature): a surface of constant curvature, a plane, a saddle, the wall of a
  // pipe about any base, is not pulled flat; noise and ripples are.
  const int nv = s.nv_;
  for (int i = 0; i < s.nu_; ++i)
    for (int j = 0; j < s.nv_; ++j) {
      const int k = i * nv + j;
      if (i + 3 < s.nu_) addDifference({{k, -1.0}, {k + nv, 3.0}, {k + 2 * nv, -3.0}, {k + 3 * nv, 1.0}}, 1.0);
      if (j + 3 < s.nv_) addDifference({{k, -1.0}, {k + 1, 3.0}, {k + 2, -3.0}, {k + 3, 1.0}}, 1.0);
      if (i + 2 < s.nu_ && j + 1 < s.nv_)  // d3 / du2 dv
        addDifference(
            {{k, -1.0}, {k + nv, 2.0}, {k + 2 * nv, -1.0}, {k + 1, 1.0}, {k + nv + 1, -2.0}, {k + 2 * nv + 1, 1.0}},
            3.0);
      if (i + 1 < s.nu_ && j + 2 < s.nv_)  // d3 / du dv2
        addDifference({{k, -1.0}, {k + 1, 2.0}, {k + 2, -1.0}, {k + nv, 1.0}, {k + nv + 1, -2.0}, {k + nv + 2, 1.0}},
                      3.0);
    }
  Eigen::SparseMatrix<double> bend(n, n);
  bend.setFromTriplets(bend_terms.begin(), bend_terms.end());
  std::vector<char> use(points.size(), 1);
  FitReport rep;
  for (int pass = 0; pass < 2; ++pass) {
    // Normal equations in band form: control k = i nv + j couples only with (i + di, j + dj), |di|, |dj| <= 3, so
    // row k keeps 7 x 7 slots (a dense n x n matrix was most of the fit's time and memory at 5 mm knots).
    constexpr int kSlots = 49;
    std::vector<double> band(static_cast<std::size_t>(n) * kSlots, 0.0);
    Eigen::VectorXd atb = Eigen::VectorXd::Zero(n);
    std::size_t used = 0;
    for (std::size_t p = 0; p < points.size(); ++p) {
      if (!use[p]) continue;
      ++used;
      const snake_kinematics::CubicBasis bu = snake_kinematics::cubicBasisAt(s.u_knots_, uvh[p].x(), 0);
      const snake_kinematics::CubicBasis bv = snake_kinematics::cubicBasisAt(s.v_knots_, uvh[p].y(), 0);
      double w[16];
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) w[a * 4 + b] = bu.value[0][a] * bv.value[0][b];
      for (int a = 0; a < 16; ++a) {
        const int row = (bu.first + a / 4) * s.nv_ + bv.first + a % 4;
        atb[row] += w[a] * uvh[p].z();
        double* slots = &band[static_cast<std::size_t>(row) * kSlots];
        for (int b = 0; b < 16; ++b) slots[(b / 4 - a / 4 + 3) * 7 + (b % 4 - a % 4 + 3)] += w[a] * w[b];
      }
    }
    if (used < 16) throw SurfaceError("fewer than 16 points left after outlier removal");
    const double weight = options.smoothing * static_cast<double>(used) / n;
    double diagonal_mean = 0.0;
    for (int k = 0; k < n; ++k) diagonal_mean += band[static_cast<std::size_t>(k) * kSlots + 24];
    diagonal_mean /= n;
    std::vector<Eigen::Triplet<double>> terms;
    terms.reserve(static_cast<std::size_t>(n) * 16);
    for (int k = 0; k < n; ++k) {
      const int i = k / s.nv_, j = k % s.nv_;
      // Controls with no data and no neighbours: a tiny diagonal keeps the system definite.
      terms.emplace_back(k, k, 1e-9 * (diagonal_mean + 1e-30));
      for (int slot = 0; slot < kSlots; ++slot) {
        const double a = band[static_cast<std::size_t>(k) * kSlots + slot];
        if (a == 0.0) continue;
        const int i2 = i + slot / 7 - 3, j2 = j + slot % 7 - 3;
        terms.emplace_back(k, i2 * s.nv_ + j2, a);
      }
    }
    Eigen::SparseMatrix<double> sparse(n, n);
    sparse.setFromTriplets(terms.begin(), terms.end());
    sparse += weight * bend;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(sparse);
    if (solver.info() != Eigen::Success) throw SurfaceError("the least-squares system is singular");
    const Eigen::VectorXd c = solver.solve(atb);
    if (!c.allFinite()) throw SurfaceError("the least-squares solution is not finite");
    s.control_.assign(c.data(), c.data() + n);
    // Residuals along the height direction; the second pass leaves out points beyond 3 RMS (stray returns).
    std::vector<double> res;
    res.reserve(used);
    double ss = 0.0;
    for (std::size_t p = 0; p < points.size(); ++p) {
      if (!use[p]) continue;
      const double r = uvh[p].z() - s.height(uvh[p].x(), uvh[p].y());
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

double BSplineSurface::height(double u, double v) const {
  const snake_kinematics::CubicBasis bu = snake_kinematics::cubicBasisAt(u_knots_, u, 0);
  const snake_kinematics::CubicBasis bv = snake_kinematics::cubicBasisAt(v_knots_, v, 0);
  double h = 0.0;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      h += bu.value[0][a] * bv.value[0][b] * control_[static_cast<std::size_t>(bu.first + a) * nv_ + bv.first + b];
  return h;
}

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
