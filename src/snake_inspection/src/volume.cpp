#include "snake_inspection/volume.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace snake_inspection {

namespace {

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

}  // namespace

Vec3 VolumeShape::toVolume(const Vec3& p) const {
  if (outer_radius <= 0.0) return p;
  const double r = std::hypot(p[1], p[2]);
  return {p[0], outer_radius * std::atan2(p[1], -p[2]), outer_radius - r};
}

Vec3 VolumeShape::toSpecimen(const Vec3& v) const {
  if (outer_radius <= 0.0) return v;
  const double theta = v[1] / outer_radius, r = outer_radius - v[2];
  return {v[0], r * std::sin(theta), -r * std::cos(theta)};
}

bool VolumeGrid::locate(const Vec3& p, int* ix, int* iy, int* iz) const {
  const int n[3] = {nx, ny, nz};
  int out[3];
  for (int a = 0; a < 3; ++a) {
    const double f = (p[a] - origin[a]) / voxel;
    if (!(f >= -0.5 && f < n[a] - 0.5)) return false;  // also false for NaN
    out[a] = std::min(n[a] - 1, std::max(0, static_cast<int>(std::floor(f + 0.5))));
  }
  *ix = out[0];
  *iy = out[1];
  *iz = out[2];
  return true;
}

VolumeGrid VolumeGrid::covering(const Vec3& lo, const Vec3& hi, double voxel) {
  if (!(voxel > 0.0) || !std::isfinite(voxel)) throw std::invalid_argument("voxel size must be > 0");
  VolumeGrid g;
  g.voxel = voxel;
  int n[3];
  double total = 1.0;
  for (int a = 0; a < 3; ++a) {
    if (!(hi[a] >= lo[a]) || !std::isfinite(lo[a]) || !std::isfinite(hi[a]))
      throw std::invalid_argument("volume box is empty or not finite on axis " + std::to_string(a));
    n[a] = static_cast<int>(std::ceil((hi[a] - lo[a]) / voxel - 1e-9)) + 1;
    g.origin[a] = lo[a];
    total *= n[a];
  }
  if (total > double(1 << 28)) throw std::invalid_argument("volume of over 2^28 voxels: choose a larger voxel");
  g.nx = n[0];
  g.ny = n[1];
  g.nz = n[2];
  return g;
}

const char* toString(Compounding c) { return c == Compounding::kMax ? "max" : "mean"; }

float Volume::maximum() const {
  float m = 0.0f;
  for (float v : value) m = std::max(m, v);
  return m;
}

Vec3 pixelToSpecimen(const snake_ut::ProbePose& pose, double x, double z) {
  const Vec3 zd = cross(pose.x_direction, pose.y_direction);
  Vec3 p;
  for (int a = 0; a < 3; ++a) p[a] = pose.position[a] + x * pose.x_direction[a] + z * zd[a];
  return p;
}

Compounder::Compounder(const VolumeGrid& grid, Compounding mode, double elevation_half_width)
    : grid_(grid), mode_(mode), half_width_(elevation_half_width) {
  if (grid_.size() == 0 || !(grid_.voxel > 0.0)) throw std::invalid_argument("compounding: empty volume grid");
  if (!(half_width_ >= 0.0) || !std::isfinite(half_width_))
    throw std::invalid_argument("compounding: elevation half width must be finite and >= 0");
  hits_.assign(grid_.size(), 0);
  if (mode_ == Compounding::kMean) {
    sum_.assign(grid_.size(), 0.0);
  } else {
    max_.assign(grid_.size(), 0.0f);
  }
}

std::size_t Compounder::add(const snake_ut::TfmImage& image, const snake_ut::ProbePose& pose) {
  const snake_ut::ImagingGrid& g = image.grid;
  const int k_max = static_cast<int>(std::floor(half_width_ / grid_.voxel + 0.5));
  std::size_t placed = 0;
  for (int iz = 0; iz < g.nz; ++iz) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const float v = image.at(ix, iz);
      const Vec3 p = pixelToSpecimen(pose, g.x(ix), g.z(iz));
      for (int k = -k_max; k <= k_max; ++k) {
        Vec3 q = p;
        for (int a = 0; a < 3; ++a) q[a] += k * grid_.voxel * pose.y_direction[a];
        int vx, vy, vz;
        if (!grid_.locateSpecimen(q, &vx, &vy, &vz)) continue;
        if (k == 0) ++placed;
        const std::size_t i = grid_.index(vx, vy, vz);
        ++hits_[i];
        if (mode_ == Compounding::kMean) {
          sum_[i] += v;
        } else {
          max_[i] = std::max(max_[i], v);
        }
      }
    }
  }
  ++images_;
  return placed;
}

Volume Compounder::volume() const {
  Volume out;
  out.grid = grid_;
  out.hits = hits_;
  if (mode_ == Compounding::kMax) {
    out.value = max_;
  } else {
    out.value.assign(grid_.size(), 0.0f);
    for (std::size_t i = 0; i < sum_.size(); ++i)
      if (hits_[i] > 0) out.value[i] = static_cast<float>(sum_[i] / hits_[i]);
  }
  return out;
}

Map2 cscan(const Volume& volume) {
  const VolumeGrid& g = volume.grid;
  Map2 m;
  m.cols = g.nx;
  m.rows = g.ny;
  m.u0 = g.origin[0];
  m.v0 = g.origin[1];
  m.du = m.dv = g.voxel;
  m.u_label = "x";
  m.v_label = "y";
  m.value.assign(static_cast<std::size_t>(m.cols) * m.rows, std::numeric_limits<float>::quiet_NaN());
  for (int iz = 0; iz < g.nz; ++iz) {
    for (int iy = 0; iy < g.ny; ++iy) {
      for (int ix = 0; ix < g.nx; ++ix) {
        const std::size_t i = g.index(ix, iy, iz);
        if (volume.hits[i] == 0) continue;
        float& c = m.value[static_cast<std::size_t>(iy) * m.cols + ix];
        c = std::isnan(c) ? volume.value[i] : std::max(c, volume.value[i]);
      }
    }
  }
  return m;
}

Map2 bscan(const Volume& volume, const Vec3& a, const Vec3& b, double half_width) {
  const VolumeGrid& g = volume.grid;
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double length = std::hypot(dx, dy);
  const double ux = length > 0 ? dx / length : 1.0, uy = length > 0 ? dy / length : 0.0;
  Map2 m;
  m.cols = static_cast<int>(std::floor(length / g.voxel + 1e-9)) + 1;
  m.rows = g.nz;
  m.u0 = 0.0;
  m.du = g.voxel;
  m.v0 = g.origin[2];
  m.dv = g.voxel;
  m.u_label = "along the line";
  m.v_label = "depth";
  m.value.assign(static_cast<std::size_t>(m.cols) * m.rows, std::numeric_limits<float>::quiet_NaN());
  const int k_max = static_cast<int>(std::floor(std::max(0.0, half_width) / g.voxel + 1e-9));
  for (int c = 0; c < m.cols; ++c) {
    const double s = c * g.voxel;
    for (int k = -k_max; k <= k_max; ++k) {
      const Vec3 p{a[0] + s * ux - k * g.voxel * uy, a[1] + s * uy + k * g.voxel * ux, g.origin[2]};
      int ix, iy, iz;
      if (!g.locate(p, &ix, &iy, &iz)) continue;
      for (int r = 0; r < g.nz; ++r) {
        const std::size_t i = g.index(ix, iy, r);
        if (volume.hits[i] == 0) continue;
        float& cell = m.value[static_cast<std::size_t>(r) * m.cols + c];
        cell = std::isnan(cell) ? volume.value[i] : std::max(cell, volume.value[i]);
      }
    }
  }
  return m;
}

}  // namespace snake_inspection
