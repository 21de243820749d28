// Map files: a GridMap written in map_server's YAML + PGM format reads back cell for cell, with its resolution and
// origin; a map_server file with another threshold / negate reads as map_server reads it; bad keys are named.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "snake_common/options.h"
#include "snake_nav/grid_map.h"
#include "snake_nav/options.h"

namespace fs = std::filesystem;

namespace {

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / ("snake_nav_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

snake_nav::GridMap pattern() {
  snake_nav::GridMap m;
  m.width = 37;
  m.height = 23;
  m.resolution = 0.025;
  m.origin_x = -1.2125;
  m.origin_y = 3.05;
  m.data.resize(static_cast<std::size_t>(m.width * m.height));
  for (int j = 0; j < m.height; ++j)
    for (int i = 0; i < m.width; ++i)
      m.data[static_cast<std::size_t>(i + j * m.width)] =
          (i * 7 + j * 3) % 5 == 0 ? snake_nav::GridMap::kOccupied
                                   : ((i + j) % 3 == 0 ? snake_nav::GridMap::kUnknown : snake_nav::GridMap::kFree);
  return m;
}

}  // namespace

TEST(GridMap, RoundTripThroughYamlAndPgm) {
  const fs::path dir = tempDir();
  const snake_nav::GridMap m = pattern();
  const std::string pgm = snake_nav::saveMapFile(m, (dir / "room.yaml").string());
  EXPECT_EQ(fs::path(pgm).filename(), "room.pgm");
  const snake_nav::GridMap back = snake_nav::loadMapFile((dir / "room.yaml").string());
  EXPECT_EQ(back.width, m.width);
  EXPECT_EQ(back.height, m.height);
  EXPECT_DOUBLE_EQ(back.resolution, m.resolution);
  EXPECT_DOUBLE_EQ(back.origin_x, m.origin_x);
  EXPECT_DOUBLE_EQ(back.origin_y, m.origin_y);
  ASSERT_EQ(back.data.size(), m.data.size());
  for (std::size_t k = 0; k < m.data.size(); ++k) ASSERT_EQ(back.data[k], m.data[k]) << "cell " << k;
  // Row 0 is the bottom: the PGM's last line.
  std::size_t f = 0, o = 0, u = 0;
  back.count(&f, &o, &u);
  EXPECT_EQ(f + o + u, m.data.size());
  EXPECT_GT(o, 0u);
  fs::remove_all(dir);
}

TEST(GridMap, ReadsMapServerConventions) {
  const fs::path dir = tempDir();
  {
    std::ofstream pgm(dir / "m.pgm", std::ios::binary);
    pgm << "P5\n# comment\n3 2\n255\n";
    const unsigned char px[6] = {0, 128, 255, 10, 200, 250};  // top line, then bottom line
    pgm.write(reinterpret_cast<const char*>(px), 6);
  }
  {
    std::ofstream y(dir / "m.yaml");
    y << "image: m.pgm\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\nnegate: 1\noccupied_thresh: 0.65\n"
         "free_thresh: 0.196\nmode: trinary\n";
  }
  const snake_nav::GridMap m = snake_nav::loadMapFile((dir / "m.yaml").string());
  ASSERT_EQ(m.width, 3);
  ASSERT_EQ(m.height, 2);
  // negate: p = value / 255.  Bottom row (j = 0) is the second image line.
  EXPECT_EQ(m.at(0, 0), snake_nav::GridMap::kFree);      // 10
  EXPECT_EQ(m.at(1, 0), snake_nav::GridMap::kOccupied);  // 200
  EXPECT_EQ(m.at(2, 0), snake_nav::GridMap::kOccupied);  // 250
  EXPECT_EQ(m.at(0, 1), snake_nav::GridMap::kFree);      // 0
  EXPECT_EQ(m.at(1, 1), snake_nav::GridMap::kUnknown);   // 128
  EXPECT_EQ(m.at(2, 1), snake_nav::GridMap::kOccupied);  // 255
  EXPECT_EQ(m.column(1.05), 0);
  EXPECT_EQ(m.row(2.15), 1);
  fs::remove_all(dir);
}

TEST(GridMap, BadFilesAreNamed) {
  const fs::path dir = tempDir();
  {
    std::ofstream y(dir / "bad.yaml");
    y << "image: none.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
         "free_thresh: 0.196\nresolutoin: 3\n";
  }
  try {
    snake_nav::loadMapFile((dir / "bad.yaml").string());
    FAIL() << "an unknown key must be refused";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_EQ(e.keyPath(), "resolutoin");
  }
  {
    std::ofstream y(dir / "noimg.yaml");
    y << "image: none.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
         "free_thresh: 0.196\n";
  }
  EXPECT_THROW(snake_nav::loadMapFile((dir / "noimg.yaml").string()), snake_nav::MapError);
  fs::remove_all(dir);
}

TEST(GridMap, ShippedMapLoads) {
  const std::string path = std::string(SNAKE_REPO_ROOT) + "/config/maps/plant_room.yaml";
  if (!fs::exists(path)) GTEST_SKIP() << path << " not shipped";
  const snake_nav::GridMap m = snake_nav::loadMapFile(path);
  std::size_t f = 0, o = 0, u = 0;
  m.count(&f, &o, &u);
  std::printf("[ figures  ] plant_room map %dx%d at %.3f m: %zu free, %zu occupied, %zu unknown cells\n", m.width,
              m.height, m.resolution, f, o, u);
  // The floor (9 x 9 m inside, split into two rooms; less the obstacles) is mostly mapped free.
  EXPECT_GT(static_cast<double>(f) * m.resolution * m.resolution, 60.0);
  EXPECT_GT(o, 1000u);
}

// The shipped option files load; their values are the structs' defaults (documented in options.h); a misspelt key
// is named with its path.
TEST(Options, ShippedFilesLoad) {
  const std::string root = SNAKE_REPO_ROOT;
  const snake_nav::MappingOptions m = snake_nav::loadMappingOptions(root + "/config/mapping.yaml");
  const snake_nav::MappingOptions md;
  EXPECT_DOUBLE_EQ(m.resolution, md.resolution);
  EXPECT_NEAR(m.insertion_angle, md.insertion_angle, 1e-3);
  EXPECT_EQ(m.frames.map, "map");
  const snake_nav::LocalizationOptions l = snake_nav::loadLocalizationOptions(root + "/config/localization.yaml");
  const snake_nav::LocalizationOptions ld;
  EXPECT_EQ(l.min_particles, ld.min_particles);
  EXPECT_EQ(l.max_particles, ld.max_particles);
  EXPECT_DOUBLE_EQ(l.likelihood_std_hit, ld.likelihood_std_hit);
  EXPECT_NEAR(l.warn_std_yaw, ld.warn_std_yaw, 1e-3);
  EXPECT_EQ(l.frames.odom, "odom");
}

TEST(Options, ErrorsNameTheKey) {
  const fs::path dir = tempDir();
  {
    std::ifstream in(std::string(SNAKE_REPO_ROOT) + "/config/localization.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    text.replace(text.find("    min: 200"), 12, "    min: 5000");  // above max
    std::ofstream out(dir / "l.yaml");
    out << text;
  }
  try {
    snake_nav::loadLocalizationOptions((dir / "l.yaml").string());
    FAIL() << "particles.min above particles.max must be refused";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_EQ(e.keyPath(), "localization.particles.min");
    EXPECT_NE(std::string(e.what()).find("l.yaml"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
