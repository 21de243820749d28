// inspection_offline: rebuilds the volume, the defect list and the report of a stored inspection folder, without a
// ROS master. With the folder's own analysis.yaml and the stored images it reproduces the online defects.json byte
// for byte; --analysis FILE sets other detection / volume settings, --tfm FILE (with the folder's probe.yaml or
// --probe FILE) forms the images again from the stored FMC frames with other TFM settings.
//
//   inspection_offline FOLDER [--out DIR] [--analysis FILE] [--tfm FILE] [--probe FILE] [--quiet]
//
// The results go to DIR (default FOLDER/offline, created); the last line printed is "report: <path>".
#include <snake_common/command_line.h>
#include <snake_common/options.h>
#include <snake_ut/errors.h>
#include <snake_ut/mfmc.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "snake_inspection/analysis.h"

namespace fs = std::filesystem;
namespace si = snake_inspection;

namespace {

void usage() {
  std::cerr << "usage: inspection_offline FOLDER [--out DIR] [--analysis FILE] [--tfm FILE] [--probe FILE] "
               "[--quiet]\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string folder, out, analysis_file, tfm_file, probe_file;
  bool quiet = false;
  snake_common::CommandLine cl(argc, argv);
  try {
    while (cl.next()) {
      if (cl.is("--out")) {
        out = cl.value();
      } else if (cl.is("--analysis")) {
        analysis_file = cl.value();
      } else if (cl.is("--tfm")) {
        tfm_file = cl.value();
      } else if (cl.is("--probe")) {
        probe_file = cl.value();
      } else if (cl.is("--quiet")) {
        quiet = true;
      } else if (cl.is("--help") || cl.is("-h")) {
        usage();
        return 0;
      } else if (!cl.flag().empty() && cl.flag()[0] != '-' && folder.empty()) {
        folder = cl.flag();
      } else {
        cl.unknown();
      }
    }
  } catch (const snake_common::FlagError& e) {
    std::cerr << "inspection_offline: " << e.what() << "\n";
    usage();
    return 2;
  }
  if (folder.empty()) {
    usage();
    return 2;
  }
  try {
    const auto t0 = std::chrono::steady_clock::now();
    if (out.empty()) out = (fs::path(folder) / "offline").string();
    fs::create_directories(out);
    if (analysis_file.empty()) analysis_file = (fs::path(folder) / "analysis.yaml").string();
    const si::AnalysisOptions options = si::loadAnalysisFile(analysis_file);
    const std::string mfmc = si::findMfmcFile(folder);
    std::vector<si::FrameImage> frames = si::readStoredImages(mfmc);
    si::RigidTransform to_specimen;
    const bool transformed = si::readReferenceToSpecimen(folder, &to_specimen);
    const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    si::ReportContext context;
    context.source = fs::path(mfmc).filename().string();
    context.settings.emplace_back("analysis settings", analysis_file);
    double reform_s = 0.0;
    if (!tfm_file.empty()) {
      const auto t1 = std::chrono::steady_clock::now();
      if (probe_file.empty()) probe_file = (fs::path(folder) / "probe.yaml").string();
      const snake_ut::TfmConfig config = snake_ut::loadTfmConfigFiles(tfm_file, probe_file);
      frames = si::reformImages(mfmc, config, frames);
      reform_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      context.settings.emplace_back("TFM re-formed with", tfm_file + " + " + probe_file);
    } else {
      context.settings.emplace_back("TFM images", "as stored");
    }
    if (transformed) {
      si::transformPoses(&frames, to_specimen);
      context.settings.emplace_back("poses", "stored frame -> specimen by reference_to_specimen.yaml");
    }
    const snake_ut::ImagingGrid& g = frames.front().image.grid;
    char grid[160];
    std::snprintf(grid, sizeof grid, "%d x %d pixels, x %.1f .. %.1f mm, z %.1f .. %.1f mm", g.nx, g.nz, g.x_min * 1e3,
                  g.x_max * 1e3, g.z_min * 1e3, g.z_max * 1e3);
    context.settings.emplace_back("TFM grid", grid);
    context.mission_timing = si::readTiming(folder);
    context.mission_timing.emplace_back("offline: read images", read_s);
    if (reform_s > 0) context.mission_timing.emplace_back("offline: re-form TFM", reform_s);
    const si::AnalysisResult result = si::analyse(frames, options);
    const std::string report = si::writeResults(out, result, options, context);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!quiet) {
      std::printf("%zu frames (%d coupled, %d uncoupled), %zu lines, %zu defects, %.2f s\n", frames.size(),
                  result.frames_coupled, result.frames_uncoupled, result.lines.size(), result.detection.defects.size(),
                  total);
      std::printf("%3s %9s %9s %9s %8s %8s %8s %8s %7s\n", "id", "x_mm", "y_mm", "z_mm", "len_x", "len_y", "len_z",
                  "peak_dB", "frames");
      for (const si::DetectedDefect& d : result.detection.defects) {
        const si::Vec3 at = result.volume.grid.shape.toSpecimen(d.position);  // specimen frame; extents: the volume's
        std::printf("%3d %9.2f %9.2f %9.2f %8.2f %8.2f %8.2f %8.1f %7zu\n", d.id, at[0] * 1e3, at[1] * 1e3, at[2] * 1e3,
                    d.extent[0] * 1e3, d.extent[1] * 1e3, d.extent[2] * 1e3, d.peak_db, d.frames.size());
      }
      std::printf("coverage: %.1f %% scanned, %.1f %% uncoupled, %.1f %% not reached\n",
                  result.coverage.percent(result.coverage.scanned), result.coverage.percent(result.coverage.uncoupled),
                  result.coverage.percent(result.coverage.not_reached));
    }
    std::printf("report: %s\n", report.c_str());
  } catch (const snake_common::OptionsError& e) {
    std::cerr << "inspection_offline: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "inspection_offline: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
