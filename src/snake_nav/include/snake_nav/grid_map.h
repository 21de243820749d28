/**
 * @file grid_map.h
 * @brief The occupancy grid of the base's floor (ROS-free) and its files in map_server's format: a YAML file
 *        naming a PGM image, the cell size and the pose of the lower-left pixel.
 *
 * Cells hold the values of nav_msgs/OccupancyGrid: -1 unknown, 0 free ... 100 occupied; cell (i, j) (column i,
 * row j) covers [origin_x + i res, origin_x + (i + 1) res) x [origin_y + j res, ...) in the map frame (row 0 is
 * the bottom row: the PGM image's last line).  The map YAML (map_server's keys, read by loadMapFile() through
 * snake_common::OptionsReader: a missing, mistyped or unknown key is an error naming the file and the key):
 * @code{.yaml}
 * image: plant_room.pgm          # relative to the YAML file (or absolute); binary PGM (P5), 8 bit
 * resolution: 0.025              # m per cell
 * origin: [-2.7, -3.2, 0.0]      # m, m, rad: pose of the lower-left pixel in the map frame (yaw must be 0)
 * negate: 0                      # 0: white (255) is free, black (0) occupied
 * occupied_thresh: 0.65          # p = (255 - value) / 255 above it: occupied
 * free_thresh: 0.196             # below it: free; between: unknown
 * mode: trinary                  # optional, only trinary is supported
 * @endcode
 * saveMapFile() writes map_saver's trinary PGM: 254 free, 0 occupied, 205 unknown.
 */
#ifndef SNAKE_NAV_GRID_MAP_H
#define SNAKE_NAV_GRID_MAP_H

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace snake_nav {

/// @brief A map or map-file problem (file, what is wrong).
class MapError : public std::runtime_error {
 public:
  explicit MapError(const std::string& what) : std::runtime_error(what) {}
};

/// @brief An occupancy grid in the map frame (values as nav_msgs/OccupancyGrid).
struct GridMap {
  static constexpr std::int8_t kUnknown = -1;    ///< cell never observed
  static constexpr std::int8_t kFree = 0;        ///< free cell
  static constexpr std::int8_t kOccupied = 100;  ///< occupied cell
  int width = 0;                                 ///< cells along x
  int height = 0;                                ///< cells along y
  double resolution = 0.05;                      ///< m per cell
  double origin_x = 0.0;                         ///< m, x of the lower-left corner of cell (0, 0)
  double origin_y = 0.0;                         ///< m
  std::vector<std::int8_t> data;  ///< width * height, row-major from the bottom row (index i + j * width)

  /// @brief Value of cell (i, j); kUnknown outside the grid.
  std::int8_t at(int i, int j) const {
    return i < 0 || j < 0 || i >= width || j >= height ? kUnknown : data[static_cast<std::size_t>(i + j * width)];
  }
  /// @brief Column of x (may be outside the grid).
  int column(double x) const;
  /// @brief Row of y (may be outside the grid).
  int row(double y) const;
  /// @brief Counts of free, occupied and unknown cells.
  void count(std::size_t* free, std::size_t* occupied, std::size_t* unknown) const;
};

/// @brief The keys of a map_server YAML file.
struct MapFileInfo {
  std::string image;              ///< image path as written in the file
  std::string image_path;         ///< resolved against the YAML file's folder
  double resolution = 0.05;       ///< m per cell
  double origin[3] = {0, 0, 0};   ///< x m, y m, yaw rad
  bool negate = false;            ///< image inverted
  double occupied_thresh = 0.65;  ///< occupancy probability above which a pixel is occupied
  double free_thresh = 0.196;     ///< below which it is free
};

/**
 * @brief Reads a map_server YAML file (the keys only; the image is not read).
 * @throws snake_common::OptionsError naming the file and the key
 */
MapFileInfo loadMapFileInfo(const std::string& yaml_path);

/**
 * @brief Reads a map_server YAML file and its PGM image (trinary interpretation, as map_server's default).
 * @throws snake_common::OptionsError for a bad key, MapError for a missing or malformed image
 */
GridMap loadMapFile(const std::string& yaml_path);

/**
 * @brief Writes @p map as map_saver does: @p yaml_path plus a PGM beside it with the same stem (254 free, 0
 *        occupied, 205 unknown; thresholds 0.65 / 0.196).  The folder must exist.
 * @return the PGM path
 * @throws MapError when a file cannot be written
 */
std::string saveMapFile(const GridMap& map, const std::string& yaml_path);

}  // namespace snake_nav

#endif  // SNAKE_NAV_GRID_MAP_H
