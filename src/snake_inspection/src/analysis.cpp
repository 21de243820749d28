#include "snake_inspection/analysis.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace snake_inspection {

namespace fs = std::filesystem;

void AnalysisOptions::validate() const {
  using snake_common::OptionsError;
  using snake_common::OptionsErrorKind;
  auto fail = [](const std::string& key, const std::string& why) {
    throw OptionsError(OptionsErrorKind::kOutOfRange, "", "analysis." + key, why);
  };
  if (!(voxel >= 0.05e-3 && voxel <= 10e-3)) fail("volume.voxel", "must be in [0.05, 10] mm");
  if (!std::isfinite(elevation_half_width) || elevation_half_width > 0.05)
    fail("volume.elevation_half_width", "must be <= 0.05 m (< 0: from the frame step)");
  if (!(depth_min >= 0.0 && depth_max > depth_min && depth_max <= 1.0))
    fail("volume.depth", "must be [min, max] with 0 <= min < max <= 1 m");
  if (!(pipe_outer_radius >= 0.0 && pipe_outer_radius <= 5.0))
    fail("volume.pipe_outer_radius", "must be in [0, 5] m (0: a plate)");
  if (pipe_outer_radius > 0.0 && depth_max >= pipe_outer_radius)
    fail("volume.depth", "must lie inside the pipe's outer radius");
  if (has_region && !(region_x[1] > region_x[0] && region_y[1] > region_y[0]))
    fail("region", "x and y must be [min, max] with min < max");
  if (!(dynamic_range_db >= 6.0 && dynamic_range_db <= 120.0)) fail("report.dynamic_range_db", "must be in [6, 120]");
  if (!std::isfinite(bscan_half_width) || bscan_half_width > 0.5)
    fail("report.bscan_half_width", "must be <= 0.5 m (< 0: the images' half width)");
  if (frame_id.empty()) fail("frame_id", "must not be empty");
  detection.validate("analysis.detection");
}

AnalysisOptions loadAnalysisOptions(const snake_common::OptionsReader& map) {
  AnalysisOptions o;
  if (map.hasMap("volume")) {
    const snake_common::OptionsReader v = map.map("volume");
    o.voxel = v.getInRange("voxel", 0.05e-3, 10e-3, o.voxel);
    o.compounding =
        v.getChoice("compounding", {{"max", Compounding::kMax}, {"mean", Compounding::kMean}}, o.compounding);
    o.elevation_half_width = v.getInRange("elevation_half_width", -1.0, 0.05, o.elevation_half_width);
    if (v.has("depth")) {
      const std::vector<double> d = v.getFiniteList("depth", 2);
      o.depth_min = d[0];
      o.depth_max = d[1];
    }
    o.pipe_outer_radius = v.getInRange("pipe_outer_radius", 0.0, 5.0, o.pipe_outer_radius);
  }
  if (map.hasMap("region")) {
    const snake_common::OptionsReader r = map.map("region");
    const std::vector<double> x = r.getFiniteList("x", 2), y = r.getFiniteList("y", 2);
    o.has_region = true;
    o.region_x[0] = x[0];
    o.region_x[1] = x[1];
    o.region_y[0] = y[0];
    o.region_y[1] = y[1];
  }
  if (map.hasMap("detection")) o.detection = loadDetectionOptions(map.map("detection"));
  if (map.hasMap("report")) {
    const snake_common::OptionsReader r = map.map("report");
    o.dynamic_range_db = r.getInRange("dynamic_range_db", 6.0, 120.0, o.dynamic_range_db);
    o.bscan_half_width = r.getInRange("bscan_half_width", -1.0, 0.5, o.bscan_half_width);
    o.title = r.get<std::string>("title", o.title);
  }
  o.frame_id = map.get<std::string>("frame_id", o.frame_id);
  try {
    o.validate();
  } catch (const snake_common::OptionsError& e) {
    throw e.withFile(map.file());
  }
  return o;
}

AnalysisOptions loadAnalysisFile(const std::string& path) {
  const snake_common::OptionsReader root = snake_common::OptionsReader::fromFile(path, "analysis");
  const AnalysisOptions o = loadAnalysisOptions(root);
  root.finish();
  return o;
}

namespace {

std::string exact(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string fixed(double v, int digits) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  std::string s = b;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);  // no "-0.0"
  return s;
}

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::string analysisYaml(const AnalysisOptions& o) {
  std::ostringstream s;
  s << "analysis:\n  frame_id: " << quoted(o.frame_id) << "\n  volume:\n    voxel: " << exact(o.voxel)
    << "\n    compounding: " << toString(o.compounding)
    << "\n    elevation_half_width: " << exact(o.elevation_half_width) << "\n    depth: [" << exact(o.depth_min) << ", "
    << exact(o.depth_max) << "]\n";
  if (o.pipe_outer_radius > 0.0) s << "    pipe_outer_radius: " << exact(o.pipe_outer_radius) << "\n";
  if (o.has_region)
    s << "  region:\n    x: [" << exact(o.region_x[0]) << ", " << exact(o.region_x[1]) << "]\n    y: ["
      << exact(o.region_y[0]) << ", " << exact(o.region_y[1]) << "]\n";
  const DetectionOptions& d = o.detection;
  s << "  detection:\n    threshold_db: " << exact(d.threshold_db)
    << "\n    reference_amplitude: " << exact(d.reference_amplitude) << "\n    snr_db: " << exact(d.snr_db)
    << "\n    noise_percentile: " << exact(d.noise_percentile) << "\n    min_voxels: " << d.min_voxels
    << "\n    merge_distance: " << exact(d.merge_distance) << "\n";
  s << "  report:\n    title: " << quoted(o.title) << "\n    dynamic_range_db: " << exact(o.dynamic_range_db)
    << "\n    bscan_half_width: " << exact(o.bscan_half_width) << "\n";
  return s.str();
}

std::vector<ScanLine> findScanLines(const std::vector<FrameImage>& frames, const VolumeShape& shape) {
  std::vector<int> idx;
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].record.pose_valid && frames[i].record.coupled) idx.push_back(static_cast<int>(i));
  std::vector<ScanLine> lines;
  if (idx.empty()) return lines;
  std::vector<double> steps;
  // In the volume's coordinates: a circumferential line on a pipe is straight there.
  auto pos = [&](int i) { return shape.toVolume(frames[static_cast<std::size_t>(i)].record.pose.position); };
  auto dist = [](const snake_ut::Vec3& a, const snake_ut::Vec3& b) {
    return std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) + std::pow(a[2] - b[2], 2));
  };
  for (std::size_t k = 1; k < idx.size(); ++k) steps.push_back(dist(pos(idx[k - 1]), pos(idx[k])));
  const double step = median(steps);
  ScanLine cur;
  cur.first = cur.last = idx[0];
  snake_ut::Vec3 dir{{0, 0, 0}};
  bool have_dir = false;
  auto close = [&]() {
    cur.index = static_cast<int>(lines.size());
    const snake_ut::Vec3 a = pos(cur.first), b = pos(cur.last);
    cur.start = {a[0], a[1], a[2]};
    cur.end = {b[0], b[1], b[2]};
    lines.push_back(cur);
  };
  for (std::size_t k = 1; k < idx.size(); ++k) {
    const snake_ut::Vec3 a = pos(idx[k - 1]), b = pos(idx[k]);
    const double d = dist(a, b);
    snake_ut::Vec3 u{{0, 0, 0}};
    if (d > 0)
      for (int j = 0; j < 3; ++j) u[j] = (b[j] - a[j]) / d;
    const bool jump = d > 3.0 * step + 1e-9;
    const bool turn = have_dir && d > 0 && (u[0] * dir[0] + u[1] * dir[1] + u[2] * dir[2]) < std::cos(M_PI / 6);
    if (jump || turn) {
      close();
      cur.first = cur.last = idx[k];
      have_dir = false;
      continue;
    }
    cur.last = idx[k];
    if (!have_dir && d > 0) {
      dir = u;
      have_dir = true;
    }
  }
  close();
  return lines;
}

AnalysisResult analyse(const std::vector<FrameImage>& frames, const AnalysisOptions& options) {
  options.validate();
  AnalysisResult r;
  auto t0 = std::chrono::steady_clock::now();
  r.frames = static_cast<int>(frames.size());
  for (const FrameImage& f : frames) {
    if (!f.record.pose_valid) {
      ++r.frames_without_pose;
    } else if (f.record.coupled) {
      ++r.frames_coupled;
    } else {
      ++r.frames_uncoupled;
    }
  }
  if (r.frames_coupled + r.frames_uncoupled == 0) throw std::invalid_argument("analysis: no frame has a probe pose");
  VolumeShape shape;
  shape.outer_radius = options.pipe_outer_radius;
  r.lines = findScanLines(frames, shape);  // the lines' ends in the volume's coordinates, as the figures draw them
  // The splat: half the median step along the lines.
  if (options.elevation_half_width >= 0.0) {
    r.elevation_half_width = options.elevation_half_width;
  } else {
    std::vector<double> steps;  // between consecutive coupled frames of each line
    for (const ScanLine& l : r.lines) {
      int prev = -1;
      for (int i = l.first; i <= l.last; ++i) {
        const snake_ut::MfmcImageRecord& rec = frames[static_cast<std::size_t>(i)].record;
        if (!rec.pose_valid || !rec.coupled) continue;
        if (prev >= 0) {
          const auto& a = frames[static_cast<std::size_t>(prev)].record.pose.position;
          const auto& b = rec.pose.position;
          steps.push_back(std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) + std::pow(a[2] - b[2], 2)));
        }
        prev = i;
      }
    }
    r.elevation_half_width = 0.5 * median(steps);
  }
  // The volume covers the footprint of every framed pixel at the volume's depths (snapped to the voxel), in the
  // volume's coordinates (a pipe's unrolled).
  double lo[2] = {1e30, 1e30}, hi[2] = {-1e30, -1e30};
  double half_image = 0.0;
  for (const FrameImage& f : frames) {
    if (!f.record.pose_valid) continue;
    const snake_ut::ImagingGrid& g = f.image.grid;
    half_image = std::max({half_image, std::abs(g.x_min), std::abs(g.x_max)});
    for (double x : {g.x_min, g.x_max})
      for (double z : {options.depth_min, options.depth_max})
        for (double y : {-r.elevation_half_width, r.elevation_half_width}) {
          Vec3 p = pixelToSpecimen(f.record.pose, x, z);
          for (int a = 0; a < 3; ++a) p[a] += y * f.record.pose.y_direction[a];
          const Vec3 q = shape.toVolume(p);
          for (int a = 0; a < 2; ++a) {
            lo[a] = std::min(lo[a], q[a]);
            hi[a] = std::max(hi[a], q[a]);
          }
        }
  }
  if (options.has_region) {  // the region is always inside the map, so that its coverage can be counted
    lo[0] = std::min(lo[0], options.region_x[0]);
    hi[0] = std::max(hi[0], options.region_x[1]);
    lo[1] = std::min(lo[1], options.region_y[0]);
    hi[1] = std::max(hi[1], options.region_y[1]);
  }
  const double v = options.voxel;
  const Vec3 box_lo{std::floor(lo[0] / v) * v, std::floor(lo[1] / v) * v, options.depth_min};
  const Vec3 box_hi{std::ceil(hi[0] / v) * v, std::ceil(hi[1] / v) * v, options.depth_max};
  VolumeGrid grid = VolumeGrid::covering(box_lo, box_hi, v);
  grid.shape = shape;
  Compounder compounder(grid, options.compounding, r.elevation_half_width);
  std::vector<unsigned char> uncoupled_cells(static_cast<std::size_t>(grid.nx) * grid.ny, 0);
  const int k_max = static_cast<int>(std::floor(r.elevation_half_width / v + 0.5));
  for (const FrameImage& f : frames) {
    if (!f.record.pose_valid) continue;
    if (f.record.coupled) {
      compounder.add(f.image, f.record.pose);
      continue;
    }
    const snake_ut::ImagingGrid& g = f.image.grid;
    for (int ix = 0; ix < g.nx; ++ix)
      for (int k = -k_max; k <= k_max; ++k) {
        Vec3 p = pixelToSpecimen(f.record.pose, g.x(ix), 0.5 * (options.depth_min + options.depth_max));
        for (int a = 0; a < 3; ++a) p[a] += k * v * f.record.pose.y_direction[a];
        int cx, cy, cz;
        if (grid.locateSpecimen(p, &cx, &cy, &cz)) uncoupled_cells[static_cast<std::size_t>(cy) * grid.nx + cx] = 1;
      }
  }
  r.volume = compounder.volume();
  r.timing.emplace_back("compounding", seconds(t0));
  t0 = std::chrono::steady_clock::now();
  r.detection = extractDefects(r.volume, options.detection);
  for (const FrameImage& f : frames)
    if (f.record.pose_valid && f.record.coupled)
      attributeFrame(&r.detection, grid, f.image, f.record.pose, f.record.frame);
  r.timing.emplace_back("detection", seconds(t0));
  t0 = std::chrono::steady_clock::now();
  r.cscan = cscan(r.volume);
  r.bscan_half_width = options.bscan_half_width >= 0.0 ? options.bscan_half_width : half_image;
  for (const ScanLine& l : r.lines) r.bscans.push_back(bscan(r.volume, l.start, l.end, r.bscan_half_width));
  // Coverage over the region's cells (all cells without a region).
  CoverageSummary& c = r.coverage;
  c.map.geometry = r.cscan;
  c.map.geometry.value.clear();
  c.map.state.assign(static_cast<std::size_t>(grid.nx) * grid.ny, CoverageState::kOutside);
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int ix = 0; ix < grid.nx; ++ix) {
      const Vec3 p = grid.centre(ix, iy, 0);
      const bool inside =
          !options.has_region || (p[0] >= options.region_x[0] - 1e-9 && p[0] <= options.region_x[1] + 1e-9 &&
                                  p[1] >= options.region_y[0] - 1e-9 && p[1] <= options.region_y[1] + 1e-9);
      if (!inside) continue;
      const std::size_t i = static_cast<std::size_t>(iy) * grid.nx + ix;
      ++c.cells;
      if (!std::isnan(r.cscan.value[i])) {
        c.map.state[i] = CoverageState::kScanned;
        ++c.scanned;
      } else if (uncoupled_cells[i]) {
        c.map.state[i] = CoverageState::kUncoupled;
        ++c.uncoupled;
      } else {
        c.map.state[i] = CoverageState::kNotReached;
        ++c.not_reached;
      }
    }
  r.timing.emplace_back("maps", seconds(t0));
  return r;
}

namespace {

std::string html(const std::string& s) {
  std::string o;
  for (char ch : s) {
    if (ch == '<') {
      o += "&lt;";
    } else if (ch == '>') {
      o += "&gt;";
    } else if (ch == '&') {
      o += "&amp;";
    } else {
      o += ch;
    }
  }
  return o;
}

std::string mmv(const Vec3& v, int digits = 1) {
  return fixed(v[0] * 1e3, digits) + ", " + fixed(v[1] * 1e3, digits) + ", " + fixed(v[2] * 1e3, digits);
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + path);
}

std::string frameList(const std::vector<int>& frames) {
  std::string s;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (k == 12) return s + " ... (" + std::to_string(frames.size()) + ")";
    s += (k ? ", " : "") + std::to_string(frames[k]);
  }
  return s;
}

}  // namespace

std::string writeResults(const std::string& folder, const AnalysisResult& r, const AnalysisOptions& o,
                         const ReportContext& context) {
  const fs::path dir(folder);
  writeFile((dir / "defects.json").string(), defectsJson(r.detection, o.frame_id, r.volume.grid.shape));
  const double ref = r.detection.reference_amplitude > 0 ? r.detection.reference_amplitude : 1.0;
  FigureStyle style;
  style.reference_amplitude = ref;
  style.dynamic_range_db = o.dynamic_range_db;
  style.title = "C-scan: max over depth " + fixed(o.depth_min * 1e3, 1) + " - " + fixed(o.depth_max * 1e3, 1) +
                (o.pipe_outer_radius > 0.0 ? " mm (unrolled: x along the axis, y round it)" : " mm (specimen x-y)");
  std::vector<FigureMarker> marks;
  for (const DetectedDefect& d : r.detection.defects)
    marks.push_back({d.box_min[0], d.box_max[0], d.box_min[1], d.box_max[1], std::to_string(d.id)});
  writeMapPng((dir / "cscan.png").string(), r.cscan, style, marks);
  writeCoveragePng((dir / "coverage.png").string(), r.coverage.map,
                   o.pipe_outer_radius > 0.0 ? "Coverage of the region (unrolled: x along the axis, y round it)"
                                             : "Coverage of the region (specimen x-y)");
  std::vector<std::string> bscan_files;
  for (std::size_t k = 0; k < r.lines.size(); ++k) {
    const ScanLine& l = r.lines[k];
    const double dx = l.end[0] - l.start[0], dy = l.end[1] - l.start[1], len = std::hypot(dx, dy);
    const double ux = len > 0 ? dx / len : 1.0, uy = len > 0 ? dy / len : 0.0;
    std::vector<FigureMarker> bm;
    for (const DetectedDefect& d : r.detection.defects) {
      const double px = d.position[0] - l.start[0], py = d.position[1] - l.start[1];
      if (std::abs(-uy * px + ux * py) > r.bscan_half_width) continue;
      double u0 = 1e30, u1 = -1e30;
      for (double x : {d.box_min[0], d.box_max[0]})
        for (double y : {d.box_min[1], d.box_max[1]}) {
          const double u = (x - l.start[0]) * ux + (y - l.start[1]) * uy;
          u0 = std::min(u0, u);
          u1 = std::max(u1, u);
        }
      bm.push_back({u0, u1, d.box_min[2], d.box_max[2], std::to_string(d.id)});
    }
    FigureStyle bs = style;
    bs.v_up = false;
    bs.title = "B-scan line " + std::to_string(l.index) + ": (" + fixed(l.start[0] * 1e3, 1) + ", " +
               fixed(l.start[1] * 1e3, 1) + ") -> (" + fixed(l.end[0] * 1e3, 1) + ", " + fixed(l.end[1] * 1e3, 1) +
               ") mm, max within " + fixed(r.bscan_half_width * 1e3, 1) + " mm across";
    const std::string name = "bscan_line" + std::to_string(l.index) + ".png";
    writeMapPng((dir / name).string(), r.bscans[k], bs, bm);
    bscan_files.push_back(name);
  }

  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << html(o.title) << "</title>\n<style>\n"
    << "body{font-family:sans-serif;margin:24px;color:#222;max-width:1100px}\n"
    << "table{border-collapse:collapse;margin:8px 0 18px}td,th{border:1px solid #bbb;padding:3px 8px;"
       "text-align:right;font-size:13px}th{background:#eee}td.l,th.l{text-align:left}\n"
    << "img{border:1px solid #ccc;margin:4px 0}h2{border-bottom:1px solid #ccc;margin-top:28px}\n"
    << ".sum{font-size:15px}\n</style></head><body>\n";
  h << "<h1>" << html(o.title) << "</h1>\n<p class=\"sum\">" << r.detection.defects.size() << " defect(s) found in "
    << r.frames << " frame(s) (" << r.frames_coupled << " coupled, " << r.frames_uncoupled << " uncoupled, "
    << r.frames_without_pose << " without a pose) on " << r.lines.size()
    << " scan line(s). Coordinates in the specimen frame <code>" << html(o.frame_id) << "</code> (mm).";
  if (!context.source.empty()) h << " Data: <code>" << html(context.source) << "</code>.";
  h << "</p>\n<h2>Defects</h2>\n<table><tr><th>id</th><th>x</th><th>y</th><th>z (depth)</th><th>length x "
       "(-6 dB)</th><th>length y</th><th>height z</th><th>peak (dB)</th><th>voxels</th><th>frames</th>"
       "<th class=\"l\">frame indices</th></tr>\n";
  for (const DetectedDefect& d : r.detection.defects) {
    const Vec3 at = r.volume.grid.shape.toSpecimen(d.position);
    h << "<tr><td>" << d.id << "</td><td>" << fixed(at[0] * 1e3, 1) << "</td><td>" << fixed(at[1] * 1e3, 1)
      << "</td><td>" << fixed(at[2] * 1e3, 1) << "</td><td>" << fixed(d.extent[0] * 1e3, 1) << "</td><td>"
      << fixed(d.extent[1] * 1e3, 1) << "</td><td>" << fixed(d.extent[2] * 1e3, 1) << "</td><td>" << fixed(d.peak_db, 1)
      << "</td><td>" << d.voxels << "</td><td>" << d.frames.size() << "</td><td class=\"l\">" << frameList(d.frames)
      << "</td></tr>\n";
  }
  h << "</table>\n<p>Detection level " << fixed(r.detection.detection_level_db, 1) << " dB, noise floor "
    << fixed(r.detection.noise_floor_db, 1) << " dB (re the reference amplitude " << fixed(ref, 5)
    << "), sizes by the -6 dB drop from each defect's peak.</p>\n";
  h << "<h2>C-scan</h2>\n<img src=\"cscan.png\" alt=\"C-scan\"><br>\n";
  h << "<h2>B-scans along the scan lines</h2>\n";
  for (const std::string& f : bscan_files) h << "<img src=\"" << f << "\" alt=\"" << f << "\"><br>\n";
  const CoverageSummary& c = r.coverage;
  h << "<h2>Coverage</h2>\n<table><tr><th class=\"l\">cells (" << fixed(o.voxel * 1e3, 2) << " mm)</th><th>count</th>"
    << "<th>%</th></tr>\n<tr><td class=\"l\">region</td><td>" << c.cells << "</td><td>100.0</td></tr>\n"
    << "<tr><td class=\"l\">scanned</td><td>" << c.scanned << "</td><td>" << fixed(c.percent(c.scanned), 1)
    << "</td></tr>\n<tr><td class=\"l\">uncoupled</td><td>" << c.uncoupled << "</td><td>"
    << fixed(c.percent(c.uncoupled), 1) << "</td></tr>\n<tr><td class=\"l\">not reached</td><td>" << c.not_reached
    << "</td><td>" << fixed(c.percent(c.not_reached), 1) << "</td></tr></table>\n"
    << "<img src=\"coverage.png\" alt=\"coverage\"><br>\n";
  h << "<h2>Timing</h2>\n<table><tr><th class=\"l\">stage</th><th>s</th></tr>\n";
  double total = 0.0;
  for (const auto& t : context.mission_timing) {
    h << "<tr><td class=\"l\">" << html(t.first) << "</td><td>" << fixed(t.second, 2) << "</td></tr>\n";
    total += t.second;
  }
  for (const auto& t : r.timing) {
    h << "<tr><td class=\"l\">analysis: " << html(t.first) << "</td><td>" << fixed(t.second, 2) << "</td></tr>\n";
    total += t.second;
  }
  h << "<tr><th class=\"l\">total</th><th>" << fixed(total, 2) << "</th></tr></table>\n";
  h << "<h2>Settings</h2>\n<table><tr><th class=\"l\">setting</th><th class=\"l\">value</th></tr>\n";
  std::vector<std::pair<std::string, std::string>> s = {
      {"voxel", fixed(o.voxel * 1e3, 2) + " mm"},
      {"compounding", toString(o.compounding)},
      {"elevation half width", fixed(r.elevation_half_width * 1e3, 2) + " mm"},
      {"volume depth", fixed(o.depth_min * 1e3, 1) + " - " + fixed(o.depth_max * 1e3, 1) + " mm"},
      {"volume grid", std::to_string(r.volume.grid.nx) + " x " + std::to_string(r.volume.grid.ny) + " x " +
                          std::to_string(r.volume.grid.nz) + " from (" + mmv(r.volume.grid.origin, 2) + ") mm"},
      {"region", o.has_region
                     ? "x " + fixed(o.region_x[0] * 1e3, 1) + " .. " + fixed(o.region_x[1] * 1e3, 1) + " mm, y " +
                           fixed(o.region_y[0] * 1e3, 1) + " .. " + fixed(o.region_y[1] * 1e3, 1) + " mm"
                     : "the frames' footprint"},
      {"detection threshold", fixed(o.detection.threshold_db, 1) + " dB re " +
                                  (o.detection.reference_amplitude > 0 ? "a fixed reference" : "the volume maximum")},
      {"detection above noise",
       fixed(o.detection.snr_db, 1) + " dB (noise = percentile " + fixed(o.detection.noise_percentile, 0) + ")"},
      {"merge distance", fixed(o.detection.merge_distance * 1e3, 1) + " mm"},
      {"minimum voxels", std::to_string(o.detection.min_voxels)},
      {"figures", fixed(o.dynamic_range_db, 0) + " dB range, B-scans max within " + fixed(r.bscan_half_width * 1e3, 1) +
                      " mm across the line"}};
  s.insert(s.end(), context.settings.begin(), context.settings.end());
  for (const auto& kv : s)
    h << "<tr><td class=\"l\">" << html(kv.first) << "</td><td class=\"l\">" << html(kv.second) << "</td></tr>\n";
  h << "</table>\n</body></html>\n";
  const std::string report = (dir / "report.html").string();
  writeFile(report, h.str());
  return report;
}

std::string findMfmcFile(const std::string& folder) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.is_regular_file() && e.path().extension() == ".mfmc") found.push_back(e.path().string());
  if (ec) throw std::runtime_error("cannot read folder " + folder + ": " + ec.message());
  if (found.size() != 1)
    throw std::runtime_error(folder + ": expected one .mfmc file, found " + std::to_string(found.size()));
  return found.front();
}

std::vector<FrameImage> readStoredImages(const std::string& path, snake_ut::ImagingGrid* grid) {
  const snake_ut::MfmcReader reader(path);
  if (reader.images() == 0) throw snake_ut::MfmcError(path + ": no TFM images stored (group USER_TFM)");
  std::vector<FrameImage> out(static_cast<std::size_t>(reader.images()));
  for (int i = 0; i < reader.images(); ++i)
    out[static_cast<std::size_t>(i)].image = reader.readImage(i, &out[static_cast<std::size_t>(i)].record);
  if (grid) *grid = out.front().image.grid;
  return out;
}

std::vector<FrameImage> reformImages(const std::string& path, const snake_ut::TfmConfig& config,
                                     const std::vector<FrameImage>& stored) {
  const snake_ut::MfmcReader reader(path);
  snake_ut::TfmEngine engine(config.tfm);
  std::vector<FrameImage> out;
  out.reserve(stored.size());
  for (const FrameImage& s : stored) {
    if (s.record.frame < 0) throw snake_ut::MfmcError(path + ": an image without its FMC frame cannot be re-formed");
    FrameImage f;
    f.record = s.record;
    f.image = engine.form(reader.readFmc(0, s.record.frame), config.setup);
    out.push_back(std::move(f));
  }
  return out;
}

void transformPoses(std::vector<FrameImage>* frames, const RigidTransform& t) {
  auto rotate = [&](const snake_ut::Vec3& v) {
    snake_ut::Vec3 o;
    for (int r = 0; r < 3; ++r)
      o[r] = t.rotation[3 * r] * v[0] + t.rotation[3 * r + 1] * v[1] + t.rotation[3 * r + 2] * v[2];
    return o;
  };
  for (FrameImage& f : *frames) {
    if (!f.record.pose_valid) continue;
    snake_ut::ProbePose& p = f.record.pose;
    p.position = rotate(p.position);
    for (int a = 0; a < 3; ++a) p.position[a] += t.translation[a];
    p.x_direction = rotate(p.x_direction);
    p.y_direction = rotate(p.y_direction);
  }
}

bool readReferenceToSpecimen(const std::string& folder, RigidTransform* t) {
  const fs::path p = fs::path(folder) / "reference_to_specimen.yaml";
  if (!fs::exists(p)) return false;
  const snake_common::OptionsReader r = snake_common::OptionsReader::fromFile(p.string());
  const std::vector<double> rot = r.getFiniteList("rotation", 9), tr = r.getFiniteList("translation", 3);
  r.finish();
  std::copy(rot.begin(), rot.end(), t->rotation.begin());
  std::copy(tr.begin(), tr.end(), t->translation.begin());
  return true;
}

void writeReferenceToSpecimen(const std::string& folder, const RigidTransform& t) {
  std::string s =
      "# transform from the stored poses' frame to the specimen frame: p' = rotation p + translation\nrotation: [";
  for (int k = 0; k < 9; ++k) s += (k ? ", " : "") + exact(t.rotation[k]);
  s += "]\ntranslation: [" + exact(t.translation[0]) + ", " + exact(t.translation[1]) + ", " + exact(t.translation[2]) +
       "]\n";
  writeFile((fs::path(folder) / "reference_to_specimen.yaml").string(), s);
}

std::vector<std::pair<std::string, double>> readTiming(const std::string& folder) {
  std::vector<std::pair<std::string, double>> out;
  const fs::path p = fs::path(folder) / "timing.yaml";
  if (!fs::exists(p)) return out;
  const YAML::Node n = YAML::LoadFile(p.string());
  if (!n.IsMap()) throw std::runtime_error(p.string() + ": expected a map stage: seconds");
  for (const auto& kv : n) out.emplace_back(kv.first.as<std::string>(), kv.second.as<double>());
  return out;
}

}  // namespace snake_inspection
