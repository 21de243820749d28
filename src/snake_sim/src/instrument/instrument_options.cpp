#include <snake_sim/instrument/instrument_options.h>

#include <snake_common/options.h>

#include <cmath>

namespace snake_sim {
namespace instrument {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

using snake_common::OptionsReader;
using snake_common::require;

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
  const OptionsReader root = OptionsReader::fromFile(path);
  const OptionsReader n = root.map("sim_instrument");
  SimInstrumentConfig c;
  ServerOptions& s = c.server;
  s.bind_address = n.get<std::string>("bind_address");
  s.port = n.get<int>("port");
  const OptionsReader id = n.map("identity");
  s.info.model = id.get<std::string>("model");
  s.info.serial = id.get<std::string>("serial");
  s.info.firmware = id.get<std::string>("firmware");
  const OptionsReader lim = n.map("limits");
  s.info.max_elements = static_cast<std::uint16_t>(lim.getInt("max_elements", 1, snake_ut::kMaxElements));
  const long long max_samples = lim.get<long long>("max_samples");
  if (max_samples < 1 || max_samples > snake_ut::kMaxSamplesPerAscan)
    lim.fail("max_samples", "must be in [1, " + std::to_string(snake_ut::kMaxSamplesPerAscan) + "]");
  s.info.max_samples = static_cast<std::uint32_t>(max_samples);
  s.info.max_sampling_rate = lim.getFinite("max_sampling_rate_hz");
  s.info.max_prf = lim.getFinite("max_prf_hz");
  s.link_rate = n.getFinite("link_rate_bit_s");
  s.emulate_timing = n.get<bool>("emulate_timing");
  s.message_timeout = n.getFinite("message_timeout_s");
  s.send_timeout = n.getFinite("send_timeout_s");
  s.temperature = n.getFinite("temperature_c");
  s.refused_linger = n.getFinite("refused_linger_s");
  s.idle_timeout = n.getFinite("idle_timeout_s");
  s.takeover_idle = n.getFinite("takeover_idle_s");

  const OptionsReader g = n.map("geometry");
  c.geometry.compliance = g.getFinite("compliance_m");
  c.geometry.max_tilt = g.getFinite("max_tilt_deg") * kDegToRad;
  c.geometry.elevation_beam_width = g.getFinite("elevation_beam_width_m");
  c.geometry.min_elevation_factor = g.getFinite("min_elevation_factor");

  const OptionsReader f = n.map("faults");
  c.faults.stop_answering = f.get<bool>("stop_answering");
  c.faults.corrupt_frames = f.get<int>("corrupt_frames");
  root.finish();
  try {
    s.validate(n.path());
    c.geometry.validate(g.path());
    c.faults.validate(f.path());
  } catch (const snake_common::OptionsError& e) {
    throw e.withFile(path);
  }
  return c;
}

}  // namespace instrument
}  // namespace snake_sim
