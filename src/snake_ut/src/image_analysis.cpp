#include "snake_ut/image_analysis.h"

#include <algorithm>
#include <cmath>

#include "snake_ut/errors.h"

namespace snake_ut {

namespace {

// Vertex offset of the parabola through (-1, a), (0, b), (1, c), clamped to half a pixel.
double parabolicOffset(double a, double b, double c) {
  const double den = a - 2.0 * b + c;
  if (!(std::fabs(den) > 0)) return 0.0;
  return std::max(-0.5, std::min(0.5, 0.5 * (a - c) / den));
}

}  // namespace

ImagePeak findPeak(const TfmImage& im, double x0, double x1, double z0, double z1) {
  const ImagingGrid& g = im.grid;
  ImagePeak p;
  for (int iz = 0; iz < g.nz; ++iz) {
    const double z = g.z(iz);
    if (z < z0 || z > z1) continue;
    for (int ix = 0; ix < g.nx; ++ix) {
      const double x = g.x(ix);
      if (x < x0 || x > x1) continue;
      const float v = im.at(ix, iz);
      if (p.ix < 0 || v > p.value) {
        p.ix = ix;
        p.iz = iz;
        p.value = v;
      }
    }
  }
  if (p.ix < 0) throw DataError("findPeak: the box holds no pixel");
  p.x = g.x(p.ix);
  p.z = g.z(p.iz);
  if (p.ix > 0 && p.ix < g.nx - 1)
    p.x += g.dx() * parabolicOffset(im.at(p.ix - 1, p.iz), p.value, im.at(p.ix + 1, p.iz));
  if (p.iz > 0 && p.iz < g.nz - 1)
    p.z += g.dz() * parabolicOffset(im.at(p.ix, p.iz - 1), p.value, im.at(p.ix, p.iz + 1));
  return p;
}

double widthAt(const TfmImage& im, const ImagePeak& peak, bool along_x, double level_db) {
  const ImagingGrid& g = im.grid;
  const double level = peak.value * std::pow(10.0, level_db / 20.0);
  const int n = along_x ? g.nx : g.nz;
  const int c = along_x ? peak.ix : peak.iz;
  const double step = along_x ? g.dx() : g.dz();
  auto value = [&](int k) { return along_x ? im.at(k, peak.iz) : im.at(peak.ix, k); };
  auto crossing = [&](int dir) {
    for (int k = c; k + dir >= 0 && k + dir < n; k += dir) {
      const double v0 = value(k), v1 = value(k + dir);
      if (v1 < level) return (k - c + dir * (v0 - level) / (v0 - v1)) * step;
    }
    throw DataError("widthAt: the level is not crossed inside the image");
  };
  return crossing(1) - crossing(-1);
}

double snrDb(const TfmImage& im, const ImagePeak& peak, double exclusion, double x0, double x1, double z0, double z1) {
  const ImagingGrid& g = im.grid;
  double sum = 0.0;
  std::size_t count = 0;
  for (int iz = 0; iz < g.nz; ++iz) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const double x = g.x(ix), z = g.z(iz);
      if (x < x0 || x > x1 || z < z0 || z > z1) continue;
      if (std::hypot(x - peak.x, z - peak.z) < exclusion) continue;
      sum += static_cast<double>(im.at(ix, iz)) * im.at(ix, iz);
      ++count;
    }
  }
  if (count == 0) throw DataError("snrDb: no noise pixels in the box");
  const double rms = std::sqrt(sum / count);
  return rms > 0 ? 20.0 * std::log10(peak.value / rms) : 300.0;
}

std::vector<float> profile(const TfmImage& im, const Point2& a, const Point2& b, int n) {
  const ImagingGrid& g = im.grid;
  std::vector<float> out(n);
  for (int k = 0; k < n; ++k) {
    const double s = n > 1 ? static_cast<double>(k) / (n - 1) : 0.0;
    const double fx = g.dx() > 0 ? (a.x + s * (b.x - a.x) - g.x_min) / g.dx() : 0.0;
    const double fz = g.dz() > 0 ? (a.z + s * (b.z - a.z) - g.z_min) / g.dz() : 0.0;
    const int ix = std::max(0, std::min(g.nx - 2, static_cast<int>(std::floor(fx))));
    const int iz = std::max(0, std::min(g.nz - 2, static_cast<int>(std::floor(fz))));
    const double u = std::max(0.0, std::min(1.0, fx - ix)), v = std::max(0.0, std::min(1.0, fz - iz));
    const int ix1 = std::min(ix + 1, g.nx - 1), iz1 = std::min(iz + 1, g.nz - 1);
    out[k] = static_cast<float>((1 - u) * (1 - v) * im.at(ix, iz) + u * (1 - v) * im.at(ix1, iz) +
                                (1 - u) * v * im.at(ix, iz1) + u * v * im.at(ix1, iz1));
  }
  return out;
}

}  // namespace snake_ut
