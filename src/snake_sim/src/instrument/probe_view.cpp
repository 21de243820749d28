#include <snake_sim/instrument/probe_view.h>
#include <snake_ut/errors.h>

#include <algorithm>
#include <cmath>

namespace snake_sim {
namespace instrument {
namespace {

constexpr double kPlanarRadius = 1e3;  // m: flatter than this in the imaging plane is planar

/** @brief Parameter in [-half, half] of the point of c + t a nearest to the plane y = 0 (else to the probe axis). */
double nearestToPlane(const Eigen::Vector3d& c, const Eigen::Vector3d& a, double half) {
  double t = 0.0;
  if (std::abs(a.y()) > 1e-9) {
    t = -c.y() / a.y();
  } else if (std::abs(a.x()) > 1e-9) {
    t = -c.x() / a.x();
  }
  return std::clamp(t, -half, half);
}

/** @brief Where the probe z axis meets the scanning face: distance along z, inward normal; false if it misses. */
bool hitScanningFace(const snake_world::Specimen& s, const Eigen::Vector3d& o, const Eigen::Vector3d& z,
                     double* distance, Eigen::Vector3d* normal, std::string* why) {
  if (s.shape == snake_world::SpecimenShape::kPlate) {
    if (z.z() <= 1e-9) {
      *why = "probe z does not point into the plate's front face";
      return false;
    }
    *distance = -o.z() / z.z();
    const Eigen::Vector3d c = o + *distance * z;
    if (std::abs(c.x()) > 0.5 * s.length || std::abs(c.y()) > 0.5 * s.width) {
      *why = "probe axis meets the front face's plane outside the plate";
      return false;
    }
    *normal = Eigen::Vector3d::UnitZ();
    return true;
  }
  const double r = 0.5 * s.outer_diameter;
  const double a = z.y() * z.y() + z.z() * z.z();
  const double b = 2.0 * (o.y() * z.y() + o.z() * z.z());
  const double c = o.y() * o.y() + o.z() * o.z() - r * r;
  const double disc = b * b - 4.0 * a * c;
  if (a < 1e-12 || disc < 0.0) {
    *why = "probe axis misses the pipe";
    return false;
  }
  *distance = (-b - std::sqrt(disc)) / (2.0 * a);
  const Eigen::Vector3d p = o + *distance * z;
  if (std::abs(p.x()) > 0.5 * s.length) {
    *why = "probe axis meets the pipe's cylinder beyond its ends";
    return false;
  }
  *normal = -Eigen::Vector3d(0.0, p.y(), p.z()) / r;
  return true;
}

}  // namespace

ProbeView viewFromProbe(const snake_world::Specimen& specimen, const snake_world::Pose& probe_in_specimen,
                        const snake_ut::LinearArray& probe, const GeometryOptions& options) {
  ProbeView v;
  const Eigen::Vector3d o = probe_in_specimen.translation();
  const Eigen::Matrix3d r = probe_in_specimen.linear();
  const Eigen::Vector3d x_axis = r.col(0), z_axis = r.col(2);
  Eigen::Vector3d normal;
  v.on_specimen = hitScanningFace(specimen, o, z_axis, &v.gap, &normal, &v.reason);
  if (!v.on_specimen) {
    v.thickness = specimen.thickness;
    return v;
  }
  const double cos_tilt = std::clamp(z_axis.dot(normal), -1.0, 1.0);
  v.tilt = std::acos(cos_tilt);
  v.thickness = specimen.thickness / std::max(cos_tilt, 0.1);
  if (specimen.shape == snake_world::SpecimenShape::kPipe) {
    const double across = 1.0 - x_axis.x() * x_axis.x();  // share of the row running round the pipe
    const double radius = 0.5 * specimen.outer_diameter / std::max(across, 1e-9);
    v.surface_radius = radius < kPlanarRadius ? radius : 0.0;
  }
  v.pushed = std::max(0.0, -v.gap - options.compliance);
  char text[160];
  if (v.gap > options.compliance) {
    std::snprintf(text, sizeof text, "probe lifted %.1f mm off the surface (compliance %.1f mm)", v.gap * 1e3,
                  options.compliance * 1e3);
    v.reason = text;
  } else if (v.tilt > options.max_tilt) {
    std::snprintf(text, sizeof text, "probe tilted %.1f deg from the surface normal (limit %.1f deg)",
                  v.tilt * 180.0 / M_PI, options.max_tilt * 180.0 / M_PI);
    v.reason = text;
  } else {
    v.coupled = true;
  }

  // Defects in the probe frame, then in the imaging plane (depth below the surface along the probe z).
  const snake_world::Pose to_probe = probe_in_specimen.inverse();
  const Eigen::Matrix3d to_probe_r = to_probe.linear();
  const double beam = options.elevation_beam_width > 0.0 ? options.elevation_beam_width : probe.elevation;
  for (const snake_world::Defect& d : specimen.defects) {
    const Eigen::Vector3d c = to_probe * d.position;
    snake_ut::Defect out;
    Eigen::Vector3d q = c;
    double elevation = 0.0;
    switch (d.type) {
      case snake_world::DefectType::kSideDrilledHole: {
        const Eigen::Vector3d a = to_probe_r * d.axis;
        q = c + nearestToPlane(c, a, 0.5 * d.length) * a;
        elevation = std::abs(q.y());
        out.type = snake_ut::DefectType::kSideDrilledHole;
        out.diameter = d.diameter;
        break;
      }
      case snake_world::DefectType::kFlatBottomHole:
        elevation = std::max(0.0, std::abs(q.y()) - 0.5 * d.diameter);
        out.type = snake_ut::DefectType::kFlatBottomHole;
        out.diameter = d.diameter;
        break;
      case snake_world::DefectType::kNotch: {
        const Eigen::Vector3d along = to_probe_r * d.length_axis;
        q = c + nearestToPlane(c, along, 0.5 * d.length) * along;
        elevation = std::abs(q.y());
        // The 2-D notch rises towards the probe from its foot: take the deeper end as the foot.
        const Eigen::Vector3d tip = q + d.height * (to_probe_r * d.axis);
        if (tip.z() > q.z()) q = tip;
        out.type = snake_ut::DefectType::kNotch;
        out.height = d.height * std::abs((to_probe_r * d.axis).z());
        break;
      }
    }
    const double ratio = 2.0 * elevation / beam;
    out.amplitude = std::pow(0.25, ratio * ratio);
    out.position = {q.x(), q.z() - v.gap};
    const bool inside = out.position.z > 0.0 && out.position.z <= v.thickness * (1.0 + 1e-6) + 1e-9;
    if (out.amplitude < options.min_elevation_factor || !inside) continue;
    v.defects.push_back(out);
    v.defect_ids.push_back(d.id);
  }
  return v;
}

FrameSynthesizer::FrameSynthesizer(const snake_world::Specimen& specimen, const snake_ut::AcousticSetup& setup,
                                   const snake_ut::ForwardModelOptions& model, const GeometryOptions& geometry)
    : specimen_(specimen), setup_(setup), model_(model), geometry_(geometry) {
  setup_.validate();
  model_.validate();
  geometry_.validate();
  const snake_world::Material& m = specimen_.material;
  setup_.specimen.material = m.name;
  setup_.specimen.c_l = m.c_l;
  setup_.specimen.c_s = m.c_s;
  setup_.specimen.density = m.density;
  setup_.specimen.attenuation = m.attenuation;
  setup_.specimen.reference_frequency = m.reference_frequency;
  setup_.specimen.attenuation_exponent = m.attenuation_exponent;
  setup_.specimen.thickness = specimen_.thickness;
  setup_.specimen.validate();
}

snake_ut::FmcData FrameSynthesizer::synthesize(const snake_world::Pose& probe_in_specimen,
                                               const snake_ut::AcquisitionConfig& config, std::uint32_t frame,
                                               ProbeView* view_out) const {
  if (config.elements > setup_.probe.elements) {
    throw snake_ut::DataError("acquisition.elements: " + std::to_string(config.elements) + " above the probe's " +
                              std::to_string(setup_.probe.elements) + " elements");
  }
  const ProbeView view = viewFromProbe(specimen_, probe_in_specimen, setup_.probe, geometry_);
  snake_ut::AcousticSetup setup = setup_;
  setup.probe.elements = config.elements;  // the active aperture: the first `elements` elements, centred
  setup.specimen.thickness = view.thickness;
  if (view.surface_radius > 0.0) {
    const double half = setup.probe.aperture() + 0.02;
    setup.surface = snake_ut::FrontSurface::arc(view.surface_radius, -half, half, 128);
  } else {
    setup.surface = snake_ut::FrontSurface();
  }
  snake_ut::ForwardModelOptions model = model_;
  model.sampling_rate = config.sampling_rate;
  model.samples = static_cast<int>(config.samples);
  model.start_time = config.start_time;
  model.gain_db = config.gain_db;
  model.bits = config.bits;
  model.coupling_loss = !view.coupled;
  const snake_ut::FmcSimulator simulator(setup, model);
  if (view_out) *view_out = view;
  return simulator.simulate(view.defects, frame);
}

}  // namespace instrument
}  // namespace snake_sim
