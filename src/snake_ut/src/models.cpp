#include "snake_ut/models.h"

#include <cmath>
#include <limits>

#include "options_util.h"
#include "snake_ut/errors.h"

namespace snake_ut {

using detail::joinKey;
using detail::require;
using snake_common::OptionsErrorKind;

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
  require(finite(reference_frequency) && reference_frequency > 0, joinKey(p, "reference_frequency"), "must be > 0 Hz");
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
    // Flat on the surface; x_offset (when given) places the first element, else the array is centred.
    const double x0 = std::isnan(couplant.x_offset) ? -0.5 * span : couplant.x_offset;
    for (int e = 0; e < probe.elements; ++e) pos[e] = {x0 + e * probe.pitch, 0.0};
    return pos;
  }
  const double ca = std::cos(couplant.angle), sa = std::sin(couplant.angle);
  const double x0 = std::isnan(couplant.x_offset) ? -0.5 * span * ca : couplant.x_offset;
  for (int e = 0; e < probe.elements; ++e) {
    pos[e] = {x0 + e * probe.pitch * ca, -(couplant.height + e * probe.pitch * sa)};
  }
  return pos;
}

LinearArray loadLinearArray(const snake_common::OptionsReader& r) {
  // The probe is hardware: a file that leaves out one of its dimensions is wrong, not defaulted.
  LinearArray a;
  a.name = r.get<std::string>("name", a.name);
  a.elements = r.get<int>("elements");
  a.pitch = r.get<double>("pitch");
  a.element_width = r.get<double>("element_width");
  a.elevation = r.get<double>("elevation");
  a.centre_frequency = r.get<double>("centre_frequency");
  a.bandwidth = r.get<double>("bandwidth");
  detail::validateIn(r, [&] { a.validate(r.path()); });
  return a;
}

Couplant loadCouplant(const snake_common::OptionsReader& r) {
  Couplant c;
  c.x_offset = std::numeric_limits<double>::quiet_NaN();
  c.type = r.getChoice<CouplingType>("type", {{"contact", CouplingType::kContact},
                                              {"wedge", CouplingType::kWedge},
                                              {"immersion", CouplingType::kImmersion},
                                              {"water", CouplingType::kImmersion}});
  if (c.type == CouplingType::kImmersion) {
    c.velocity = 1480.0;
    c.density = 1000.0;
  }
  // A wedge is hardware (its geometry and material must be given); a water path is water unless said otherwise.
  const bool wedge = c.type == CouplingType::kWedge;
  c.velocity = wedge ? r.get<double>("velocity") : r.get<double>("velocity", c.velocity);
  c.density = r.get<double>("density", c.density);
  c.angle = (wedge ? r.get<double>("angle_deg") : r.get<double>("angle_deg", 0.0)) * detail::kDegToRad;
  c.height = c.type == CouplingType::kContact ? r.get<double>("height", c.height) : r.get<double>("height");
  c.x_offset = r.get<double>("x_offset", c.x_offset);
  detail::validateIn(r, [&] { c.validate(r.path()); });
  return c;
}

Specimen loadSpecimen(const snake_common::OptionsReader& r) {
  Specimen s;
  s.material = r.get<std::string>("material", s.material);
  s.c_l = r.get<double>("c_l", s.c_l);
  s.c_s = r.get<double>("c_s", s.c_s);
  s.density = r.get<double>("density", s.density);
  s.attenuation = r.get<double>("attenuation", s.attenuation);
  s.reference_frequency = r.get<double>("reference_frequency", s.reference_frequency);
  s.attenuation_exponent = r.get<double>("attenuation_exponent", s.attenuation_exponent);
  s.thickness = r.get<double>("thickness", s.thickness);
  detail::validateIn(r, [&] { s.validate(r.path()); });
  return s;
}

FrontSurface loadFrontSurface(const snake_common::OptionsReader& r) {
  enum class Kind { kPlanar, kPolyline, kArc };
  const Kind kind = r.getChoice<Kind>(
      "type", {{"planar", Kind::kPlanar}, {"polyline", Kind::kPolyline}, {"arc", Kind::kArc}}, Kind::kPlanar);
  FrontSurface s;
  if (kind == Kind::kPlanar) return s;
  if (kind == Kind::kPolyline) {
    s.planar = false;
    const YAML::Node pts = r.raw("points");
    if (!pts.IsSequence()) r.fail("points", "a polyline needs a list of [x, z] points", OptionsErrorKind::kWrongType);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const std::string key = "points[" + std::to_string(i) + "]";
      if (!pts[i].IsSequence() || pts[i].size() != 2) r.fail(key, "each point must be [x, z]");
      try {
        s.points.push_back({pts[i][0].as<double>(), pts[i][1].as<double>()});
      } catch (const YAML::Exception&) {
        r.fail(key, "must be two numbers [x, z]", OptionsErrorKind::kWrongType);
      }
    }
  } else {
    const double radius = r.get<double>("radius");
    const double x_min = r.get<double>("x_min", -0.03), x_max = r.get<double>("x_max", 0.03);
    const int segments = r.getInt("segments", 2, 100000, 64);
    if (!(std::isfinite(radius) && std::fabs(radius) > 1e-3)) r.fail("radius", "|radius| must exceed 1 mm");
    if (!(x_max > x_min && std::fabs(x_min) < std::fabs(radius) && std::fabs(x_max) < std::fabs(radius)))
      r.fail("x_min", "x range must be increasing and inside the arc");
    s = FrontSurface::arc(radius, x_min, x_max, segments);
  }
  detail::validateIn(r, [&] { s.validate(r.path()); });
  return s;
}

LinearArray loadProbeFile(const std::string& path) {
  const snake_common::OptionsReader root = snake_common::OptionsReader::fromFile(path, "probe");
  const LinearArray a = loadLinearArray(root);
  root.finish();
  return a;
}

}  // namespace snake_ut
