/**
 * @file figures.h
 * @brief PNG figures of the report (OpenCV): a Map2 in dB with mm axes, a dB colour bar and marked defects; the
 *        coverage map.
 */
#pragma once

#include <string>
#include <vector>

#include "snake_inspection/volume.h"

namespace snake_inspection {

/** @brief A rectangle drawn over a figure, in the map's (u, v) coordinates (m), with a label. */
struct FigureMarker {
  double u_min = 0, u_max = 0, v_min = 0, v_max = 0;  ///< m
  std::string label;                                  ///< e.g. the defect id
};

/** @brief How a map is drawn. */
struct FigureStyle {
  std::string title;               ///< above the plot
  double reference_amplitude = 1;  ///< 0 dB
  double dynamic_range_db = 30;    ///< colour scale from -range to 0 dB
  bool v_up = true;                ///< true: v grows upwards (C-scan y); false: downwards (B-scan depth)
  double u_offset = 0;             ///< m added to u for the axis labels
  int target_width = 720;          ///< px of the plot area (cells are scaled by a whole number)
};

/**
 * @brief Writes @p map as a PNG: cells coloured by dB re style.reference_amplitude (jet, grey where not scanned),
 *        axes in mm, a dB colour bar, the markers. Throws std::runtime_error when the file cannot be written.
 * @param path PNG file @param map data @param style drawing @param markers rectangles to draw
 */
void writeMapPng(const std::string& path, const Map2& map, const FigureStyle& style,
                 const std::vector<FigureMarker>& markers);

/** @brief Coverage cell states. */
enum class CoverageState : unsigned char { kOutside = 0, kScanned = 1, kUncoupled = 2, kNotReached = 3 };

/** @brief Per C-scan cell (columns x, rows y) coverage of the region. */
struct CoverageMap {
  Map2 geometry;                     ///< cols, rows, u0, du, v0, dv as the C-scan (value unused)
  std::vector<CoverageState> state;  ///< per cell
};

/** @brief Writes the coverage map as a PNG (green scanned, orange uncoupled, red not reached, white outside the
 *  region), mm axes and a legend. @param path PNG file @param coverage map @param title above the plot */
void writeCoveragePng(const std::string& path, const CoverageMap& coverage, const std::string& title);

}  // namespace snake_inspection
