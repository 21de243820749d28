#include "snake_inspection/defects.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace snake_inspection {

void DetectionOptions::validate(const std::string& prefix) const {
  using snake_common::OptionsError;
  using snake_common::OptionsErrorKind;
  auto fail = [&](const std::string& key, const std::string& why) {
    throw OptionsError(OptionsErrorKind::kOutOfRange, "", prefix + "." + key, why);
  };
  if (!(threshold_db < 0.0 && threshold_db >= -120.0)) fail("threshold_db", "must be in [-120, 0) dB");
  if (!(reference_amplitude >= 0.0) || !std::isfinite(reference_amplitude))
    fail("reference_amplitude", "must be >= 0 (0: the volume's maximum)");
  if (!(snr_db >= 0.0 && snr_db <= 120.0)) fail("snr_db", "must be in [0, 120] dB");
  if (!(noise_percentile >= 0.0 && noise_percentile <= 100.0)) fail("noise_percentile", "must be in [0, 100]");
  if (min_voxels < 1) fail("min_voxels", "must be >= 1");
  if (!(merge_distance >= 0.0 && merge_distance <= 0.1)) fail("merge_distance", "must be in [0, 0.1] m");
}

DetectionOptions loadDetectionOptions(const snake_common::OptionsReader& map) {
  DetectionOptions o;
  o.threshold_db = map.getInRange("threshold_db", -120.0, -1e-9, o.threshold_db);
  o.reference_amplitude = map.getInRange("reference_amplitude", 0.0, 1e30, o.reference_amplitude);
  o.snr_db = map.getInRange("snr_db", 0.0, 120.0, o.snr_db);
  o.noise_percentile = map.getInRange("noise_percentile", 0.0, 100.0, o.noise_percentile);
  o.min_voxels = map.getInt("min_voxels", 1, 1000000, o.min_voxels);
  o.merge_distance = map.getInRange("merge_distance", 0.0, 0.1, o.merge_distance);
  o.validate(map.path());
  return o;
}

double toDb(double amplitude, double reference) {
  if (!(amplitude > 0.0) || !(reference > 0.0)) return -200.0;
  return 20.0 * std::log10(amplitude / reference);
}

namespace {

struct Index3 {
  int x, y, z;
};

/** Measures one defect from its voxels (flat indices). */
DetectedDefect measure(const Volume& v, const std::vector<std::size_t>& voxels) {
  const VolumeGrid& g = v.grid;
  auto unflatten = [&](std::size_t i) {
    Index3 r;
    r.x = static_cast<int>(i % g.nx);
    r.y = static_cast<int>((i / g.nx) % g.ny);
    r.z = static_cast<int>(i / (static_cast<std::size_t>(g.nx) * g.ny));
    return r;
  };
  DetectedDefect d;
  d.voxels = static_cast<int>(voxels.size());
  std::size_t peak = voxels.front();
  int lo[3] = {g.nx, g.ny, g.nz}, hi[3] = {-1, -1, -1};
  for (std::size_t i : voxels) {
    if (v.value[i] > v.value[peak] || (v.value[i] == v.value[peak] && i < peak)) peak = i;
    const Index3 c = unflatten(i);
    const int ci[3] = {c.x, c.y, c.z};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], ci[a]);
      hi[a] = std::max(hi[a], ci[a]);
    }
  }
  d.peak_amplitude = v.value[peak];
  const Index3 pk = unflatten(peak);
  d.peak_position = g.centre(pk.x, pk.y, pk.z);
  const double half = 0.5 * d.peak_amplitude;
  double w = 0.0;
  Vec3 sum{{0, 0, 0}};
  d.box_min = {1e30, 1e30, 1e30};
  d.box_max = {-1e30, -1e30, -1e30};
  for (std::size_t i : voxels) {
    if (v.value[i] < half) continue;
    const Index3 c = unflatten(i);
    const Vec3 p = g.centre(c.x, c.y, c.z);
    for (int a = 0; a < 3; ++a) {
      sum[a] += v.value[i] * p[a];
      d.box_min[a] = std::min(d.box_min[a], p[a]);
      d.box_max[a] = std::max(d.box_max[a], p[a]);
    }
    w += v.value[i];
  }
  for (int a = 0; a < 3; ++a) d.position[a] = sum[a] / w;
  // -6 dB drop per axis on the profile of the largest amplitude per slice inside the component's box (one slice more
  // each side along the axis, so that each crossing has a sample below half the peak when the volume has one).
  const int n[3] = {g.nx, g.ny, g.nz};
  for (int a = 0; a < 3; ++a) {
    const int s0 = std::max(0, lo[a] - 1), s1 = std::min(n[a] - 1, hi[a] + 1);
    std::vector<double> profile(static_cast<std::size_t>(s1 - s0 + 1), 0.0);
    int b0[3] = {lo[0], lo[1], lo[2]}, b1[3] = {hi[0], hi[1], hi[2]};
    b0[a] = s0;
    b1[a] = s1;
    for (int z = b0[2]; z <= b1[2]; ++z)
      for (int y = b0[1]; y <= b1[1]; ++y)
        for (int x = b0[0]; x <= b1[0]; ++x) {
          const std::size_t i = g.index(x, y, z);
          if (v.hits[i] == 0) continue;
          const int s = (a == 0 ? x : a == 1 ? y : z) - s0;
          profile[s] = std::max(profile[s], static_cast<double>(v.value[i]));
        }
    const int m = static_cast<int>(profile.size());
    int first = -1, last = -1;
    for (int s = 0; s < m; ++s)
      if (profile[s] >= half) {
        if (first < 0) first = s;
        last = s;
      }
    double f_lo = first - 0.5, f_hi = last + 0.5;  // a crossing beyond the data: half a voxel out
    if (first > 0) f_lo = (first - 1) + (half - profile[first - 1]) / (profile[first] - profile[first - 1]);
    if (last < m - 1) f_hi = last + (profile[last] - half) / (profile[last] - profile[last + 1]);
    d.extent[a] = (f_hi - f_lo) * g.voxel;
  }
  return d;
}

double boxGap(const DetectedDefect& a, const DetectedDefect& b) {
  double s = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double gap = std::max({0.0, b.box_min[k] - a.box_max[k], a.box_min[k] - b.box_max[k]});
    s += gap * gap;
  }
  return std::sqrt(s);
}

}  // namespace

DetectionResult extractDefects(const Volume& volume, const DetectionOptions& options) {
  options.validate();
  const VolumeGrid& g = volume.grid;
  DetectionResult r;
  std::vector<float> scanned;
  scanned.reserve(volume.value.size());
  for (std::size_t i = 0; i < volume.value.size(); ++i)
    if (volume.hits[i] > 0) scanned.push_back(volume.value[i]);
  r.scanned_voxels = scanned.size();
  if (scanned.empty()) return r;
  const float maximum = *std::max_element(scanned.begin(), scanned.end());
  r.reference_amplitude = options.reference_amplitude > 0.0 ? options.reference_amplitude : maximum;
  const std::size_t k = std::min(
      scanned.size() - 1, static_cast<std::size_t>(options.noise_percentile / 100.0 * (scanned.size() - 1) + 0.5));
  std::nth_element(scanned.begin(), scanned.begin() + static_cast<std::ptrdiff_t>(k), scanned.end());
  r.noise_floor = scanned[k];
  r.noise_floor_db = toDb(r.noise_floor, r.reference_amplitude);
  r.detection_level = std::max(r.reference_amplitude * std::pow(10.0, options.threshold_db / 20.0),
                               r.noise_floor * std::pow(10.0, options.snr_db / 20.0));
  r.detection_level_db = toDb(r.detection_level, r.reference_amplitude);
  const double low = 0.5 * r.detection_level;
  if (!(r.detection_level > 0.0)) return r;

  // 26-connected components over the voxels at or above `low`.
  std::vector<int> label(g.size(), -1);
  std::vector<std::vector<std::size_t>> components;
  std::vector<std::size_t> stack;
  for (std::size_t seed = 0; seed < g.size(); ++seed) {
    if (label[seed] >= 0 || volume.hits[seed] == 0 || volume.value[seed] < low) continue;
    const int id = static_cast<int>(components.size());
    components.emplace_back();
    std::vector<std::size_t>& comp = components.back();
    label[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      comp.push_back(i);
      const int x = static_cast<int>(i % g.nx), y = static_cast<int>((i / g.nx) % g.ny);
      const int z = static_cast<int>(i / (static_cast<std::size_t>(g.nx) * g.ny));
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy, zz = z + dz;
            if (xx < 0 || yy < 0 || zz < 0 || xx >= g.nx || yy >= g.ny || zz >= g.nz) continue;
            const std::size_t j = g.index(xx, yy, zz);
            if (label[j] >= 0 || volume.hits[j] == 0 || volume.value[j] < low) continue;
            label[j] = id;
            stack.push_back(j);
          }
    }
  }
  std::vector<std::vector<std::size_t>> kept;
  for (auto& c : components) {
    float peak = 0.0f;
    for (std::size_t i : c) peak = std::max(peak, volume.value[i]);
    if (peak >= r.detection_level && static_cast<int>(c.size()) >= options.min_voxels) {
      std::sort(c.begin(), c.end());
      kept.push_back(std::move(c));
    }
  }
  // Merge defects whose -6 dB boxes come within merge_distance, until nothing changes.
  std::vector<int> merged(kept.size(), 1);
  std::vector<DetectedDefect> measured;
  for (const auto& c : kept) measured.push_back(measure(volume, c));
  bool changed = true;
  while (changed) {
    changed = false;
    for (std::size_t a = 0; a < kept.size() && !changed; ++a)
      for (std::size_t b = a + 1; b < kept.size() && !changed; ++b) {
        if (boxGap(measured[a], measured[b]) > options.merge_distance) continue;
        kept[a].insert(kept[a].end(), kept[b].begin(), kept[b].end());
        std::sort(kept[a].begin(), kept[a].end());
        merged[a] += merged[b];
        kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(b));
        merged.erase(merged.begin() + static_cast<std::ptrdiff_t>(b));
        measured.erase(measured.begin() + static_cast<std::ptrdiff_t>(b));
        measured[a] = measure(volume, kept[a]);
        changed = true;
      }
  }
  for (std::size_t a = 0; a < measured.size(); ++a) {
    measured[a].merged = merged[a];
    measured[a].peak_db = toDb(measured[a].peak_amplitude, r.reference_amplitude);
  }
  std::stable_sort(measured.begin(), measured.end(), [](const DetectedDefect& a, const DetectedDefect& b) {
    return a.peak_amplitude > b.peak_amplitude;
  });
  for (std::size_t a = 0; a < measured.size(); ++a) measured[a].id = static_cast<int>(a) + 1;
  r.defects = std::move(measured);
  return r;
}

void attributeFrame(DetectionResult* result, const VolumeGrid& grid, const snake_ut::TfmImage& image,
                    const snake_ut::ProbePose& pose, int frame) {
  const snake_ut::ImagingGrid& ig = image.grid;
  std::vector<bool> seen(result->defects.size(), false);
  for (int iz = 0; iz < ig.nz; ++iz)
    for (int ix = 0; ix < ig.nx; ++ix) {
      const float v = image.at(ix, iz);
      Vec3 p{{0, 0, 0}};
      bool have_p = false;
      for (std::size_t k = 0; k < result->defects.size(); ++k) {
        const DetectedDefect& d = result->defects[k];
        if (seen[k] || v < 0.5 * d.peak_amplitude) continue;
        if (!have_p) {
          p = grid.shape.toVolume(pixelToSpecimen(pose, ig.x(ix), ig.z(iz)));  // the boxes' coordinates
          have_p = true;
        }
        bool inside = true;
        for (int a = 0; a < 3 && inside; ++a)
          inside = p[a] >= d.box_min[a] - grid.voxel && p[a] <= d.box_max[a] + grid.voxel;
        if (inside) seen[k] = true;
      }
    }
  for (std::size_t k = 0; k < seen.size(); ++k) {
    if (!seen[k]) continue;
    std::vector<int>& f = result->defects[k].frames;
    if (f.empty() || f.back() != frame) f.push_back(frame);
  }
}

namespace {

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

std::string vec(const Vec3& v) { return "[" + num(v[0]) + ", " + num(v[1]) + ", " + num(v[2]) + "]"; }

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o;
}

}  // namespace

std::string defectsJson(const DetectionResult& r, const std::string& frame_id, const VolumeShape& shape) {
  std::string o = "{\n  \"frame_id\": \"" + escape(frame_id) + "\",\n";
  if (shape.outer_radius > 0.0)
    o += "  \"coordinates\": \"extent and box unrolled round the pipe's axis (specimen x): along it, round it at the "
         "outer radius " +
         num(shape.outer_radius) + " m, depth\",\n";
  o += "  \"reference_amplitude\": " + num(r.reference_amplitude) + ",\n";
  o += "  \"noise_floor_db\": " + num(r.noise_floor_db) + ",\n";
  o += "  \"detection_level_db\": " + num(r.detection_level_db) + ",\n";
  o += "  \"defects\": [";
  for (std::size_t k = 0; k < r.defects.size(); ++k) {
    const DetectedDefect& d = r.defects[k];
    o += k ? ",\n" : "\n";
    o += "    {\"id\": " + std::to_string(d.id) + ", \"position_m\": " + vec(shape.toSpecimen(d.position)) +
         ", \"extent_m\": " + vec(d.extent) + ", \"peak_db\": " + num(d.peak_db) +
         ", \"peak_amplitude\": " + num(d.peak_amplitude) +
         ", \"peak_position_m\": " + vec(shape.toSpecimen(d.peak_position)) + ", \"box_min_m\": " + vec(d.box_min) +
         ", \"box_max_m\": " + vec(d.box_max) + ", \"voxels\": " + std::to_string(d.voxels) +
         ", \"merged\": " + std::to_string(d.merged) + ", \"frames\": [";
    for (std::size_t f = 0; f < d.frames.size(); ++f) o += (f ? ", " : "") + std::to_string(d.frames[f]);
    o += "]}";
  }
  o += r.defects.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return o;
}

}  // namespace snake_inspection
