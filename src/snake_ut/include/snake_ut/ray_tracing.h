/**
 * @file ray_tracing.h
 * @brief Times of flight from an element to a point in the part, with refraction at the front surface by
 *        Fermat's principle (minimum time over the interface point).
 */
#pragma once

#include "snake_ut/models.h"

namespace snake_ut {

/** @brief A refracted (or direct) ray from an element to a point in the part. */
struct RayPath {
  double time = 0.0;     ///< s
  Point2 entry;          ///< interface crossing (the element itself for contact)
  double length1 = 0.0;  ///< path length in the couplant (m)
  double length2 = 0.0;  ///< path length in the part (m)
  int segment = -1;      ///< polyline segment crossed (-1 planar / contact)
};

/**
 * @brief Fermat ray solver for one acoustic setup.
 *
 * Planar surface (fast solver): Fermat's minimum satisfies Snell's law, so the solver shoots on the ray's
 * tangent in the faster medium; the lateral offset is then increasing and concave in it and Newton from zero
 * converges monotonically (about 4 iterations to 1e-14 m). Polyline: on each
 * segment t is convex in the segment parameter, so each segment has one minimum found the same way; the
 * global minimum is the least of those, and segments whose lower bound (point-to-segment distances over the
 * velocities) cannot beat the best time so far are skipped, which keeps it exact and fast.
 */
class RaySolver {
 public:
  /** @brief Binds the solver to a setup (copied). @param setup validated setup */
  explicit RaySolver(const AcousticSetup& setup);

  /** @brief Ray from element position e to point p (p in the part). @param e element @param p point */
  RayPath trace(const Point2& e, const Point2& p) const;
  /** @brief Time only. @param e element @param p point in the part */
  double time(const Point2& e, const Point2& p) const { return trace(e, p).time; }

  /**
   * @brief Specular front-surface echo between two points in the couplant: minimum of (|a-q| + |q-b|) / c1
   *        over surface points q. @param a transmitter @param b receiver @param q reflection point (optional)
   */
  double reflectionTime(const Point2& a, const Point2& b, Point2* q = nullptr) const;

  /** @brief The setup the solver was built for. */
  const AcousticSetup& setup() const { return setup_; }

 private:
  RayPath tracePlanar(const Point2& e, const Point2& p, double c1, double c2) const;
  RayPath tracePolyline(const Point2& e, const Point2& p, double c1, double c2) const;

  AcousticSetup setup_;
  double c1_, c2_;
};

/** @brief Minimum of a convex f on [a, b] by golden-section search (used where no derivative is handy).
 *  @param f function @param a left end @param b right end @param tol bracket width to stop at
 *  @param x_min argmin (out) @return min value */
template <typename F>
double goldenSectionMinimum(F f, double a, double b, double tol, double* x_min) {
  const double r = 0.6180339887498949;
  double c = b - r * (b - a), d = a + r * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > tol) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - r * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + r * (b - a);
      fd = f(d);
    }
  }
  const double x = 0.5 * (a + b);
  if (x_min) *x_min = x;
  return f(x);
}

}  // namespace snake_ut
