#include "snake_vision/scan_plan.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace snake_vision {

namespace {

using snake_common::require;
using Vec3 = Eigen::Vector3d;

std::string key(const std::string& prefix, const std::string& k) { return prefix.empty() ? k : prefix + "." + k; }

// Parameter-space direction (a, b) whose tangent a du + b dv is the projection of @p d on the tangent plane, of
// unit length on the surface.
Eigen::Vector2d parameterDirection(const SurfacePoint& sp, const Vec3& d) {
  const Vec3 t = d - d.dot(sp.normal) * sp.normal;
  Eigen::Matrix<double, 3, 2> j;
  j.col(0) = sp.du;
  j.col(1) = sp.dv;
  Eigen::Vector2d ab = (j.transpose() * j).ldlt().solve(j.transpose() * t);
  const double len = (j * ab).norm();
  return ab / len;
}

}  // namespace

void ScanPlanOptions::validate(const std::string& prefix) const {
  require(snake_common::finiteIn(coverage_width, 1e-3, 0.5), key(prefix, "coverage_width"),
          "must be in [0.001, 0.5] m");
  require(snake_common::finiteIn(overlap, 0.10, 0.9), key(prefix, "overlap"),
          "must be in [0.10, 0.9] (ASME V asks for at least 10 %)");
  require(snake_common::finiteIn(element_length, 1e-4, 0.1), key(prefix, "element_length"),
          "must be in [0.0001, 0.1] m");
  require(snake_common::finiteIn(centre_frequency, 1e5, 1e8), key(prefix, "centre_frequency"),
          "must be in [1e5, 1e8] Hz");
  require(snake_common::finiteIn(velocity, 100.0, 20000.0), key(prefix, "velocity"), "must be in [100, 20000] m/s");
  require(snake_common::finiteIn(deepest_depth, 1e-3, 1.0), key(prefix, "deepest_depth"), "must be in [0.001, 1] m");
  require(snake_common::finiteIn(max_step, 1e-4, 0.1), key(prefix, "max_step"), "must be in [0.0001, 0.1] m");
  require(snake_common::finiteIn(standoff, 0.0, 1.0), key(prefix, "standoff"), "must be in [0, 1] m");
  require(snake_common::finiteIn(weld_max_offset, 0.0, 0.5), key(prefix, "weld_max_offset"), "must be in [0, 0.5] m");
  require(snake_common::finiteIn(weld_max_turn_deg, 0.0, 90.0), key(prefix, "weld_max_turn_deg"),
          "must be in [0, 90] deg");
}

double ScanPlanOptions::beamWidth(double z) const {
  const double lambda = velocity / centre_frequency;
  return std::max(0.88 * lambda * z / element_length, 0.22 * element_length);
}

double ScanPlanOptions::nominalStep() const { return std::min(max_step, (1.0 - overlap) * beamWidth(deepest_depth)); }

ScanPlanOptions loadScanPlanOptions(const snake_common::OptionsReader& r) {
  ScanPlanOptions o;
  o.coverage_width = r.getInRange("coverage_width", 1e-3, 0.5, o.coverage_width);
  o.overlap = r.getInRange("overlap", 0.10, 0.9, o.overlap);
  o.element_length = r.getInRange("element_length", 1e-4, 0.1, o.element_length);
  o.centre_frequency = r.getInRange("centre_frequency", 1e5, 1e8, o.centre_frequency);
  o.velocity = r.getInRange("velocity", 100.0, 20000.0, o.velocity);
  o.deepest_depth = r.getInRange("deepest_depth", 1e-3, 1.0, o.deepest_depth);
  o.max_step = r.getInRange("max_step", 1e-4, 0.1, o.max_step);
  o.standoff = r.getInRange("standoff", 0.0, 1.0, o.standoff);
  o.weld_max_offset = r.getInRange("weld_max_offset", 0.0, 0.5, o.weld_max_offset);
  o.weld_max_turn_deg = r.getInRange("weld_max_turn_deg", 0.0, 90.0, o.weld_max_turn_deg);
  snake_common::validateIn(r, [&] { o.validate(r.path()); });
  return o;
}

std::optional<WeldLines> weldOf(const FitReport& fit) {
  const bool u = fit.creases_v.size() == 2 && fit.creases_u.empty();
  const bool v = fit.creases_u.size() == 2 && fit.creases_v.empty();
  if (!u && !v) return std::nullopt;
  const std::vector<double>& c = u ? fit.creases_v : fit.creases_u;
  WeldLines w;
  w.along_u = u;
  w.centre = 0.5 * (c[0] + c[1]);
  w.width = std::fabs(c[1] - c[0]);
  return w;
}

ScanPlanResult planScan(const BSplineSurface& surface, const ScanRegion& region, const ScanPlanOptions& options,
                        const std::optional<WeldLines>& weld) {
  options.validate();
  const std::string name = "region '" + region.id + "'";
  if (!region.centre.allFinite() || !region.line_direction.allFinite() || !std::isfinite(region.length) ||
      !std::isfinite(region.width))
    throw SurfaceError(name + ": centre, line direction and extents must be finite");
  if (!(region.length > 0.0 && region.width > 0.0)) throw SurfaceError(name + ": length and width must be positive");
  double distance = 0.0;
  SurfacePoint centre = surface.closest(region.centre, &distance);
  if (std::fabs(distance) > 0.1 || (centre.point - region.centre).norm() > 0.1)
    throw SurfaceError(name + ": its centre is " + std::to_string((centre.point - region.centre).norm()) +
                       " m from the fitted surface (more than 0.1 m): wrong frame or wrong part?");
  Vec3 d = region.line_direction;
  if (!(d.norm() > 1e-9) || (d - d.dot(centre.normal) * centre.normal).norm() < 0.05 * d.norm())
    throw SurfaceError(name + ": the line direction lies along the surface normal");
  ScanPlanResult plan;
  plan.roi_id = region.id;
  if (weld) {  // on the weld as found: centred across on its centre line, the lines parallel to its toes
    const double u0 = weld->along_u ? centre.u : weld->centre, v0 = weld->along_u ? weld->centre : centre.v;
    const SurfacePoint on = surface.at(u0, v0);
    const Vec3 toe = weld->along_u ? on.du : on.dv;
    const Vec3 dt = (d - d.dot(on.normal) * on.normal).normalized();
    const double turn = std::acos(std::clamp(std::fabs(toe.normalized().dot(dt)), 0.0, 1.0));
    const double offset = (on.point - centre.point).norm();
    char buf[240];
    if (!surface.supported(u0, v0) || offset > options.weld_max_offset ||
        turn > options.weld_max_turn_deg * M_PI / 180.0) {
      std::snprintf(buf, sizeof buf,
                    "the weld found (toes %.1f mm apart) is %.1f mm from the region's centre and turned %.1f deg "
                    "from its direction%s: not taken for the region's weld, the lines follow the region",
                    weld->width * 1e3, offset * 1e3, turn * 180.0 / M_PI,
                    surface.supported(u0, v0) ? "" : ", its centre line beyond the data");
    } else {
      centre = on;
      d = toe.dot(d) >= 0.0 ? toe : Vec3(-toe);
      std::snprintf(buf, sizeof buf,
                    "lines along the weld found (toes %.1f mm apart), turned %.1f deg from the region's direction, "
                    "centred on it %.1f mm from the region's centre",
                    weld->width * 1e3, turn * 180.0 / M_PI, offset * 1e3);
    }
    plan.alignment = buf;
  }
  const Eigen::Vector2d along = parameterDirection(centre, d);
  const Eigen::Vector2d across = parameterDirection(centre, centre.normal.cross(d));

  const double w = options.coverage_width;
  const int lines =
      region.width <= w ? 1 : static_cast<int>(std::ceil((region.width - w) / options.nominalLineSpacing() - 1e-9)) + 1;
  plan.line_spacing = lines > 1 ? (region.width - w) / (lines - 1) : 0.0;
  plan.overlap = lines > 1 ? 1.0 - plan.line_spacing / w : 1.0;
  const int steps = std::max(1, static_cast<int>(std::ceil(region.length / options.nominalStep() - 1e-9)));
  plan.step = region.length / steps;
  const auto offsetOf = [&](int l) { return lines > 1 ? -0.5 * (region.width - w) + l * plan.line_spacing : 0.0; };
  const auto alongOf = [&](int kk) { return -0.5 * region.length + kk * plan.step; };
  // planned[l][kk]: raster point kk of line l was planned (not clipped).
  std::vector<std::vector<char>> planned(static_cast<std::size_t>(lines), std::vector<char>(steps + 1, 0));
  for (int l = 0; l < lines; ++l) {
    PlannedLine line;
    const double c = offsetOf(l);
    for (int k = 0; k <= steps; ++k) {
      const int kk = l % 2 == 0 ? k : steps - k;  // boustrophedon
      const double a = alongOf(kk);
      const double u = centre.u + a * along[0] + c * across[0], v = centre.v + a * along[1] + c * across[1];
      if (!surface.supported(u, v)) {
        ++plan.clipped_points;
        continue;
      }
      const SurfacePoint sp = surface.at(u, v);
      const Vec3 z = -sp.normal;
      Vec3 x = across[0] * sp.du + across[1] * sp.dv;
      x = (x - x.dot(z) * z).normalized();
      Eigen::Matrix3d rot;
      rot.col(0) = x;
      rot.col(1) = z.cross(x);
      rot.col(2) = z;
      PlannedPoint p;
      p.pose.linear() = rot;
      p.pose.translation() = sp.point;
      p.line = l;
      p.index = static_cast<int>(line.points.size());
      p.curvature = sp.k1;
      p.u = u;
      p.v = v;
      line.points.push_back(p);
      planned[static_cast<std::size_t>(l)][static_cast<std::size_t>(kk)] = 1;
    }
    if (line.points.empty()) continue;
    line.approach = line.points.front().pose;
    line.approach.translation() -= options.standoff * line.points.front().pose.linear().col(2);
    line.retreat = line.points.back().pose;
    line.retreat.translation() -= options.standoff * line.points.back().pose.linear().col(2);
    plan.points += static_cast<int>(line.points.size());
    plan.lines.push_back(std::move(line));
  }
  if (plan.points == 0) throw SurfaceError(name + " lies wholly beyond the fitted surface: no point to scan");
  // Coverage on a grid of about 1 mm (at most 400 x 400 samples): inside a swath of a line that has a planned point
  // within half a step.
  const int na = std::clamp(static_cast<int>(region.length / 1e-3) + 1, 2, 400);
  const int nc = std::clamp(static_cast<int>(region.width / 1e-3) + 1, 2, 400);
  long covered = 0, beyond = 0;
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nc; ++j) {
      const double a = -0.5 * region.length + region.length * i / (na - 1);
      const double c = -0.5 * region.width + region.width * j / (nc - 1);
      const double u = centre.u + a * along[0] + c * across[0], v = centre.v + a * along[1] + c * across[1];
      if (!surface.supported(u, v)) {
        ++beyond;
        continue;
      }
      bool in = false;
      for (int l = 0; l < lines && !in; ++l) {
        if (std::fabs(c - offsetOf(l)) > 0.5 * w + 1e-9) continue;
        // Only the raster points next to a can lie within half a step of it.
        const int k0 = static_cast<int>(std::floor((a + 0.5 * region.length) / plan.step));
        for (int kk = std::max(0, k0 - 1); kk <= std::min(steps, k0 + 1) && !in; ++kk)
          in = planned[static_cast<std::size_t>(l)][static_cast<std::size_t>(kk)] &&
               std::fabs(alongOf(kk) - a) <= 0.5 * plan.step + 1e-9;
      }
      covered += in;
    }
  const double total = static_cast<double>(na) * nc;
  plan.coverage = covered / total;
  plan.clipped_area = beyond / total;
  if (plan.clipped_points > 0) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "%s reaches past the fitted surface: %d of %d raster points clipped (%.0f %% of its area)",
                  name.c_str(), plan.clipped_points, plan.clipped_points + plan.points, 100.0 * plan.clipped_area);
    plan.clipping = buf;
  }
  return plan;
}

}  // namespace snake_vision
