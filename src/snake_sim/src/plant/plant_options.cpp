#include <snake_sim/plant/plant_options.h>

#include "yaml_access.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

namespace snake_sim {
namespace plant {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

using Yaml = YamlAccess<PlantOptionsError>;

void require(bool ok, const std::string& key, const std::string& reason) {
  if (!ok) throw PlantOptionsError("sim_arm_plant." + key, reason);
}

PlantOptions parseNode(const YAML::Node& root) {
  if (!root || !root.IsMap()) throw PlantOptionsError("sim_arm_plant", "missing (root key of the document)");
  const std::string p = "sim_arm_plant";
  const YAML::Node n = root[p];
  if (!n) throw PlantOptionsError(p, "missing (root key of the document)");
  Yaml::requireOnly(n, p, {"seed", "rate_hz", "feed", "zero_offsets", "link_lengths", "elasticity", "backlash"});
  PlantOptions o;
  const long long seed = Yaml::get<long long>(n, p, "seed");
  if (seed < 0) throw PlantOptionsError(p + ".seed", "must be >= 0");
  o.seed = static_cast<uint64_t>(seed);
  o.rate = Yaml::getFinite(n, p, "rate_hz");

  const YAML::Node feed = Yaml::child(n, p, "feed");
  Yaml::requireOnly(feed, p + ".feed", {"metres_per_motor_rev"});
  o.feed_metres_per_motor_rev = Yaml::getFinite(feed, p + ".feed", "metres_per_motor_rev");

  const YAML::Node z = Yaml::child(n, p, "zero_offsets");
  Yaml::requireOnly(z, p + ".zero_offsets", {"enabled", "std_dev_deg"});
  o.zero_offsets.enabled = Yaml::get<bool>(z, p + ".zero_offsets", "enabled");
  o.zero_offsets.std_dev = Yaml::getFinite(z, p + ".zero_offsets", "std_dev_deg") * kDegToRad;

  const YAML::Node l = Yaml::child(n, p, "link_lengths");
  Yaml::requireOnly(l, p + ".link_lengths", {"enabled", "std_dev_m"});
  o.link_lengths.enabled = Yaml::get<bool>(l, p + ".link_lengths", "enabled");
  o.link_lengths.std_dev = Yaml::getFinite(l, p + ".link_lengths", "std_dev_m");

  const std::string ep = p + ".elasticity";
  const YAML::Node e = Yaml::child(n, p, "elasticity");
  Yaml::requireOnly(e, ep, {"enabled", "cable_axial_stiffness_n", "cable_lead_length_m", "link_mass_kg", "payload_mass_kg",
                      "payload_com_m", "gravity_m_s2", "iterations"});
  o.elasticity.enabled = Yaml::get<bool>(e, ep, "enabled");
  o.elasticity.cable_axial_stiffness = Yaml::getFinite(e, ep, "cable_axial_stiffness_n");
  o.elasticity.cable_lead_length = Yaml::getFinite(e, ep, "cable_lead_length_m");
  o.elasticity.link_mass = Yaml::getFinite(e, ep, "link_mass_kg");
  o.elasticity.payload_mass = Yaml::getFinite(e, ep, "payload_mass_kg");
  const YAML::Node com = Yaml::child(e, ep, "payload_com_m");
  if (!com.IsSequence() || com.size() != 3) throw PlantOptionsError(ep + ".payload_com_m", "must be [x, y, z]");
  for (int i = 0; i < 3; ++i) {
    try {
      o.elasticity.payload_com[i] = com[i].as<double>();
    } catch (const YAML::Exception&) {
      throw PlantOptionsError(ep + ".payload_com_m[" + std::to_string(i) + "]", "has the wrong type");
    }
  }
  o.elasticity.gravity = Yaml::getFinite(e, ep, "gravity_m_s2");
  o.elasticity.iterations = Yaml::get<int>(e, ep, "iterations");

  const YAML::Node b = Yaml::child(n, p, "backlash");
  Yaml::requireOnly(b, p + ".backlash", {"enabled", "dead_band_deg"});
  o.backlash.enabled = Yaml::get<bool>(b, p + ".backlash", "enabled");
  o.backlash.dead_band = Yaml::getFinite(b, p + ".backlash", "dead_band_deg") * kDegToRad;

  o.validate();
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
  require(std::isfinite(e.cable_axial_stiffness) && e.cable_axial_stiffness > 0.0,
          "elasticity.cable_axial_stiffness_n", "must be > 0");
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
}

PlantOptions PlantOptions::withoutErrors() const {
  PlantOptions o = *this;
  o.zero_offsets.enabled = false;
  o.link_lengths.enabled = false;
  o.elasticity.enabled = false;
  o.backlash.enabled = false;
  return o;
}

PlantOptions loadPlantOptions(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw PlantOptionsError(path, std::string("cannot read or parse: ") + e.what());
  }
  return parseNode(root);
}

PlantOptions parsePlantOptions(const std::string& yaml_text) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw PlantOptionsError("<string>", std::string("cannot parse: ") + e.what());
  }
  return parseNode(root);
}

}  // namespace plant
}  // namespace snake_sim
