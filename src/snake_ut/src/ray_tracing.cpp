#include "snake_ut/ray_tracing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "snake_ut/errors.h"

namespace snake_ut {

namespace {

double dist(const Point2& a, const Point2& b) {
  const double dx = a.x - b.x, dz = a.z - b.z;
  return std::sqrt(dx * dx + dz * dz);
}

double pointSegmentDistance(const Point2& p, const Point2& a, const Point2& b) {
  const double dx = b.x - a.x, dz = b.z - a.z;
  const double len2 = dx * dx + dz * dz;
  double s = len2 > 0 ? ((p.x - a.x) * dx + (p.z - a.z) * dz) / len2 : 0.0;
  s = std::min(1.0, std::max(0.0, s));
  const double ex = p.x - (a.x + s * dx), ez = p.z - (a.z + s * dz);
  return std::sqrt(ex * ex + ez * ez);
}

// Minimises t(s) = |q(s) - e| / c1 + |p - q(s)| / c2 over s in [0, 1], q(s) = a + s (b - a). t is convex, so
// t' is monotone: endpoints are checked first, then a Newton iteration safeguarded by bisection.
double minimiseOnSegment(const Point2& e, const Point2& p, const Point2& a, const Point2& b, double c1, double c2,
                         double* s_out) {
  const double dx = b.x - a.x, dz = b.z - a.z;
  const double d2 = dx * dx + dz * dz;
  auto eval = [&](double s, double* t, double* dt, double* ddt) {
    const double qx = a.x + s * dx, qz = a.z + s * dz;
    const double ux = qx - e.x, uz = qz - e.z, vx = p.x - qx, vz = p.z - qz;
    const double r1 = std::max(std::sqrt(ux * ux + uz * uz), 1e-15);
    const double r2 = std::max(std::sqrt(vx * vx + vz * vz), 1e-15);
    const double g1 = ux * dx + uz * dz, g2 = vx * dx + vz * dz;
    *t = r1 / c1 + r2 / c2;
    *dt = g1 / (c1 * r1) - g2 / (c2 * r2);
    if (ddt) *ddt = (d2 * r1 * r1 - g1 * g1) / (c1 * r1 * r1 * r1) + (d2 * r2 * r2 - g2 * g2) / (c2 * r2 * r2 * r2);
  };
  double t0, g0, t1, g1;
  eval(0.0, &t0, &g0, nullptr);
  if (g0 >= 0) {
    *s_out = 0.0;
    return t0;
  }
  eval(1.0, &t1, &g1, nullptr);
  if (g1 <= 0) {
    *s_out = 1.0;
    return t1;
  }
  double lo = 0.0, hi = 1.0;
  double s = g0 / (g0 - g1);  // secant start
  double t = 0, g = 0, h = 0;
  for (int it = 0; it < 100; ++it) {
    eval(s, &t, &g, &h);
    if (g > 0) hi = s;
    else lo = s;
    double next = h > 0 ? s - g / h : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const double step = std::fabs(next - s);
    s = next;
    if (step * std::sqrt(d2) < 1e-13 || hi - lo < 1e-15) break;
  }
  eval(s, &t, &g, nullptr);
  *s_out = s;
  return t;
}

}  // namespace

RaySolver::RaySolver(const AcousticSetup& setup) : setup_(setup) {
  setup_.validate();
  c2_ = setup_.partVelocity();
  c1_ = setup_.couplant.type == CouplingType::kContact ? c2_ : setup_.couplant.velocity;
}

RayPath RaySolver::trace(const Point2& e, const Point2& p) const {
  if (setup_.couplant.type == CouplingType::kContact) {
    RayPath r;
    r.entry = e;
    r.length2 = dist(e, p);
    r.time = r.length2 / c2_;
    return r;
  }
  return setup_.surface.planar ? tracePlanar(e, p, c1_, c2_) : tracePolyline(e, p, c1_, c2_);
}

RayPath RaySolver::tracePlanar(const Point2& e, const Point2& p, double c1, double c2) const {
  const double h1 = -e.z, h2 = p.z, dx = p.x - e.x, offset = std::fabs(dx);
  RayPath r;
  if (h1 > 0 && h2 > 0) {
    // Shoot on tau = tan(angle) in the faster medium (A); Snell gives the slower medium's (B) tangent as
    // rho tau / sqrt(1 + (1 - rho^2) tau^2), rho = c_slow / c_fast <= 1, so the lateral offset
    // X(tau) = hA tau + hB rho tau / sqrt(1 + (1 - rho^2) tau^2) is smooth, increasing and concave: Newton from
    // tau = 0 approaches the root from below, monotonically and quadratically (the first step is paraxial).
    const bool first_fast = c1 >= c2;
    const double ha = first_fast ? h1 : h2, hb = first_fast ? h2 : h1;
    const double rho = first_fast ? c2 / c1 : c1 / c2, a = 1.0 - rho * rho;
    double tau = 0.0;
    for (int it = 0; it < 60 && offset > 0; ++it) {
      const double w = 1.0 / std::sqrt(1.0 + a * tau * tau);
      const double x = ha * tau + hb * rho * tau * w;
      const double slope = ha + hb * rho * w * w * w;
      const double step = (offset - x) / slope;
      tau += step;
      if (std::fabs(step) * slope < 1e-14) break;
    }
    const double tan_b = rho * tau / std::sqrt(1.0 + a * tau * tau);
    const double lateral1 = h1 * (first_fast ? tau : tan_b);
    r.entry = {e.x + std::copysign(std::min(lateral1, offset), dx), 0.0};
  } else {
    // Degenerate geometry (a point on the surface): minimise t(x) directly over the bracket.
    double x_min = e.x;
    goldenSectionMinimum([&](double x) { return std::hypot(x - e.x, e.z) / c1 + std::hypot(p.x - x, p.z) / c2; },
                         std::min(e.x, p.x), std::max(e.x, p.x), 1e-12, &x_min);
    r.entry = {x_min, 0.0};
  }
  const double u = r.entry.x - e.x, v = p.x - r.entry.x;
  r.length1 = std::sqrt(u * u + e.z * e.z);  // not hypot: no overflow risk at these scales, and much cheaper
  r.length2 = std::sqrt(v * v + p.z * p.z);
  r.time = r.length1 / c1 + r.length2 / c2;
  return r;
}

RayPath RaySolver::tracePolyline(const Point2& e, const Point2& p, double c1, double c2) const {
  const auto& pts = setup_.surface.points;
  const int segments = static_cast<int>(pts.size()) - 1;
  // Start from the segment under the straight line's crossing of z = 0, then visit only segments whose
  // lower bound can still beat the best time.
  double guess_x = (std::fabs(p.z - e.z) > 0) ? e.x + (p.x - e.x) * (-e.z) / (p.z - e.z) : e.x;
  int first = static_cast<int>(
                  std::upper_bound(pts.begin(), pts.end(), guess_x, [](double v, const Point2& q) { return v < q.x; }) -
                  pts.begin()) -
              1;
  first = std::min(segments - 1, std::max(0, first));
  double best = std::numeric_limits<double>::infinity(), best_s = 0.0;
  int best_seg = -1;
  auto visit = [&](int k) {
    double s;
    const double t = minimiseOnSegment(e, p, pts[k], pts[k + 1], c1, c2, &s);
    if (t < best) {
      best = t;
      best_s = s;
      best_seg = k;
    }
  };
  visit(first);
  for (int k = 0; k < segments; ++k) {
    if (k == first) continue;
    const double bound =
        pointSegmentDistance(e, pts[k], pts[k + 1]) / c1 + pointSegmentDistance(p, pts[k], pts[k + 1]) / c2;
    if (bound < best) visit(k);
  }
  RayPath r;
  const Point2& a = pts[best_seg];
  const Point2& b = pts[best_seg + 1];
  r.entry = {a.x + best_s * (b.x - a.x), a.z + best_s * (b.z - a.z)};
  r.segment = best_seg;
  r.length1 = dist(e, r.entry);
  r.length2 = dist(r.entry, p);
  r.time = r.length1 / c1 + r.length2 / c2;
  return r;
}

double RaySolver::reflectionTime(const Point2& a, const Point2& b, Point2* q) const {
  if (setup_.couplant.type == CouplingType::kContact)
    throw DataError("RaySolver::reflectionTime: no couplant layer in contact coupling");
  if (setup_.surface.planar) {
    const Point2 mirror{b.x, -b.z};
    const double t = dist(a, mirror) / c1_;
    if (q) {
      const double s = (-a.z) / (mirror.z - a.z);
      *q = {a.x + s * (mirror.x - a.x), 0.0};
    }
    return t;
  }
  const RayPath r = tracePolyline(a, b, c1_, c1_);
  if (q) *q = r.entry;
  return r.time;
}

}  // namespace snake_ut
