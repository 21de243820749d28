/**
 * @file scan_plan.h
 * @brief Raster scan plan over a region of interest on the fitted surface: probe poses, line spacing from the
 *        array's coverage with overlap, step from the elevation beam width at the deepest depth of interest.
 *
 * Lines run along the region's line direction (along a weld when the part has one), so the probe's element row
 * (its x axis) lies across the lines (across the weld). The probe's z axis is the inward surface normal and
 * y = z x x. The lines are spaced so that neighbouring swaths of width `coverage_width` (default: the active
 * aperture, a conservative coverage: the TFM image is widest at depth, never narrower than the aperture) overlap
 * by at least `overlap` and the outer swaths reach the region's edges; the step along a line is at most
 * (1 - overlap) times the elevation -6 dB beam width at `deepest_depth` and at most `max_step`:
 *   beam width(z) = max(0.88 lambda z / L, 0.22 L),  L the element length across the row (elevation),
 * the far-field width of a rectangular aperture (0.88 lambda / L is the -6 dB full angle), floored by its width at
 * the natural focus N = L^2 / (4 lambda). Lines alternate in direction (boustrophedon). Each line has an approach
 * and a retreat pose at `standoff` along the outward normal from its first and last point. Where the region
 * reaches past the fitted surface (no data: BSplineSurface::supported() false), points are clipped and reported.
 */
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "snake_common/options.h"
#include "snake_vision/surface.h"

namespace snake_vision {

/** @brief What sets the raster: the array's coverage and the acoustic beam (YAML map `scan_plan:`). */
struct ScanPlanOptions {
  double coverage_width = 0.0384;   ///< m across the line one pass covers (default: the 5L64's 38.4 mm aperture)
  double overlap = 0.10;            ///< fraction of the swath shared by neighbours, >= 0.10 (ASME V)
  double element_length = 0.010;    ///< m, elevation L of the elements (across the row)
  double centre_frequency = 5.0e6;  ///< Hz
  double velocity = 5900.0;         ///< m/s in the part (wave mode imaged)
  double deepest_depth = 0.040;     ///< m, deepest depth of interest
  double max_step = 0.005;          ///< m, longest step along a line
  double standoff = 0.10;           ///< m, approach / retreat distance along the outward normal
  /// m: a weld found farther than this from the region's centre (across its lines) is not taken for the region's
  /// weld (a crease of a coarse or partial model), the raster stays as the region says, and the plan says why
  double weld_max_offset = 0.015;
  double weld_max_turn_deg = 10.0;  ///< likewise for toes turned more than this from the region's line direction

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "scan_plan") const;
  /** @brief Nominal line spacing coverage_width (1 - overlap) (m). */
  double nominalLineSpacing() const { return coverage_width * (1.0 - overlap); }
  /** @brief Elevation -6 dB beam width at depth @p z (m). @param z depth (m) */
  double beamWidth(double z) const;
  /** @brief Longest step along a line: min(max_step, (1 - overlap) beamWidth(deepest_depth)) (m). */
  double nominalStep() const;
};

/** @brief ScanPlanOptions of a `scan_plan:` map (every key optional). @param map reader of the map */
ScanPlanOptions loadScanPlanOptions(const snake_common::OptionsReader& map);

/** @brief A rectangle on the part: centre (projected onto the surface), line direction, extents. */
struct ScanRegion {
  std::string id = "roi";                                     ///< name, copied into the plan
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();           ///< m, in the surface's frame
  Eigen::Vector3d line_direction = Eigen::Vector3d::UnitX();  ///< along the lines (along a weld), need not be unit
  double length = 0.1;                                        ///< m along the lines
  double width = 0.1;                                         ///< m across the lines
};

/**
 * @brief A weld found by the surface fit: its two toe lines, creases of constant v (the weld runs along u) or of
 *        constant u (along v).
 */
struct WeldLines {
  bool along_u = true;  ///< the toes are lines of constant v (the weld runs along u)
  double centre = 0.0;  ///< m, the parameter (v, or u) midway between the toes
  double width = 0.0;   ///< m between the toes
};

/** @brief The weld of a fit: exactly two creases along one parameter and none along the other; else none. */
std::optional<WeldLines> weldOf(const FitReport& fit);

/** @brief One probe pose of the plan. */
struct PlannedPoint {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< probe frame: z inward normal, x across the line
  int line = 0;                                            ///< raster line
  int index = 0;                                           ///< index along the line, in scan order
  double curvature = 0.0;                                  ///< 1/m, the principal curvature of largest magnitude
  double u = 0.0, v = 0.0;                                 ///< surface parameters
};

/** @brief One raster line with its approach and retreat. */
struct PlannedLine {
  Eigen::Isometry3d approach = Eigen::Isometry3d::Identity();  ///< standoff above the first point
  Eigen::Isometry3d retreat = Eigen::Isometry3d::Identity();   ///< standoff above the last point
  std::vector<PlannedPoint> points;                            ///< in scan order
};

/** @brief The plan. */
struct ScanPlanResult {
  std::string roi_id;              ///< region id
  double line_spacing = 0.0;       ///< m between neighbouring lines (0 for one line)
  double step = 0.0;               ///< m between points along a line
  double overlap = 0.0;            ///< achieved overlap of neighbouring swaths (1 for one line)
  std::vector<PlannedLine> lines;  ///< lines with at least one point
  int points = 0;                  ///< points planned
  int clipped_points = 0;          ///< raster points left out: beyond the fitted surface
  double coverage = 0.0;           ///< fraction of the region inside a swath of a planned point's line
  double clipped_area = 0.0;       ///< fraction of the region beyond the fitted surface
  std::string clipping;            ///< "" or a sentence saying what was clipped
  std::string alignment;           ///< "" or a sentence saying how the raster was put on the weld
};

/**
 * @brief Plans the raster over @p region on @p surface.
 *
 * With @p weld (the fit's toe lines) the raster is put on the weld as found rather than as the region says in the
 * world: the lines run parallel to the toes (the region's line direction gives only their sense) and are centred
 * across on the weld's centre line, level with the region's centre along it. The region, given in the world, is off
 * the part's model by the arm's open-loop error (the model is in the capture's reference FK frame); a few degrees of
 * that turn a line 12 mm off a 16 mm cap onto its flank at the line's end.
 * @throws SurfaceError naming the problem: a non-finite region, a line direction along the normal, non-positive
 *         extents, a centre farther than 0.1 m from the surface, or no point left on the surface
 */
ScanPlanResult planScan(const BSplineSurface& surface, const ScanRegion& region, const ScanPlanOptions& options,
                        const std::optional<WeldLines>& weld = std::nullopt);

}  // namespace snake_vision
