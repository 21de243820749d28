#include "snake_nav/grid_map.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "snake_common/options.h"

namespace snake_nav {

namespace fs = std::filesystem;

int GridMap::column(double x) const { return static_cast<int>(std::floor((x - origin_x) / resolution)); }
int GridMap::row(double y) const { return static_cast<int>(std::floor((y - origin_y) / resolution)); }

void GridMap::count(std::size_t* free, std::size_t* occupied, std::size_t* unknown) const {
  *free = *occupied = *unknown = 0;
  for (std::int8_t v : data) {
    if (v < 0) ++*unknown;
    else if (v >= 50) ++*occupied;
    else ++*free;
  }
}

MapFileInfo loadMapFileInfo(const std::string& yaml_path) {
  snake_common::OptionsReader r = snake_common::OptionsReader::fromFile(yaml_path);
  MapFileInfo info;
  info.image = r.getNonEmpty("image");
  const fs::path image(info.image);
  info.image_path = image.is_absolute() ? image.string() : (fs::path(yaml_path).parent_path() / image).string();
  info.resolution = r.getInRange("resolution", 1e-3, 1.0);
  const std::vector<double> origin = r.getFiniteList("origin", 3);
  for (int k = 0; k < 3; ++k) info.origin[k] = origin[static_cast<std::size_t>(k)];
  if (std::abs(info.origin[2]) > 1e-9) {
    throw snake_common::OptionsError(snake_common::OptionsErrorKind::kOutOfRange, yaml_path, "origin",
                                     "a rotated map (yaw != 0) is not supported");
  }
  info.negate = r.getInt("negate", 0, 1) == 1;
  info.occupied_thresh = r.getInRange("occupied_thresh", 0.0, 1.0);
  info.free_thresh = r.getInRange("free_thresh", 0.0, 1.0);
  if (info.free_thresh >= info.occupied_thresh) {
    throw snake_common::OptionsError(snake_common::OptionsErrorKind::kOutOfRange, yaml_path, "free_thresh",
                                     "must be below occupied_thresh");
  }
  if (r.has("mode")) {
    r.getChoice<int>("mode", {{"trinary", 0}});
  }
  r.finish();
  return info;
}

namespace {

// Next token of a PGM header, skipping whitespace and '#' comments.
std::string pgmToken(std::istream& in) {
  std::string token;
  while (in) {
    const int c = in.get();
    if (c == '#') {
      std::string comment;
      std::getline(in, comment);
    } else if (std::isspace(c)) {
      if (!token.empty()) return token;
    } else if (c != EOF) {
      token.push_back(static_cast<char>(c));
    }
  }
  return token;
}

}  // namespace

GridMap loadMapFile(const std::string& yaml_path) {
  const MapFileInfo info = loadMapFileInfo(yaml_path);
  std::ifstream in(info.image_path, std::ios::binary);
  if (!in) throw MapError(yaml_path + ": image '" + info.image_path + "' cannot be opened");
  const std::string magic = pgmToken(in);
  if (magic != "P5") throw MapError(info.image_path + ": not a binary PGM (P5), magic '" + magic + "'");
  int width = 0, height = 0, maxval = 0;
  try {
    width = std::stoi(pgmToken(in));
    height = std::stoi(pgmToken(in));
    maxval = std::stoi(pgmToken(in));
  } catch (const std::exception&) {
    throw MapError(info.image_path + ": malformed PGM header");
  }
  if (width <= 0 || height <= 0 || maxval <= 0 || maxval > 255) {
    throw MapError(info.image_path + ": unsupported PGM size " + std::to_string(width) + "x" + std::to_string(height) +
                   " maxval " + std::to_string(maxval) + " (8-bit only)");
  }
  std::vector<unsigned char> pixels(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  in.read(reinterpret_cast<char*>(pixels.data()), static_cast<std::streamsize>(pixels.size()));
  if (in.gcount() != static_cast<std::streamsize>(pixels.size())) {
    throw MapError(info.image_path + ": truncated PGM (" + std::to_string(in.gcount()) + " of " +
                   std::to_string(pixels.size()) + " pixels)");
  }
  GridMap map;
  map.width = width;
  map.height = height;
  map.resolution = info.resolution;
  map.origin_x = info.origin[0];
  map.origin_y = info.origin[1];
  map.data.resize(pixels.size());
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      // Image line 0 is the top of the map: row height - 1.
      const double value = pixels[static_cast<std::size_t>(i + (height - 1 - j) * width)] / double(maxval);
      const double p = info.negate ? value : 1.0 - value;
      std::int8_t cell = GridMap::kUnknown;
      if (p > info.occupied_thresh) cell = GridMap::kOccupied;
      else if (p < info.free_thresh) cell = GridMap::kFree;
      map.data[static_cast<std::size_t>(i + j * width)] = cell;
    }
  }
  return map;
}

std::string saveMapFile(const GridMap& map, const std::string& yaml_path) {
  if (map.width <= 0 || map.height <= 0 ||
      map.data.size() != static_cast<std::size_t>(map.width) * static_cast<std::size_t>(map.height)) {
    throw MapError("saveMapFile: the map is empty or its data does not match width x height");
  }
  const fs::path yaml(yaml_path);
  fs::path pgm = yaml;
  pgm.replace_extension(".pgm");
  {
    std::ofstream out(pgm, std::ios::binary);
    if (!out) throw MapError("saveMapFile: cannot write '" + pgm.string() + "'");
    out << "P5\n# CREATOR: snake_nav " << map.resolution << " m/pix\n" << map.width << " " << map.height << "\n255\n";
    std::vector<unsigned char> line(static_cast<std::size_t>(map.width));
    for (int j = map.height - 1; j >= 0; --j) {
      for (int i = 0; i < map.width; ++i) {
        const std::int8_t v = map.data[static_cast<std::size_t>(i + j * map.width)];
        line[static_cast<std::size_t>(i)] = v < 0 ? 205 : (v >= 65 ? 0 : (v <= 19 ? 254 : 205));
      }
      out.write(reinterpret_cast<const char*>(line.data()), static_cast<std::streamsize>(line.size()));
    }
    if (!out) throw MapError("saveMapFile: write error on '" + pgm.string() + "'");
  }
  std::ofstream out(yaml);
  if (!out) throw MapError("saveMapFile: cannot write '" + yaml.string() + "'");
  out << std::setprecision(9);
  out << "image: " << pgm.filename().string() << "\n"
      << "resolution: " << map.resolution << "\n"
      << "origin: [" << map.origin_x << ", " << map.origin_y << ", 0.0]\n"
      << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  if (!out) throw MapError("saveMapFile: write error on '" + yaml.string() + "'");
  return pgm.string();
}

}  // namespace snake_nav
