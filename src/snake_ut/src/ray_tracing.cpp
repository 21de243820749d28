#include "snake_ut/ray_tracing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "snake_ut/errors.h"

namespace snake_ut {

namespace {

double dist(const Point2& a, const Point2& b) { return std::hypot(a.x - b.x, a.z - b.z); }

double pointSegmentDistance(const Point2& p, const Point2& a, const Point2& b) {
  const double dx = b.x - a.x, dz = b.z - a.z;
  const double len2 = dx * dx + dz * dz;
  double s = len2 > 0 ? ((p.x - a.x) * dx + (p.z - a.z) * dz) / len2 : 0.0;
  s = std::min(1.0, std::max(0.0, s));
  return std::hypot(p.x - (a.x + s * dx), p.z - (a.z + s * dz));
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
    if (g > 0) hi = s; else lo = s;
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
  // t(x) = sqrt((x - xe)^2 + ze^2) / c1 + sqrt((xp - x)^2 + zp^2) / c2 is strictly convex in x.
  const double ze2 = e.z * e.z, zp2 = p.z * p.z;
  double lo = std::min(e.x, p.x), hi = std::max(e.x, p.x);
  double x = (std::fabs(p.z - e.z) > 0) ? e.x + (p.x - e.x) * (-e.z) / (p.z - e.z) : 0.5 * (lo + hi);
  x = std::min(hi, std::max(lo, x));
  if (hi - lo > 0) {
    for (int it = 0; it < 100; ++it) {
      const double u = x - e.x, v = p.x - x;
      const double r1 = std::sqrt(u * u + ze2), r2 = std::sqrt(v * v + zp2);
      const double g = u / (c1 * r1) - v / (c2 * r2);
      const double h = ze2 / (c1 * r1 * r1 * r1) + zp2 / (c2 * r2 * r2 * r2);
      if (g > 0) hi = x; else lo = x;
      double next = h > 0 ? x - g / h : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const double step = std::fabs(next - x);
      x = next;
      if (step < 1e-14 || hi - lo < 1e-15) break;
    }
  }
  RayPath r;
  r.entry = {x, 0.0};
  r.length1 = std::hypot(x - e.x, e.z);
  r.length2 = std::hypot(p.x - x, p.z);
  r.time = r.length1 / c1 + r.length2 / c2;
  return r;
}

RayPath RaySolver::tracePolyline(const Point2& e, const Point2& p, double c1, double c2) const {
  const auto& pts = setup_.surface.points;
  const int segments = static_cast<int>(pts.size()) - 1;
  // Start from the segment under the straight line's crossing of z = 0, then visit only segments whose
  // lower bound can still beat the best time.
  double guess_x = (std::fabs(p.z - e.z) > 0) ? e.x + (p.x - e.x) * (-e.z) / (p.z - e.z) : e.x;
  int first = static_cast<int>(std::upper_bound(pts.begin(), pts.end(), guess_x,
                                                [](double v, const Point2& q) { return v < q.x; }) -
                               pts.begin()) - 1;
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
    const double bound = pointSegmentDistance(e, pts[k], pts[k + 1]) / c1 +
                         pointSegmentDistance(p, pts[k], pts[k + 1]) / c2;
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
