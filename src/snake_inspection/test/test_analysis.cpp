// The analysis of a set of framed images and the report: the shipped options load and round-trip, scan lines are
// found in the frame sequence, a synthetic raster over two point-like reflectors gives two defects at their places,
// the coverage counts uncoupled and unreached cells, and the report (HTML + PNG figures) is written.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "snake_inspection/analysis.h"

namespace fs = std::filesystem;
namespace si = snake_inspection;

namespace {

/** Probe row along specimen y (x_direction = +y), probe y = -x, depth +z; at (px, py) on the front face. */
snake_ut::ProbePose rowAlongY(double px, double py) {
  snake_ut::ProbePose p;
  p.position = {px, py, 0.0};
  p.x_direction = {0.0, 1.0, 0.0};
  p.y_direction = {-1.0, 0.0, 0.0};
  return p;
}

struct Reflector {
  si::Vec3 p;
  double amplitude;
  double half_length;  // along specimen x (the scan direction): full amplitude within, Gaussian beyond
};

/** An image seen from @p pose: each reflector as a spot (0.3 mm) at its (y, z), weighted by a 2 mm elevation beam
 *  past its ends, plus a low floor. */
si::FrameImage frame(const snake_ut::ProbePose& pose, const std::vector<Reflector>& rs, int index, bool coupled) {
  si::FrameImage f;
  f.image.grid = snake_ut::ImagingGrid::centred(0.0, 0.010, 0.2e-3, 81, 81);
  f.image.amplitude.assign(f.image.grid.pixels(), 0.01f);
  if (coupled) {
    for (const Reflector& r : rs) {
      const double past = std::max(0.0, std::abs(pose.position[0] - r.p[0]) - r.half_length);
      const double e = r.amplitude * std::exp(-0.5 * past * past / (2e-3 * 2e-3));
      for (int iz = 0; iz < f.image.grid.nz; ++iz)
        for (int ix = 0; ix < f.image.grid.nx; ++ix) {
          const double dy = pose.position[1] + f.image.grid.x(ix) - r.p[1], dz = f.image.grid.z(iz) - r.p[2];
          float& v = f.image.amplitude[static_cast<std::size_t>(iz) * f.image.grid.nx + ix];
          v = std::max(v, static_cast<float>(e * std::exp(-0.5 * (dy * dy + dz * dz) / (0.3e-3 * 0.3e-3))));
        }
    }
  }
  f.record.frame = index;
  f.record.scan_point = static_cast<std::uint32_t>(index);
  f.record.pose_valid = true;
  f.record.pose = pose;
  f.record.coupled = coupled;
  return f;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(Analysis, ShippedPipeOptionsKeepTheBackWallOut) {
  // pipe_girth_weld's wall is 11 mm: its depth range ends short of the back-wall echo; the rest as the plate's.
  const si::AnalysisOptions pipe = si::loadAnalysisFile(SNAKE_INSPECTION_ANALYSIS_PIPE_YAML);
  const si::AnalysisOptions plate = si::loadAnalysisFile(SNAKE_INSPECTION_ANALYSIS_YAML);
  EXPECT_DOUBLE_EQ(pipe.depth_min, 2.0e-3);
  EXPECT_DOUBLE_EQ(pipe.depth_max, 9.5e-3);
  EXPECT_LT(pipe.depth_max, 0.011);
  EXPECT_DOUBLE_EQ(pipe.voxel, plate.voxel);
  EXPECT_DOUBLE_EQ(pipe.detection.threshold_db, plate.detection.threshold_db);
}

TEST(Analysis, ShippedOptionsLoadAndRoundTrip) {
  const si::AnalysisOptions o = si::loadAnalysisFile(SNAKE_INSPECTION_ANALYSIS_YAML);
  EXPECT_DOUBLE_EQ(o.voxel, 0.5e-3);
  EXPECT_EQ(o.compounding, si::Compounding::kMax);
  si::AnalysisOptions m = o;
  m.has_region = true;
  m.region_x[0] = -0.01;
  m.region_x[1] = 0.02;
  m.region_y[0] = -0.005;
  m.region_y[1] = 0.005;
  m.compounding = si::Compounding::kMean;
  m.detection.threshold_db = -17.3;
  const auto reader = snake_common::OptionsReader::fromString(si::analysisYaml(m), "round trip", "analysis");
  const si::AnalysisOptions back = si::loadAnalysisOptions(reader);
  reader.finish();
  EXPECT_EQ(si::analysisYaml(back), si::analysisYaml(m));
  EXPECT_EQ(back.compounding, si::Compounding::kMean);
  EXPECT_DOUBLE_EQ(back.region_x[1], 0.02);
  // A bad key names itself.
  try {
    si::loadAnalysisOptions(
        snake_common::OptionsReader::fromString("analysis: {volume: {voxel: 0.0}}\n", "bad.yaml", "analysis"));
    FAIL() << "voxel 0 accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("volume.voxel"), std::string::npos) << e.what();
  }
}

TEST(Analysis, RasterOverTwoReflectorsToReport) {
  // Two lines along x (serpentine), 1 mm step, 10 mm apart in y; the images' swath is 16 mm, so the lines overlap.
  const std::vector<Reflector> rs = {{{0.004, 0.003, 0.008}, 1.0, 0.004},  // 8 mm long
                                     {{-0.006, 0.009, 0.012}, 0.5, 0.0}};  // point-like, -6 dB
  std::vector<si::FrameImage> frames;
  int n = 0;
  for (int line = 0; line < 2; ++line)
    for (int k = 0; k <= 30; ++k) {
      const double x = line == 0 ? -0.015 + 0.001 * k : 0.015 - 0.001 * k;
      const bool coupled = !(line == 1 && k == 5);  // one uncoupled point
      frames.push_back(frame(rowAlongY(x, 0.010 * line), rs, n++, coupled));
    }
  si::AnalysisOptions o;
  o.has_region = true;
  o.region_x[0] = -0.015;
  o.region_x[1] = 0.020;  // 5 mm past the end of the lines: not reached
  o.region_y[0] = -0.005;
  o.region_y[1] = 0.015;
  o.depth_min = 0.002;
  o.depth_max = 0.018;
  const si::AnalysisResult r = si::analyse(frames, o);
  EXPECT_EQ(r.frames, 62);
  EXPECT_EQ(r.frames_uncoupled, 1);
  ASSERT_EQ(r.lines.size(), 2u);
  EXPECT_EQ(r.lines[0].first, 0);
  EXPECT_EQ(r.lines[0].last, 30);
  EXPECT_EQ(r.lines[1].first, 31);
  EXPECT_NEAR(r.elevation_half_width, 0.5e-3, 1e-9);
  ASSERT_EQ(r.detection.defects.size(), 2u);
  const si::DetectedDefect& a = r.detection.defects[0];
  const si::DetectedDefect& b = r.detection.defects[1];
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a.position[k], rs[0].p[k], 0.3e-3) << k;
    EXPECT_NEAR(b.position[k], rs[1].p[k], 0.3e-3) << k;
  }
  // -6 dB length along the scan: the 8 mm plus the beam's -6 dB flanks (2 x 1.18 sigma = 4.7 mm) within a step.
  EXPECT_NEAR(a.extent[0], 0.008 + 2 * 1.1774 * 0.002, 1.0e-3);
  EXPECT_NEAR(b.peak_db, -6.0, 0.5);
  // Seen on both lines (its y is inside both swaths) but one defect, with frames of both lines.
  EXPECT_LT(a.frames.front(), 31);
  EXPECT_GE(a.frames.back(), 31);
  EXPECT_GT(r.coverage.uncoupled, 0);
  EXPECT_GT(r.coverage.not_reached, 0);
  EXPECT_EQ(r.coverage.scanned + r.coverage.uncoupled + r.coverage.not_reached, r.coverage.cells);
  EXPECT_NEAR(r.coverage.percent(r.coverage.not_reached), 100.0 * 10 / 71, 2.0);  // x 15..20 mm of -15..20

  const fs::path dir = fs::temp_directory_path() / ("snake_inspection_report_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  si::ReportContext ctx;
  ctx.settings.emplace_back("scene", "synthetic");
  ctx.mission_timing.emplace_back("scanning", 12.5);
  const std::string report = si::writeResults(dir.string(), r, o, ctx);
  for (const char* f :
       {"report.html", "defects.json", "cscan.png", "coverage.png", "bscan_line0.png", "bscan_line1.png"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
    EXPECT_GT(fs::file_size(dir / f), 100u) << f;
  }
  const std::string html = slurp(report);
  for (const char* s : {"<img src=\"cscan.png\"", "<img src=\"bscan_line1.png\"", "<td class=\"l\">scanning</td>",
                        "<td class=\"l\">synthetic</td>", "uncoupled", "not reached"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  EXPECT_EQ(slurp(dir / "defects.json"), si::defectsJson(r.detection, "specimen"));
  if (!std::getenv("SNAKE_INSPECTION_KEEP")) fs::remove_all(dir);
}

// A pipe (R 84 mm, axis the specimen x): two circumferential lines 20 mm apart along the axis, each over 69 deg of
// the circumference (100 mm), the probe row along the axis. Unrolled, the lines are straight (two, not split where
// the step turns), the reflector 6 mm deep is found where it is in the specimen frame, and the C-scan is flat.
TEST(Analysis, PipeIsUnrolledRoundItsAxis) {
  const double r0 = 0.084;
  const si::Vec3 hole{{0.003, 0.078 * std::sin(0.1), -0.078 * std::cos(0.1)}};  // 6 mm deep at theta 0.1 rad
  std::vector<si::FrameImage> frames;
  int n = 0;
  for (int line = 0; line < 2; ++line)
    for (int k = 0; k <= 30; ++k) {
      const double t = (line == 0 ? -0.6 + 0.04 * k : 0.6 - 0.04 * k), s = std::sin(t), c = std::cos(t);
      snake_ut::ProbePose pose;
      pose.position = {line == 0 ? -0.010 : 0.010, r0 * s, -r0 * c};
      pose.x_direction = {1.0, 0.0, 0.0};
      pose.y_direction = {0.0, c, s};  // x cross y = (0, -s, c): inward
      si::FrameImage f;
      f.image.grid = snake_ut::ImagingGrid::centred(0.0, 0.010, 0.2e-3, 121, 81);
      f.image.amplitude.assign(f.image.grid.pixels(), 0.01f);
      const si::Vec3 zd{{0.0, -s, c}};
      double xi = 0, zi = 0, e = 0;
      for (int a = 0; a < 3; ++a) {
        const double d = hole[a] - pose.position[a];
        xi += d * pose.x_direction[a];
        zi += d * zd[a];
        e += d * pose.y_direction[a];
      }
      const double w = std::exp(-0.5 * e * e / (2e-3 * 2e-3));
      for (int iz = 0; iz < f.image.grid.nz; ++iz)
        for (int ix = 0; ix < f.image.grid.nx; ++ix) {
          const double dx = f.image.grid.x(ix) - xi, dz = f.image.grid.z(iz) - zi;
          float& v = f.image.amplitude[static_cast<std::size_t>(iz) * f.image.grid.nx + ix];
          v = std::max(v, static_cast<float>(w * std::exp(-0.5 * (dx * dx + dz * dz) / (0.3e-3 * 0.3e-3))));
        }
      f.record.frame = n;
      f.record.scan_point = static_cast<std::uint32_t>(n++);
      f.record.pose_valid = true;
      f.record.pose = pose;
      f.record.coupled = true;
      frames.push_back(f);
    }
  si::AnalysisOptions o = si::loadAnalysisFile(SNAKE_INSPECTION_ANALYSIS_PIPE_YAML);
  EXPECT_DOUBLE_EQ(o.pipe_outer_radius, r0);
  const si::AnalysisResult r = si::analyse(frames, o);
  ASSERT_EQ(r.lines.size(), 2u);                      // a plane's analysis splits each where its steps turn by 30 deg
  EXPECT_NEAR(r.lines[0].start[1], r0 * -0.6, 1e-9);  // unrolled: the arc at the outer surface
  EXPECT_NEAR(r.lines[0].end[1], r0 * 0.6, 1e-9);
  ASSERT_EQ(r.detection.defects.size(), 1u);
  const si::DetectedDefect& d = r.detection.defects[0];
  const si::Vec3 at = r.volume.grid.shape.toSpecimen(d.position);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(at[k], hole[k], 0.4e-3) << k;
  EXPECT_NEAR(d.position[2], 0.006, 0.3e-3);  // depth below the outer surface
  EXPECT_GE(d.frames.size(), 2u);             // attributed: the frames' pixels in the defect's box
  const std::string json = si::defectsJson(r.detection, "specimen", r.volume.grid.shape);
  EXPECT_NE(json.find("\"coordinates\": \"extent and box unrolled"), std::string::npos) << json;
  const std::size_t k0 = json.find("\"position_m\": [");
  ASSERT_NE(k0, std::string::npos) << json;
  double jx = 0, jy = 0, jz = 0;
  ASSERT_EQ(std::sscanf(json.c_str() + k0, "\"position_m\": [%lf, %lf, %lf]", &jx, &jy, &jz), 3) << json;
  EXPECT_NEAR(jx, hole[0], 0.4e-3);  // the specimen frame's, not the unrolled coordinates
  EXPECT_NEAR(jy, hole[1], 0.4e-3);
  EXPECT_NEAR(jz, hole[2], 0.4e-3);
  // The shape round trip.
  const si::VolumeShape shape = r.volume.grid.shape;
  for (const si::Vec3& p : {hole, si::Vec3{{-0.02, 0.05, -0.06}}, si::Vec3{{0.0, -0.07, -0.03}}}) {
    const si::Vec3 b = shape.toSpecimen(shape.toVolume(p));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(b[k], p[k], 1e-12);
  }
  // Without the pipe's radius the same frames are four lines (the steps turn) and the hole is not at its depth.
  o.pipe_outer_radius = 0.0;
  EXPECT_GT(si::findScanLines(frames).size(), 2u);
}

TEST(Analysis, NoPoseIsAnError) {
  std::vector<si::FrameImage> frames(1);
  frames[0].image.grid = snake_ut::ImagingGrid::centred(0.0, 0.01, 1e-3, 3, 3);
  frames[0].image.amplitude.assign(9, 0.0f);
  EXPECT_THROW(si::analyse(frames, si::AnalysisOptions()), std::invalid_argument);
}

TEST(Analysis, PosesIntoTheSpecimenFrame) {
  // The plate_behind_wall specimen pose (xyz 1.80, 0, 1.00, rpy 90, 0, 90 deg): specimen x = world y, y = world z,
  // z = world x. A probe at world (1.80, 0.01, 1.02) pointing along +x is at specimen (0.01, 0.02, 0) pointing +z.
  si::RigidTransform odom_to_specimen;
  odom_to_specimen.rotation = {0, 1, 0, 0, 0, 1, 1, 0, 0};
  odom_to_specimen.translation = {0.0, -1.0, -1.8};
  std::vector<si::FrameImage> frames(1);
  frames[0].record.pose_valid = true;
  frames[0].record.pose.position = {1.80, 0.01, 1.02};
  frames[0].record.pose.x_direction = {0, 1, 0};
  frames[0].record.pose.y_direction = {0, 0, 1};
  si::transformPoses(&frames, odom_to_specimen);
  EXPECT_NEAR(frames[0].record.pose.position[0], 0.01, 1e-12);
  EXPECT_NEAR(frames[0].record.pose.position[1], 0.02, 1e-12);
  EXPECT_NEAR(frames[0].record.pose.position[2], 0.0, 1e-12);
  EXPECT_NEAR(frames[0].record.pose.x_direction[0], 1.0, 1e-12);
  EXPECT_NEAR(frames[0].record.pose.y_direction[1], 1.0, 1e-12);
  const fs::path dir = fs::temp_directory_path() / ("snake_inspection_tf_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  si::RigidTransform back;
  EXPECT_FALSE(si::readReferenceToSpecimen(dir.string(), &back));
  si::writeReferenceToSpecimen(dir.string(), odom_to_specimen);
  ASSERT_TRUE(si::readReferenceToSpecimen(dir.string(), &back));
  EXPECT_EQ(back.rotation, odom_to_specimen.rotation);
  EXPECT_EQ(back.translation, odom_to_specimen.translation);
  fs::remove_all(dir);
}
