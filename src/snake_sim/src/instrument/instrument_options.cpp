#include <snake_sim/instrument/instrument_options.h>
#include <snake_ut/errors.h>

#include "../plant/yaml_access.h"

#include <yaml-cpp/yaml.h>

#include <cmath>

namespace snake_sim {
namespace instrument {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

using snake_ut::ConfigError;
using Yaml = plant::YamlAccess<ConfigError>;

void require(bool ok, const std::string& key, const std::string& reason) {
  if (!ok) throw ConfigError(key, reason);
}

void requirePositive(double v, const std::string& key) { require(std::isfinite(v) && v > 0.0, key, "must be > 0"); }

void requireName(const std::string& s, const std::string& key) {
  require(!s.empty() && s.size() <= snake_ut::kMaxNameLength, key,
          "must have 1.." + std::to_string(snake_ut::kMaxNameLength) + " characters");
}

}  // namespace

void ServerOptions::validate(const std::string& p) const {
  require(!bind_address.empty(), p + ".bind_address", "empty");
  require(port >= 0 && port <= 65535, p + ".port", "must be in [0, 65535]");
  requireName(info.model, p + ".identity.model");
  requireName(info.serial, p + ".identity.serial");
  requireName(info.firmware, p + ".identity.firmware");
  require(info.protocol_version == snake_ut::kInstrumentProtocolVersion, p + ".protocol_version",
          "must be " + std::to_string(snake_ut::kInstrumentProtocolVersion));
  require(info.max_elements >= 1 && info.max_elements <= snake_ut::kMaxElements, p + ".limits.max_elements",
          "must be in [1, " + std::to_string(snake_ut::kMaxElements) + "]");
  require(info.max_samples >= 1 && info.max_samples <= snake_ut::kMaxSamplesPerAscan, p + ".limits.max_samples",
          "must be in [1, " + std::to_string(snake_ut::kMaxSamplesPerAscan) + "]");
  requirePositive(info.max_sampling_rate, p + ".limits.max_sampling_rate_hz");
  requirePositive(info.max_prf, p + ".limits.max_prf_hz");
  requirePositive(link_rate, p + ".link_rate_bit_s");
  requirePositive(message_timeout, p + ".message_timeout_s");
  requirePositive(send_timeout, p + ".send_timeout_s");
  require(std::isfinite(temperature), p + ".temperature_c", "must be finite");
  require(std::isfinite(refused_linger) && refused_linger >= 0.0 && refused_linger <= 5.0, p + ".refused_linger_s",
          "must be in [0, 5]");
  require(std::isfinite(idle_timeout) && idle_timeout > 0.0 && idle_timeout <= 86400.0, p + ".idle_timeout_s",
          "must be in (0, 86400]");
  require(std::isfinite(takeover_idle) && takeover_idle >= 0.0 && takeover_idle <= idle_timeout, p + ".takeover_idle_s",
          "must be in [0, idle_timeout_s]");
}

void GeometryOptions::validate(const std::string& p) const {
  require(std::isfinite(compliance) && compliance >= 0.0 && compliance <= 0.05, p + ".compliance_m",
          "must be in [0, 0.05]");
  require(std::isfinite(max_tilt) && max_tilt > 0.0 && max_tilt < 90.0 * kDegToRad, p + ".max_tilt_deg",
          "must be in (0, 90)");
  require(std::isfinite(elevation_beam_width) && elevation_beam_width >= 0.0, p + ".elevation_beam_width_m",
          "must be >= 0 (0: the probe's elevation)");
  require(std::isfinite(min_elevation_factor) && min_elevation_factor >= 0.0 && min_elevation_factor < 1.0,
          p + ".min_elevation_factor", "must be in [0, 1)");
}

void FaultOptions::validate(const std::string& p) const {
  require(corrupt_frames >= 0, p + ".corrupt_frames", "must be >= 0");
}

SimInstrumentConfig loadSimInstrumentConfig(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, std::string("cannot read or parse: ") + e.what());
  }
  const std::string p = "sim_instrument";
  if (!root.IsMap() || !root[p]) throw ConfigError(p, "missing (root key of " + path + ")");
  const YAML::Node n = root[p];
  Yaml::requireOnly(n, p,
                    {"bind_address", "port", "identity", "limits", "link_rate_bit_s", "emulate_timing",
                     "message_timeout_s", "send_timeout_s", "temperature_c", "refused_linger_s", "idle_timeout_s",
                     "takeover_idle_s", "geometry", "faults"});
  SimInstrumentConfig c;
  ServerOptions& s = c.server;
  s.bind_address = Yaml::get<std::string>(n, p, "bind_address");
  s.port = Yaml::get<int>(n, p, "port");
  const std::string ip = p + ".identity";
  const YAML::Node id = Yaml::child(n, p, "identity");
  Yaml::requireOnly(id, ip, {"model", "serial", "firmware"});
  s.info.model = Yaml::get<std::string>(id, ip, "model");
  s.info.serial = Yaml::get<std::string>(id, ip, "serial");
  s.info.firmware = Yaml::get<std::string>(id, ip, "firmware");
  const std::string lp = p + ".limits";
  const YAML::Node lim = Yaml::child(n, p, "limits");
  Yaml::requireOnly(lim, lp, {"max_elements", "max_samples", "max_sampling_rate_hz", "max_prf_hz"});
  const int max_elements = Yaml::get<int>(lim, lp, "max_elements");
  require(max_elements >= 1 && max_elements <= snake_ut::kMaxElements, lp + ".max_elements",
          "must be in [1, " + std::to_string(snake_ut::kMaxElements) + "]");
  s.info.max_elements = static_cast<std::uint16_t>(max_elements);
  const long long max_samples = Yaml::get<long long>(lim, lp, "max_samples");
  require(max_samples >= 1 && max_samples <= snake_ut::kMaxSamplesPerAscan, lp + ".max_samples",
          "must be in [1, " + std::to_string(snake_ut::kMaxSamplesPerAscan) + "]");
  s.info.max_samples = static_cast<std::uint32_t>(max_samples);
  s.info.max_sampling_rate = Yaml::getFinite(lim, lp, "max_sampling_rate_hz");
  s.info.max_prf = Yaml::getFinite(lim, lp, "max_prf_hz");
  s.link_rate = Yaml::getFinite(n, p, "link_rate_bit_s");
  s.emulate_timing = Yaml::get<bool>(n, p, "emulate_timing");
  s.message_timeout = Yaml::getFinite(n, p, "message_timeout_s");
  s.send_timeout = Yaml::getFinite(n, p, "send_timeout_s");
  s.temperature = Yaml::getFinite(n, p, "temperature_c");
  s.refused_linger = Yaml::getFinite(n, p, "refused_linger_s");
  s.idle_timeout = Yaml::getFinite(n, p, "idle_timeout_s");
  s.takeover_idle = Yaml::getFinite(n, p, "takeover_idle_s");
  s.validate(p);

  const std::string gp = p + ".geometry";
  const YAML::Node g = Yaml::child(n, p, "geometry");
  Yaml::requireOnly(g, gp, {"compliance_m", "max_tilt_deg", "elevation_beam_width_m", "min_elevation_factor"});
  c.geometry.compliance = Yaml::getFinite(g, gp, "compliance_m");
  c.geometry.max_tilt = Yaml::getFinite(g, gp, "max_tilt_deg") * kDegToRad;
  c.geometry.elevation_beam_width = Yaml::getFinite(g, gp, "elevation_beam_width_m");
  c.geometry.min_elevation_factor = Yaml::getFinite(g, gp, "min_elevation_factor");
  c.geometry.validate(gp);

  const std::string fp = p + ".faults";
  const YAML::Node f = Yaml::child(n, p, "faults");
  Yaml::requireOnly(f, fp, {"stop_answering", "corrupt_frames"});
  c.faults.stop_answering = Yaml::get<bool>(f, fp, "stop_answering");
  c.faults.corrupt_frames = Yaml::get<int>(f, fp, "corrupt_frames");
  c.faults.validate(fp);
  return c;
}

}  // namespace instrument
}  // namespace snake_sim
