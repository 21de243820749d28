// The offline tool on an inspection folder written here: FMC frames synthesised by the instrument emulator's probe
// view (snake_sim) at known probe poses over plate_behind_wall's two weld side-drilled holes, imaged by snake_ut's
// pipeline and stored by its StorageSession (the ut_imaging storage: one MFMC file, images and poses beside the
// frames), analysed online from the images in memory; then inspection_offline rebuilds everything from the folder
// alone. Checked: the same defects.json byte for byte; the defect list against the scene's (position, -6 dB length
// and height, no false call); coverage with one uncoupled point; re-formed TFM with other settings.
#include <snake_sim/instrument/probe_view.h>
#include <snake_ut/imaging_pipeline.h>
#include <snake_world/scene.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "snake_inspection/analysis.h"

namespace fs = std::filesystem;
namespace si = snake_inspection;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

/** The shipped tfm.yaml with a coarser grid (0.2 mm over the 32-element aperture and the 20 mm plate) and the
 *  plate's thickness; @p interpolation / @p upsample as given. */
std::string tfmYaml(const std::string& interpolation, int upsample) {
  std::string t = slurp(SNAKE_TFM_YAML);
  auto set = [&](const std::string& key, const std::string& value) {
    const std::regex re("(\\n\\s*" + key + ":\\s*)[^\\s#]+");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(t, m, re)) << key;
    t = m.prefix().str() + m[1].str() + value + m.suffix().str();
  };
  set("x_min", "-0.0096");
  set("x_max", "0.0096");
  set("z_min", "0.0005");
  set("z_max", "0.0195");
  set("nx", "97");
  set("nz", "96");
  set("thickness", "0.020");
  set("interpolation", interpolation);
  set("upsample", std::to_string(upsample));
  return t;
}

/** Probe on the plate's front face at (x, y, z_off): element row along specimen +y, probe y along -x, z into it. */
snake_world::Pose probeAt(double x, double y, double z_off = 0.0) {
  snake_world::Pose p = snake_world::Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, z_off);
  p.linear().col(0) = Eigen::Vector3d::UnitY();
  p.linear().col(1) = -Eigen::Vector3d::UnitX();
  p.linear().col(2) = Eigen::Vector3d::UnitZ();
  return p;
}

snake_ut::ProbePose toProbePose(const snake_world::Pose& p) {
  snake_ut::ProbePose o;
  for (int a = 0; a < 3; ++a) {
    o.position[a] = p.translation()[a];
    o.x_direction[a] = p.linear()(a, 0);
    o.y_direction[a] = p.linear()(a, 1);
  }
  return o;
}

const snake_world::Defect& sceneDefect(const snake_world::Specimen& s, const std::string& id) {
  for (const auto& d : s.defects)
    if (d.id == id) return d;
  throw std::runtime_error("no defect " + id);
}

int run(const std::string& command) {
  std::printf("$ %s\n", command.c_str());
  std::fflush(stdout);
  return std::system(command.c_str());
}

}  // namespace

TEST(Offline, PlateScanReproducedAndAgainstTheScene) {
  const fs::path folder = fs::temp_directory_path() / ("snake_inspection_offline_" + std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder);
  // The folder's TFM setup (what the mission copies in), then the configuration loaded back from it.
  spit(folder / "tfm.yaml", tfmYaml("nearest", 2));
  spit(folder / "probe.yaml", std::regex_replace(slurp(SNAKE_PROBE_YAML), std::regex("elements: 64"), "elements: 32"));
  const snake_ut::TfmConfig config =
      snake_ut::loadTfmConfigFiles((folder / "tfm.yaml").string(), (folder / "probe.yaml").string());
  ASSERT_EQ(config.setup.probe.elements, 32);
  const snake_world::Scene scene = snake_world::loadScene(std::string(SNAKE_SCENES_DIR) + "/plate_behind_wall.yaml");
  const snake_world::Specimen& plate = scene.specimen;
  const snake_sim::instrument::GeometryOptions geometry;  // elevation beam: the probe's 10 mm
  const snake_sim::instrument::FrameSynthesizer synth(plate, config.setup,
                                                      snake_ut::loadForwardModelFile(SNAKE_TFM_YAML), geometry);
  snake_ut::AcquisitionConfig acquisition;
  acquisition.elements = 32;
  acquisition.samples = 1024;
  acquisition.gain_db = 12.0;
  snake_ut::ImagingPipeline pipeline(config, snake_ut::FrontWallGateOptions{});
  snake_ut::StorageOptions storage;
  storage.directory = folder.string();
  storage.file_prefix = "inspection";
  snake_ut::StorageSession session(storage, config.setup);

  // Three lines at a 1 mm step: two over sdh_weld_2mm (y = 0 and, back, y = 6 mm: it is in both swaths), one over
  // sdh_weld_1mm (y = 4 mm) with one point where the probe is lifted 5 mm (coupling lost), away from the hole.
  struct Point {
    double x, y, lift;
  };
  std::vector<Point> points;
  for (int k = 0; k <= 60; ++k) points.push_back({-0.110 + 0.001 * k, 0.0, 0.0});
  for (int k = 0; k <= 60; ++k) points.push_back({-0.050 - 0.001 * k, 0.006, 0.0});
  for (int k = 0; k <= 40; ++k) points.push_back({0.030 + 0.001 * k, 0.004, k == 2 ? -0.005 : 0.0});
  std::vector<si::FrameImage> online;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const snake_world::Pose pose = probeAt(points[k].x, points[k].y, points[k].lift);
    const snake_ut::FmcData fmc = synth.synthesize(pose, acquisition, static_cast<std::uint32_t>(k));
    const snake_ut::ImagingResult result = pipeline.process(fmc);
    snake_ut::FrameRecord rec;
    rec.frame_index = static_cast<std::uint32_t>(k);
    rec.scan_point_index = static_cast<std::uint32_t>(k);
    rec.stamp = 1.8e9 + 0.1 * static_cast<double>(k);
    rec.pose_valid = true;
    rec.pose = toProbePose(pose);
    session.store(fmc, result, rec);
    si::FrameImage f;
    f.image = result.image;
    f.record.frame = static_cast<int>(k);
    f.record.scan_point = rec.scan_point_index;
    f.record.stamp = rec.stamp;
    f.record.pose_valid = true;
    f.record.pose = rec.pose;
    f.record.coupled = result.gate.coupled;
    f.record.front_wall_db = result.gate.front_wall_db;
    EXPECT_EQ(result.gate.coupled, points[k].lift == 0.0) << "point " << k << ": " << result.gate.reason;
    online.push_back(std::move(f));
  }
  session.close();
  const double acquire_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Online: analysis of the images in memory, results into the folder with the settings used.
  si::AnalysisOptions options = si::loadAnalysisFile(SNAKE_INSPECTION_ANALYSIS_YAML);
  options.has_region = true;
  options.region_x[0] = -0.110;
  options.region_x[1] = 0.070;  // between the lines' ends (x -0.05 .. 0.030) nothing was scanned: not reached
  options.region_y[0] = -0.004;
  options.region_y[1] = 0.010;
  options.title = "plate_behind_wall weld SDHs (test_offline)";
  spit(folder / "analysis.yaml", si::analysisYaml(options));
  spit(folder / "timing.yaml", "acquisition (synthesis + TFM + storage): " + std::to_string(acquire_s) + "\n");
  const auto t1 = std::chrono::steady_clock::now();
  const si::AnalysisResult r = si::analyse(online, options);
  si::ReportContext ctx;
  ctx.settings.emplace_back("scene", "plate_behind_wall (snake_sim probe view, 32 elements)");
  ctx.mission_timing = si::readTiming(folder.string());
  si::writeResults(folder.string(), r, options, ctx);
  const double online_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  std::printf("%zu frames: acquisition %.1f s (%.0f ms per frame), online analysis %.2f s\n", points.size(), acquire_s,
              1e3 * acquire_s / points.size(), online_s);

  // Against the scene: the two holes, no other call. The image sees a hole's top face (one radius above its axis);
  // its -6 dB length along the scan is its length plus the simulator's two-way elevation flank past each end: the
  // probe view gives a hole full amplitude while the imaging plane still cuts it and 0.25^((2 d / w)^2) at d past its
  // end, -6 dB at d = w / (2 sqrt 2), so L + w / sqrt 2 (w = 10 mm, + 7.1 mm).
  ASSERT_EQ(r.lines.size(), 3u);
  ASSERT_EQ(r.detection.defects.size(), 2u) << slurp(folder / "defects.json");
  const double beam_flanks = 0.010 / std::sqrt(2.0);
  for (const char* id : {"sdh_weld_2mm", "sdh_weld_1mm"}) {
    const snake_world::Defect& truth = sceneDefect(plate, id);
    const si::DetectedDefect* best = nullptr;
    double best_d = 1e9;
    for (const si::DetectedDefect& d : r.detection.defects) {
      const double e =
          std::sqrt(std::pow(d.position[0] - truth.position.x(), 2) + std::pow(d.position[1] - truth.position.y(), 2) +
                    std::pow(d.position[2] - truth.position.z(), 2));
      if (e < best_d) {
        best_d = e;
        best = &d;
      }
    }
    ASSERT_NE(best, nullptr);
    const double dz_top = best->position[2] - (truth.position.z() - 0.5 * truth.diameter);
    std::printf(
        "%s: found at (%.2f, %.2f, %.2f) mm, error %.2f mm to the axis (%.2f mm in depth to its top face); "
        "-6 dB length %.2f mm (true %.1f, + flanks %.1f), height %.2f mm (diameter %.1f), peak %.1f dB, "
        "%zu frames\n",
        id, best->position[0] * 1e3, best->position[1] * 1e3, best->position[2] * 1e3, best_d * 1e3, dz_top * 1e3,
        best->extent[0] * 1e3, truth.length * 1e3, beam_flanks * 1e3, best->extent[2] * 1e3, truth.diameter * 1e3,
        best->peak_db, best->frames.size());
    EXPECT_LE(best_d, 1.5e-3) << id;
    EXPECT_NEAR(best->extent[0], truth.length + beam_flanks, 1.5e-3) << id;
    EXPECT_NEAR(best->extent[2], truth.diameter, 1.5e-3) << id;
  }
  // sdh_weld_2mm is in the swaths of both of its lines: one defect, frames from both.
  const si::DetectedDefect& big = r.detection.defects[0];
  EXPECT_LT(big.frames.front(), 61);
  EXPECT_GE(big.frames.back(), 61);
  EXPECT_EQ(r.frames_uncoupled, 1);
  EXPECT_GT(r.coverage.uncoupled, 0);
  EXPECT_GT(r.coverage.not_reached, 0);

  // Offline, from the folder alone: the same bytes.
  const std::string tool = SNAKE_INSPECTION_OFFLINE;
  ASSERT_EQ(run(tool + " " + folder.string() + " --out " + (folder / "offline").string()), 0);
  EXPECT_EQ(slurp(folder / "offline" / "defects.json"), slurp(folder / "defects.json"));
  EXPECT_TRUE(fs::exists(folder / "offline" / "report.html"));
  EXPECT_TRUE(fs::exists(folder / "offline" / "cscan.png"));

  // Other TFM settings (linear interpolation on the raw record): the images are formed again from the stored FMC;
  // the same two holes, within a fraction of a millimetre.
  spit(folder / "tfm_linear.yaml", tfmYaml("linear", 1));
  ASSERT_EQ(run(tool + " " + folder.string() + " --quiet --out " + (folder / "linear").string() + " --tfm " +
                (folder / "tfm_linear.yaml").string()),
            0);
  const std::string linear = slurp(folder / "linear" / "defects.json");
  EXPECT_NE(linear, slurp(folder / "defects.json"));
  std::smatch m;
  const std::regex pos("\"position_m\": \\[([-0-9.e]+), ([-0-9.e]+), ([-0-9.e]+)\\]");
  int found = 0;
  for (auto it = std::sregex_iterator(linear.begin(), linear.end(), pos); it != std::sregex_iterator(); ++it, ++found) {
    ASSERT_LT(found, 2) << linear;
    const si::DetectedDefect& d = r.detection.defects[static_cast<std::size_t>(found)];
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(std::stod((*it)[a + 1].str()), d.position[a], 0.5e-3) << linear;
  }
  EXPECT_EQ(found, 2);
  // Other detection settings: a threshold above the weaker hole leaves one defect.
  si::AnalysisOptions strict = options;
  strict.detection.threshold_db = std::min(-0.5, r.detection.defects[1].peak_db + 1.0);
  spit(folder / "strict.yaml", si::analysisYaml(strict));
  ASSERT_EQ(run(tool + " " + folder.string() + " --quiet --out " + (folder / "strict").string() + " --analysis " +
                (folder / "strict.yaml").string()),
            0);
  const std::string strict_json = slurp(folder / "strict" / "defects.json");
  EXPECT_EQ(std::distance(std::sregex_iterator(strict_json.begin(), strict_json.end(), pos), std::sregex_iterator()), 1)
      << strict_json;
  if (!std::getenv("SNAKE_INSPECTION_KEEP")) fs::remove_all(folder);
}
