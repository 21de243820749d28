/**
 * @file volume.h
 * @brief The 3-D defect map: TFM images placed in the specimen frame by their probe poses and compounded into a
 *        voxel volume; C-scan (projection over depth) and B-scans (sections along a line) of it.
 *
 * A TFM image lies in the probe's x-z plane (x along the element row, z into the part, origin on the contact face
 * under the array centre: snake_ut's imaging plane). Its pixel (x, z) is the specimen point
 *   p = position + x * x_direction + z * (x_direction x y_direction)
 * for the probe pose (position, x_direction, y_direction) stored with the frame (snake_ut::ProbePose, the probe
 * frame in the specimen frame). Each pixel goes to the voxel nearest to p, and optionally to the voxels within
 * +-elevation_half_width along the probe y (the plane's normal): one image then stands for the slab of part its
 * frame's step along the scan covers, so that a raster with a step coarser than the voxel leaves no empty voxel
 * between its frames.
 *
 * Compounding (what a voxel keeps when several pixels reach it):
 * - kMax (default): the largest amplitude. A reflector's echo is strongest in the frame whose plane passes
 *   through it; the frames beside it see it through the elevation beam's flank, weaker. The maximum keeps the true
 *   peak (so peak dB and the -6 dB drop sizing mean what they mean on one image) and does not depend on how many
 *   frames overlap a voxel, which varies with the raster (line overlap, the splat).
 * - kMean: the average. It lowers incoherent noise by sqrt(hits) where frames overlap, but dilutes a reflector by
 *   its off-plane views, so its amplitude depends on the raster; offered for noisy data and comparisons.
 */
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <snake_ut/mfmc.h>
#include <snake_ut/tfm.h>

namespace snake_inspection {

using Vec3 = std::array<double, 3>;  ///< x, y, z in the specimen frame (m)

/**
 * @brief The volume's coordinates of the specimen frame. A plate (outer_radius 0): the specimen frame itself, its
 *        face at z = 0, z the depth. A pipe of outer radius R whose axis is the specimen x through the origin (the
 *        scene files' and the capture's pipe convention): unrolled, (x along the axis, R theta round it, R - r the
 *        depth below the outer surface), theta the angle about x from the specimen's -z (the side the robot faces)
 *        towards +y, r the distance from the axis. A C-scan is then the pipe's outer surface unrolled and a B-scan
 *        along a circumferential line is a flat section.
 */
struct VolumeShape {
  double outer_radius = 0.0;  ///< m; 0: a plate

  /** @brief Volume coordinates of a specimen point. */
  Vec3 toVolume(const Vec3& specimen) const;
  /** @brief The specimen point of volume coordinates (the inverse of toVolume). */
  Vec3 toSpecimen(const Vec3& volume) const;
};

/** @brief A regular voxel grid in the volume's coordinates (VolumeShape): voxel (ix, iy, iz) is centred on origin +
 *  voxel * (ix, iy, iz). */
struct VolumeGrid {
  Vec3 origin{{0, 0, 0}};      ///< centre of voxel (0, 0, 0) (m)
  double voxel = 0.5e-3;       ///< edge (m)
  int nx = 0, ny = 0, nz = 0;  ///< voxels per axis
  VolumeShape shape;           ///< volume coordinates of the specimen frame

  /** @brief Voxels in all. */
  std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
  /** @brief Flat index, x fastest. */
  std::size_t index(int ix, int iy, int iz) const { return (static_cast<std::size_t>(iz) * ny + iy) * nx + ix; }
  /** @brief Centre of a voxel (m). */
  Vec3 centre(int ix, int iy, int iz) const {
    return {origin[0] + ix * voxel, origin[1] + iy * voxel, origin[2] + iz * voxel};
  }
  /** @brief Nearest voxel to p; false when p lies outside the grid (outside the half voxel round it). */
  bool locate(const Vec3& p, int* ix, int* iy, int* iz) const;
  /** @brief locate() of the specimen point @p p (through shape.toVolume). */
  bool locateSpecimen(const Vec3& p, int* ix, int* iy, int* iz) const { return locate(shape.toVolume(p), ix, iy, iz); }
  /**
   * @brief The grid of voxel edge @p voxel whose voxel centres cover the box [lo, hi] (each axis: from lo to at
   *        least hi). Throws std::invalid_argument for a non-positive voxel, an empty box or over 2^28 voxels.
   */
  static VolumeGrid covering(const Vec3& lo, const Vec3& hi, double voxel);
  /** @brief True when every field matches. */
  bool operator==(const VolumeGrid& o) const {
    return origin == o.origin && voxel == o.voxel && nx == o.nx && ny == o.ny && nz == o.nz &&
           shape.outer_radius == o.shape.outer_radius;
  }
};

/** @brief How overlapping pixels combine (see the file comment). */
enum class Compounding { kMax, kMean };

/** @brief "max" or "mean". */
const char* toString(Compounding c);

/** @brief A compounded volume: amplitude per voxel (linear, the TFM images' units) and how many pixels reached it. */
struct Volume {
  VolumeGrid grid;                  ///< where the voxels are
  std::vector<float> value;         ///< amplitude per voxel (0 where hits == 0)
  std::vector<std::uint32_t> hits;  ///< pixels placed in each voxel (0: not scanned)

  /** @brief Amplitude at a voxel. */
  float at(int ix, int iy, int iz) const { return value[grid.index(ix, iy, iz)]; }
  /** @brief Largest amplitude (0 for an empty volume). */
  float maximum() const;
};

/** @brief Where a pixel of an image lands in the specimen frame. @param pose probe pose @param x @param z pixel (m)
 */
Vec3 pixelToSpecimen(const snake_ut::ProbePose& pose, double x, double z);

/** @brief Places TFM images by their probe poses and compounds them into a Volume. */
class Compounder {
 public:
  /**
   * @param grid voxels (size() > 0) @param mode max or mean
   * @param elevation_half_width m, >= 0: each pixel also fills the voxels within this distance along the probe y
   * @throws std::invalid_argument for an empty grid or a negative / non-finite half width
   */
  Compounder(const VolumeGrid& grid, Compounding mode, double elevation_half_width = 0.0);

  /** @brief Adds one image at its pose. @return pixels that landed inside the grid (each counted once) */
  std::size_t add(const snake_ut::TfmImage& image, const snake_ut::ProbePose& pose);
  /** @brief Images added so far. */
  int images() const { return images_; }
  /** @brief The compounded volume so far. */
  Volume volume() const;

 private:
  VolumeGrid grid_;
  Compounding mode_;
  double half_width_;
  int images_ = 0;
  std::vector<double> sum_;  // kMean: sum; kMax: unused
  std::vector<float> max_;   // kMax
  std::vector<std::uint32_t> hits_;
};

/** @brief A 2-D map: value(column c, row r) = value[r * cols + c] at (u0 + c du, v0 + r dv); NaN: no data. */
struct Map2 {
  int cols = 0, rows = 0;        ///< size
  double u0 = 0, du = 1;         ///< m, first column centre and spacing
  double v0 = 0, dv = 1;         ///< m, first row centre and spacing
  std::string u_label, v_label;  ///< axis names for figures ("x", "depth", ...)
  std::vector<float> value;      ///< amplitude (NaN where nothing was scanned)

  /** @brief Value at a cell. */
  float at(int c, int r) const { return value[static_cast<std::size_t>(r) * cols + c]; }
};

/** @brief C-scan: the largest amplitude over depth per (x, y) column of voxels (volume coordinates); columns = x,
 *  rows = y. */
Map2 cscan(const Volume& volume);

/**
 * @brief B-scan: the vertical section under the segment a -> b (volume coordinates: their x, y; z ignored), sampled
 *        every voxel along it; each cell is the largest amplitude of the voxels within @p half_width across the
 *        segment (0: the voxel under the line only). Columns: distance from a along the segment; rows: depth (z).
 */
Map2 bscan(const Volume& volume, const Vec3& a, const Vec3& b, double half_width);

}  // namespace snake_inspection
