#include <snake_sim/plant/plant_options.h>

#include <snake_common/options.h>

#include <cmath>

namespace snake_sim {
namespace plant {
namespace {

using snake_common::OptionsReader;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

void require(bool ok, const std::string& key, const std::string& reason) {
  snake_common::require(ok, "sim_arm_plant." + key, reason);
}

PlantOptions readDocument(const OptionsReader& root) {
  const OptionsReader n = root.map("sim_arm_plant");
  PlantOptions o;
  const long long seed = n.get<long long>("seed");
  if (seed < 0) n.fail("seed", "must be >= 0");
  o.seed = static_cast<uint64_t>(seed);
  o.rate = n.getFinite("rate_hz");

  o.feed_metres_per_motor_rev = n.map("feed").getFinite("metres_per_motor_rev");

  const OptionsReader z = n.map("zero_offsets");
  o.zero_offsets.enabled = z.get<bool>("enabled");
  o.zero_offsets.std_dev = z.getFinite("std_dev_deg") * kDegToRad;

  const OptionsReader l = n.map("link_lengths");
  o.link_lengths.enabled = l.get<bool>("enabled");
  o.link_lengths.std_dev = l.getFinite("std_dev_m");

  const OptionsReader e = n.map("elasticity");
  o.elasticity.enabled = e.get<bool>("enabled");
  o.elasticity.cable_axial_stiffness = e.getFinite("cable_axial_stiffness_n");
  o.elasticity.cable_lead_length = e.getFinite("cable_lead_length_m");
  o.elasticity.link_mass = e.getFinite("link_mass_kg");
  o.elasticity.payload_mass = e.getFinite("payload_mass_kg");
  const std::vector<double> com = e.getFiniteList("payload_com_m", 3);
  for (int i = 0; i < 3; ++i) o.elasticity.payload_com[i] = com[i];
  o.elasticity.gravity = e.getFinite("gravity_m_s2");
  o.elasticity.iterations = e.get<int>("iterations");

  const OptionsReader b = n.map("backlash");
  o.backlash.enabled = b.get<bool>("enabled");
  o.backlash.dead_band = b.getFinite("dead_band_deg") * kDegToRad;

  const OptionsReader lm = n.map("limit_monitor");
  o.limit_monitor.joint_tolerance = lm.getFinite("joint_tolerance_deg") * kDegToRad;
  o.limit_monitor.feed_tolerance = lm.getFinite("feed_tolerance_m");

  root.finish();
  snake_common::validateIn(root, [&] { o.validate(); });
  return o;
}

}  // namespace

void PlantOptions::validate() const {
  require(std::isfinite(rate) && rate > 0.0 && rate <= 1000.0, "rate_hz", "must be in (0, 1000]");
  require(std::isfinite(feed_metres_per_motor_rev) && feed_metres_per_motor_rev > 0.0, "feed.metres_per_motor_rev",
          "must be > 0");
  // Bounds: a real arm's errors, not arbitrary numbers (a 5 deg zero error would be a broken homing).
  require(std::isfinite(zero_offsets.std_dev) && zero_offsets.std_dev >= 0.0 && zero_offsets.std_dev <= 5.0 * kDegToRad,
          "zero_offsets.std_dev_deg", "must be in [0, 5]");
  require(std::isfinite(link_lengths.std_dev) && link_lengths.std_dev >= 0.0 && link_lengths.std_dev <= 0.005,
          "link_lengths.std_dev_m", "must be in [0, 0.005]");
  const ElasticityOptions& e = elasticity;
  require(std::isfinite(e.cable_axial_stiffness) && e.cable_axial_stiffness > 0.0, "elasticity.cable_axial_stiffness_n",
          "must be > 0");
  require(std::isfinite(e.cable_lead_length) && e.cable_lead_length >= 0.0 && e.cable_lead_length <= 10.0,
          "elasticity.cable_lead_length_m", "must be in [0, 10]");
  require(std::isfinite(e.link_mass) && e.link_mass >= 0.0 && e.link_mass <= 10.0, "elasticity.link_mass_kg",
          "must be in [0, 10]");
  require(std::isfinite(e.payload_mass) && e.payload_mass >= 0.0 && e.payload_mass <= 20.0,
          "elasticity.payload_mass_kg", "must be in [0, 20]");
  for (double c : e.payload_com)
    require(std::isfinite(c) && std::fabs(c) <= 1.0, "elasticity.payload_com_m", "entries must be in [-1, 1]");
  require(std::isfinite(e.gravity) && e.gravity >= 0.0 && e.gravity <= 20.0, "elasticity.gravity_m_s2",
          "must be in [0, 20]");
  require(e.iterations >= 1 && e.iterations <= 20, "elasticity.iterations", "must be in [1, 20]");
  require(std::isfinite(backlash.dead_band) && backlash.dead_band >= 0.0 && backlash.dead_band <= 5.0 * kDegToRad,
          "backlash.dead_band_deg", "must be in [0, 5]");
  require(std::isfinite(limit_monitor.joint_tolerance) && limit_monitor.joint_tolerance >= 0.0 &&
              limit_monitor.joint_tolerance <= 5.0 * kDegToRad,
          "limit_monitor.joint_tolerance_deg", "must be in [0, 5]");
  require(std::isfinite(limit_monitor.feed_tolerance) && limit_monitor.feed_tolerance >= 0.0 &&
              limit_monitor.feed_tolerance <= 0.05,
          "limit_monitor.feed_tolerance_m", "must be in [0, 0.05]");
}

PlantOptions PlantOptions::withoutErrors() const {
  PlantOptions o = *this;
  o.zero_offsets.enabled = false;
  o.link_lengths.enabled = false;
  o.elasticity.enabled = false;
  o.backlash.enabled = false;
  return o;
}

PlantOptions loadPlantOptions(const std::string& path) { return readDocument(OptionsReader::fromFile(path)); }

PlantOptions parsePlantOptions(const std::string& yaml_text, const std::string& source) {
  return readDocument(OptionsReader::fromString(yaml_text, source));
}

}  // namespace plant
}  // namespace snake_sim
