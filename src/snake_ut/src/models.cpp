#include "snake_ut/models.h"

#include <cmath>
#include <limits>

#include "snake_ut/errors.h"
#include "yaml_helpers.h"

namespace snake_ut {

using detail::joinKey;
using detail::require;

namespace {
bool finite(double v) { return std::isfinite(v); }
}  // namespace

void LinearArray::validate(const std::string& p) const {
  require(elements >= 1 && elements <= 1024, joinKey(p, "elements"), "must be in [1, 1024]");
  require(finite(pitch) && pitch > 0 && pitch < 0.1, joinKey(p, "pitch"), "must be in (0, 0.1) m");
  require(finite(element_width) && element_width > 0 && element_width <= pitch * (1 + 1e-9),
          joinKey(p, "element_width"), "must be in (0, pitch]");
  require(finite(elevation) && elevation > 0 && elevation < 0.5, joinKey(p, "elevation"), "must be in (0, 0.5) m");
  require(finite(centre_frequency) && centre_frequency >= 1e4 && centre_frequency <= 1e9,
          joinKey(p, "centre_frequency"), "must be in [1e4, 1e9] Hz");
  require(finite(bandwidth) && bandwidth > 0.05 && bandwidth < 2.0, joinKey(p, "bandwidth"),
          "fractional bandwidth must be in (0.05, 2)");
}

void Couplant::validate(const std::string& p) const {
  if (type == CouplingType::kContact) return;
  require(finite(velocity) && velocity >= 100 && velocity <= 20000, joinKey(p, "velocity"),
          "must be in [100, 20000] m/s");
  require(finite(density) && density > 0 && density < 1e5, joinKey(p, "density"), "must be in (0, 1e5) kg/m^3");
  require(finite(angle) && std::fabs(angle) < 1.4, joinKey(p, "angle_deg"), "must be within +/-80 deg");
  require(finite(height) && height > 0 && height < 1.0, joinKey(p, "height"), "must be in (0, 1) m");
  require(std::isnan(x_offset) || std::fabs(x_offset) < 1.0, joinKey(p, "x_offset"), "must be within +/-1 m");
}

void Specimen::validate(const std::string& p) const {
  require(finite(c_l) && c_l >= 100 && c_l <= 20000, joinKey(p, "c_l"), "must be in [100, 20000] m/s");
  require(finite(c_s) && c_s >= 0 && c_s < c_l, joinKey(p, "c_s"), "must be in [0, c_l) m/s");
  require(finite(density) && density > 0 && density < 1e5, joinKey(p, "density"), "must be in (0, 1e5) kg/m^3");
  require(finite(attenuation) && attenuation >= 0 && attenuation < 1e4, joinKey(p, "attenuation"),
          "must be in [0, 1e4) Np/m");
  require(finite(reference_frequency) && reference_frequency > 0, joinKey(p, "reference_frequency"),
          "must be > 0 Hz");
  require(finite(attenuation_exponent) && attenuation_exponent >= 0 && attenuation_exponent <= 4,
          joinKey(p, "attenuation_exponent"), "must be in [0, 4]");
  require(finite(thickness) && thickness > 0 && thickness < 10, joinKey(p, "thickness"), "must be in (0, 10) m");
}

double Specimen::alpha(double f) const {
  return attenuation * std::pow(std::fabs(f) / reference_frequency, attenuation_exponent);
}

void FrontSurface::validate(const std::string& p) const {
  if (planar) return;
  require(points.size() >= 2, joinKey(p, "points"), "a polyline needs at least 2 points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    require(finite(points[i].x) && finite(points[i].z), joinKey(p, "points"), "non-finite coordinate");
    if (i > 0) require(points[i].x > points[i - 1].x, joinKey(p, "points"), "x must increase strictly");
  }
}

double FrontSurface::heightAt(double x) const {
  if (planar) return 0.0;
  if (x <= points.front().x) return points.front().z;
  if (x >= points.back().x) return points.back().z;
  std::size_t lo = 0, hi = points.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (points[mid].x <= x ? lo : hi) = mid;
  }
  const double s = (x - points[lo].x) / (points[hi].x - points[lo].x);
  return points[lo].z + s * (points[hi].z - points[lo].z);
}

FrontSurface FrontSurface::arc(double radius, double x_min, double x_max, int segments) {
  FrontSurface s;
  s.planar = false;
  for (int i = 0; i <= segments; ++i) {
    const double x = x_min + (x_max - x_min) * i / segments;
    // Circle through (0, 0) with centre (0, radius): z = R - sign(R) sqrt(R^2 - x^2).
    const double r = std::fabs(radius);
    const double z = radius - std::copysign(std::sqrt(std::max(0.0, r * r - x * x)), radius);
    s.points.push_back({x, z});
  }
  return s;
}

void AcousticSetup::validate() const {
  probe.validate("probe");
  couplant.validate("couplant");
  surface.validate("front_surface");
  specimen.validate("specimen");
  if (mode == WaveMode::kShear) require(specimen.c_s > 0, "specimen.c_s", "shear imaging needs c_s > 0");
  if (couplant.type == CouplingType::kContact)
    require(surface.planar, "front_surface", "contact coupling needs a planar front surface");
}

std::vector<Point2> AcousticSetup::elementPositions() const {
  std::vector<Point2> pos(probe.elements);
  const double span = (probe.elements - 1) * probe.pitch;
  if (couplant.type == CouplingType::kContact) {
    for (int e = 0; e < probe.elements; ++e) pos[e] = {-0.5 * span + e * probe.pitch, 0.0};
    return pos;
  }
  const double ca = std::cos(couplant.angle), sa = std::sin(couplant.angle);
  const double x0 = std::isnan(couplant.x_offset) ? -0.5 * span * ca : couplant.x_offset;
  for (int e = 0; e < probe.elements; ++e) {
    pos[e] = {x0 + e * probe.pitch * ca, -(couplant.height + e * probe.pitch * sa)};
  }
  return pos;
}

LinearArray loadLinearArray(const YAML::Node& n, const std::string& p) {
  detail::checkKeys(n, p, {"name", "elements", "pitch", "element_width", "elevation", "centre_frequency",
                           "bandwidth"});
  LinearArray a;
  detail::read(n, p, "name", &a.name);
  detail::read(n, p, "elements", &a.elements);
  detail::read(n, p, "pitch", &a.pitch);
  detail::read(n, p, "element_width", &a.element_width);
  detail::read(n, p, "elevation", &a.elevation);
  detail::read(n, p, "centre_frequency", &a.centre_frequency);
  detail::read(n, p, "bandwidth", &a.bandwidth);
  a.validate(p);
  return a;
}

Couplant loadCouplant(const YAML::Node& n, const std::string& p) {
  detail::checkKeys(n, p, {"type", "velocity", "density", "angle_deg", "height", "x_offset"});
  Couplant c;
  c.x_offset = std::numeric_limits<double>::quiet_NaN();
  std::string type = "contact";
  detail::read(n, p, "type", &type);
  if (type == "contact") {
    c.type = CouplingType::kContact;
  } else if (type == "wedge") {
    c.type = CouplingType::kWedge;
  } else if (type == "immersion" || type == "water") {
    c.type = CouplingType::kImmersion;
    c.velocity = 1480.0;
    c.density = 1000.0;
  } else {
    throw ConfigError(joinKey(p, "type"), "must be contact, wedge or immersion, not '" + type + "'");
  }
  detail::read(n, p, "velocity", &c.velocity);
  detail::read(n, p, "density", &c.density);
  detail::readDeg(n, p, "angle_deg", &c.angle);
  detail::read(n, p, "height", &c.height);
  detail::read(n, p, "x_offset", &c.x_offset);
  c.validate(p);
  return c;
}

Specimen loadSpecimen(const YAML::Node& n, const std::string& p) {
  detail::checkKeys(n, p, {"material", "c_l", "c_s", "density", "attenuation", "reference_frequency",
                           "attenuation_exponent", "thickness"});
  Specimen s;
  detail::read(n, p, "material", &s.material);
  detail::read(n, p, "c_l", &s.c_l);
  detail::read(n, p, "c_s", &s.c_s);
  detail::read(n, p, "density", &s.density);
  detail::read(n, p, "attenuation", &s.attenuation);
  detail::read(n, p, "reference_frequency", &s.reference_frequency);
  detail::read(n, p, "attenuation_exponent", &s.attenuation_exponent);
  detail::read(n, p, "thickness", &s.thickness);
  s.validate(p);
  return s;
}

FrontSurface loadFrontSurface(const YAML::Node& n, const std::string& p) {
  detail::checkKeys(n, p, {"type", "points", "radius", "x_min", "x_max", "segments"});
  FrontSurface s;
  std::string type = "planar";
  detail::read(n, p, "type", &type);
  if (type == "planar") return s;
  if (type == "polyline") {
    s.planar = false;
    const YAML::Node pts = n["points"];
    require(pts && pts.IsSequence(), joinKey(p, "points"), "a polyline needs a sequence of [x, z] points");
    for (const auto& pt : pts) {
      require(pt.IsSequence() && pt.size() == 2, joinKey(p, "points"), "each point must be [x, z]");
      try {
        s.points.push_back({pt[0].as<double>(), pt[1].as<double>()});
      } catch (const YAML::Exception&) {
        throw ConfigError(joinKey(p, "points"), "wrong type");
      }
    }
  } else if (type == "arc") {
    double radius = 0, x_min = -0.03, x_max = 0.03;
    int segments = 64;
    detail::read(n, p, "radius", &radius);
    detail::read(n, p, "x_min", &x_min);
    detail::read(n, p, "x_max", &x_max);
    detail::read(n, p, "segments", &segments);
    require(std::isfinite(radius) && std::fabs(radius) > 1e-3, joinKey(p, "radius"), "|radius| must exceed 1 mm");
    require(x_max > x_min && std::fabs(x_min) < std::fabs(radius) && std::fabs(x_max) < std::fabs(radius),
            joinKey(p, "x_min"), "x range must be increasing and inside the arc");
    require(segments >= 2 && segments <= 100000, joinKey(p, "segments"), "must be in [2, 100000]");
    s = FrontSurface::arc(radius, x_min, x_max, segments);
  } else {
    throw ConfigError(joinKey(p, "type"), "must be planar, polyline or arc, not '" + type + "'");
  }
  s.validate(p);
  return s;
}

LinearArray loadProbeFile(const std::string& path) {
  const YAML::Node root = detail::loadFile(path);
  require(root["probe"].IsDefined(), "probe", "missing in " + path);
  return loadLinearArray(root["probe"], "probe");
}

}  // namespace snake_ut
