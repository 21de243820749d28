#include "snake_world/lidar.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <random>

#include <snake_common/options.h>
#include <snake_kinematics/arm_model.h>

#include "seed_mix.h"

namespace snake_world {

namespace {

using snake_common::OptionsReader;

constexpr double kDegToRad = M_PI / 180.0;

void require(bool ok, const std::string& key, const std::string& reason) {
  snake_common::require(ok, "sim_lidar." + key, reason);
}

}  // namespace

int LidarOptions::beamCount() const {
  if (!(angle_increment > 0.0) || !std::isfinite(angle_max - angle_min)) return 0;
  return static_cast<int>(std::lround((angle_max - angle_min) / angle_increment)) + 1;
}

void LidarOptions::validate() const {
  using snake_common::finiteIn;
  require(finiteIn(rate, 1.0, 50.0), "rate_hz", "must be in [1, 50]");
  require(!frame.empty(), "frame", "must not be empty");
  require(mount.matrix().allFinite(), "mount", "must be finite");
  require(finiteIn(angle_min, -M_PI, M_PI) && angle_min < M_PI, "scan.angle_min_deg", "must be in [-180, 180)");
  require(finiteIn(angle_increment, 1e-6, 10.0 * kDegToRad), "scan.angle_increment_deg", "must be in (0, 10]");
  require(finiteIn(angle_max, angle_min + angle_increment, angle_min + 2.0 * M_PI + 1e-9), "scan.angle_max_deg",
          "must be in [angle_min + angle_increment, angle_min + 360]");
  const double steps = (angle_max - angle_min) / angle_increment;
  require(std::abs(steps - std::round(steps)) < 1e-6, "scan.angle_max_deg",
          "angle_max - angle_min must be a whole number of angle_increment");
  require(finiteIn(range_max, 0.0, 100.0) && range_max > 0.0, "scan.range_max_m", "must be in (0, 100]");
  require(finiteIn(range_min, 0.0, range_max) && range_min < range_max, "scan.range_min_m",
          "must be in [0, range_max)");
  require(finiteIn(range_std, 0.0, 0.5), "noise.range_std_m", "must be in [0, 0.5]");
  require(finiteIn(range_std_fraction, 0.0, 0.2), "noise.range_std_fraction", "must be in [0, 0.2]");
  require(finiteIn(dropout_probability, 0.0, 1.0) && dropout_probability < 1.0, "noise.dropout_probability",
          "must be in [0, 1)");
  require(finiteIn(max_incidence, 0.0, 0.5 * M_PI) && max_incidence > 0.0, "max_incidence_deg", "must be in (0, 90]");
}

LidarOptions loadLidarOptions(const std::string& path) {
  const OptionsReader root = OptionsReader::fromFile(path);
  const OptionsReader n = root.map("sim_lidar");
  LidarOptions o;
  const long long seed = n.get<long long>("seed");
  if (seed < 0) n.fail("seed", "must be >= 0");
  o.seed = static_cast<std::uint64_t>(seed);
  o.rate = n.getFinite("rate_hz");
  o.frame = n.getNonEmpty("frame");
  o.mount = snake_kinematics::readOrigin(n, "mount", true);
  const OptionsReader s = n.map("scan");
  o.angle_min = s.getFinite("angle_min_deg") * kDegToRad;
  o.angle_max = s.getFinite("angle_max_deg") * kDegToRad;
  o.angle_increment = s.getFinite("angle_increment_deg") * kDegToRad;
  o.range_min = s.getFinite("range_min_m");
  o.range_max = s.getFinite("range_max_m");
  const OptionsReader z = n.map("noise");
  o.noise = z.get<bool>("enabled");
  o.range_std = z.getFinite("range_std_m");
  o.range_std_fraction = z.getFinite("range_std_fraction");
  o.dropout_probability = z.getFinite("dropout_probability");
  o.max_incidence = n.getFinite("max_incidence_deg") * kDegToRad;
  root.finish();
  snake_common::validateIn(root, [&] { o.validate(); });
  return o;
}

double lidarRangeSigma(const LidarOptions& o, double range) {
  if (!o.noise) return 0.0;
  return std::hypot(o.range_std, o.range_std_fraction * range);
}

RayCastLidar::RayCastLidar(const Scene& scene, const LidarOptions& options)
    : options_(options), beams_((options.validate(), options.beamCount())), world_(scene) {}

void RayCastLidar::scan(const Pose& world_T_base, LidarScan* out) {
  const auto start = std::chrono::steady_clock::now();
  const Pose world_T_laser = world_T_base * options_.mount;
  const Eigen::Vector3d origin = world_T_laser.translation();
  const Eigen::Matrix3d rotation = world_T_laser.linear();
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const double cos_max_incidence = std::cos(options_.max_incidence);
  const std::size_t n = static_cast<std::size_t>(beams_);
  out->ranges.assign(n, inf);
  out->status.assign(n, BeamStatus::kNoReturn);
  out->truth.assign(n, inf);
  out->returns = out->no_returns = out->too_close = out->dropouts = out->grazing = 0;
  // One stream per (seed, revolution): revolution n always draws the same numbers.
  std::mt19937_64 rng(mixSeed(options_.seed ^ mixSeed(revolution_++)));
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  for (std::size_t i = 0; i < n; ++i) {
    const double angle = options_.angle_min + static_cast<double>(i) * options_.angle_increment;
    const Eigen::Vector3d direction = rotation * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0);
    const RayHit hit = world_.cast(origin, direction, options_.range_max);
    // Draw the same numbers for every beam whatever it hits, so one beam's fate does not shift the others' noise.
    const double u = uniform(rng);
    const double g = gauss(rng);
    if (!hit.hit) {
      ++out->no_returns;
      continue;
    }
    out->truth[i] = static_cast<float>(hit.distance);
    if (hit.distance < options_.range_min) {
      out->ranges[i] = -inf;
      out->status[i] = BeamStatus::kTooClose;
      ++out->too_close;
      continue;
    }
    if (std::abs(hit.normal.dot(direction)) < cos_max_incidence) {
      out->ranges[i] = nan;
      out->status[i] = BeamStatus::kGrazing;
      ++out->grazing;
      continue;
    }
    if (options_.noise && u < options_.dropout_probability) {
      out->ranges[i] = nan;
      out->status[i] = BeamStatus::kDropout;
      ++out->dropouts;
      continue;
    }
    // The time-of-flight error moves the return along its beam; a noisy range past a limit reads as that limit's
    // REP-117 value.
    const double range = hit.distance + rangeSigma(hit.distance) * g;
    if (range > options_.range_max) {
      ++out->no_returns;
      continue;
    }
    if (range < options_.range_min) {
      out->ranges[i] = -inf;
      out->status[i] = BeamStatus::kTooClose;
      ++out->too_close;
      continue;
    }
    out->ranges[i] = static_cast<float>(range);
    out->status[i] = BeamStatus::kReturn;
    ++out->returns;
  }
  out->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace snake_world
