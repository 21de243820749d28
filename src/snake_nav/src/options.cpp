#include "snake_nav/options.h"

#include <cmath>

#include "snake_common/options.h"

namespace snake_nav {

namespace {

constexpr double kDeg = M_PI / 180.0;
using snake_common::finiteIn;
using snake_common::require;

Frames readFrames(const snake_common::OptionsReader& r) {
  const snake_common::OptionsReader f = r.map("frames");
  Frames out;
  out.map = f.getNonEmpty("map");
  out.odom = f.getNonEmpty("odom");
  out.base = f.getNonEmpty("base");
  return out;
}

void checkFrames(const Frames& f) {
  require(!f.map.empty() && !f.odom.empty() && !f.base.empty(), "frames", "frame names must not be empty");
  require(f.map != f.odom && f.odom != f.base && f.map != f.base, "frames", "the three frames must differ");
}

}  // namespace

void MappingOptions::validate() const {
  checkFrames(frames);
  require(finiteIn(resolution, 0.005, 0.5), "mapping.resolution_m", "must be in [0.005, 0.5]");
  require(finiteIn(max_range, 1.0, 100.0), "mapping.max_range_m", "must be in [1, 100]");
  require(finiteIn(insertion_distance, 0.0, 5.0), "mapping.insertion.distance_m", "must be in [0, 5]");
  require(finiteIn(insertion_angle, 0.0, M_PI), "mapping.insertion.angle_deg", "must be in [0, 180]");
  require(finiteIn(match_distance, 0.0, 5.0), "mapping.match.distance_m", "must be in [0, 5]");
  require(finiteIn(match_angle, 0.0, M_PI), "mapping.match.angle_deg", "must be in [0, 180]");
  require(finiteIn(min_icp_goodness, 0.0, 1.0), "mapping.icp.min_goodness", "must be in [0, 1]");
  require(icp_max_iterations >= 1 && icp_max_iterations <= 1000, "mapping.icp.max_iterations", "must be in [1, 1000]");
  require(finiteIn(icp_threshold_distance, 0.01, 5.0), "mapping.icp.threshold_distance_m", "must be in [0.01, 5]");
  require(finiteIn(icp_threshold_angle, 0.0, M_PI / 2), "mapping.icp.threshold_angle_deg", "must be in [0, 90]");
  require(finiteIn(publish_period, 0.1, 60.0), "mapping.publish_period_s", "must be in [0.1, 60]");
}

void LocalizationOptions::validate() const {
  checkFrames(frames);
  require(min_particles >= 10 && min_particles <= max_particles, "localization.particles.min",
          "must be in [10, particles.max]");
  require(max_particles <= 100000, "localization.particles.max", "must be at most 100000");
  require(finiteIn(kld_bin_xy, 0.001, 1.0), "localization.particles.kld_bin_xy_m", "must be in [0.001, 1]");
  require(finiteIn(kld_bin_yaw, 0.1 * kDeg, 45 * kDeg), "localization.particles.kld_bin_yaw_deg",
          "must be in [0.1, 45]");
  require(std::isfinite(initial_x) && std::isfinite(initial_y) && std::isfinite(initial_yaw),
          "localization.initial_pose", "must be finite");
  require(finiteIn(initial_std_xy, 0.0, 10.0), "localization.initial_pose.std_xy_m", "must be in [0, 10]");
  require(finiteIn(initial_std_yaw, 0.0, M_PI), "localization.initial_pose.std_yaw_deg", "must be in [0, 180]");
  for (double a : {motion_a1, motion_a2, motion_a3, motion_a4}) {
    require(finiteIn(a, 0.0, 1.0), "localization.motion", "a1..a4 must be in [0, 1]");
  }
  require(finiteIn(motion_min_std_xy, 0.0, 1.0), "localization.motion.min_std_xy_m", "must be in [0, 1]");
  require(finiteIn(motion_min_std_yaw, 0.0, 0.5), "localization.motion.min_std_yaw_deg", "must be in [0, 28.6]");
  require(finiteIn(update_distance, 0.0, 5.0), "localization.update.min_distance_m", "must be in [0, 5]");
  require(finiteIn(update_angle, 0.0, M_PI), "localization.update.min_angle_deg", "must be in [0, 180]");
  require(initial_updates >= 0 && initial_updates <= 1000, "localization.update.initial", "must be in [0, 1000]");
  require(finiteIn(likelihood_std_hit, 0.001, 1.0), "localization.likelihood.std_hit_m", "must be in [0.001, 1]");
  require(finiteIn(likelihood_max_distance, 0.01, 5.0), "localization.likelihood.max_corrs_distance_m",
          "must be in [0.01, 5]");
  require(likelihood_decimation >= 1 && likelihood_decimation <= 100, "localization.likelihood.decimation",
          "must be in [1, 100]");
  require(finiteIn(max_range, 0.5, 100.0), "localization.likelihood.max_range_m", "must be in [0.5, 100]");
  require(finiteIn(fitness_distance, 0.001, 1.0), "localization.quality.fit_distance_m", "must be in [0.001, 1]");
  require(finiteIn(warn_std_xy, 0.0, 10.0), "localization.quality.warn_std_xy_m", "must be in [0, 10]");
  require(finiteIn(warn_std_yaw, 0.0, M_PI), "localization.quality.warn_std_yaw_deg", "must be in [0, 180]");
  require(finiteIn(warn_fitness, 0.0, 1.0), "localization.quality.warn_fitness", "must be in [0, 1]");
  require(finiteIn(transform_tolerance, 0.0, 5.0), "localization.transform_tolerance_s", "must be in [0, 5]");
}

MappingOptions loadMappingOptions(const std::string& path) {
  const snake_common::OptionsReader file = snake_common::OptionsReader::fromFile(path);
  const snake_common::OptionsReader r = file.map("mapping");
  MappingOptions o;
  o.frames = readFrames(r);
  o.resolution = r.getInRange("resolution_m", 0.005, 0.5);
  o.max_range = r.getInRange("max_range_m", 1.0, 100.0);
  const snake_common::OptionsReader ins = r.map("insertion");
  o.insertion_distance = ins.getInRange("distance_m", 0.0, 5.0);
  o.insertion_angle = ins.getInRange("angle_deg", 0.0, 180.0) * kDeg;
  const snake_common::OptionsReader match = r.map("match");
  o.match_distance = match.getInRange("distance_m", 0.0, 5.0);
  o.match_angle = match.getInRange("angle_deg", 0.0, 180.0) * kDeg;
  const snake_common::OptionsReader icp = r.map("icp");
  o.min_icp_goodness = icp.getInRange("min_goodness", 0.0, 1.0);
  o.icp_max_iterations = icp.getInt("max_iterations", 1, 1000);
  o.icp_threshold_distance = icp.getInRange("threshold_distance_m", 0.01, 5.0);
  o.icp_threshold_angle = icp.getInRange("threshold_angle_deg", 0.0, 90.0) * kDeg;
  o.publish_period = r.getInRange("publish_period_s", 0.1, 60.0);
  file.finish();
  snake_common::validateIn(r, [&] { o.validate(); });
  return o;
}

LocalizationOptions loadLocalizationOptions(const std::string& path) {
  const snake_common::OptionsReader file = snake_common::OptionsReader::fromFile(path);
  const snake_common::OptionsReader r = file.map("localization");
  LocalizationOptions o;
  o.frames = readFrames(r);
  const snake_common::OptionsReader p = r.map("particles");
  o.min_particles = p.getInt("min", 10, 100000);
  o.max_particles = p.getInt("max", 10, 100000);
  o.kld_bin_xy = p.getInRange("kld_bin_xy_m", 0.001, 1.0);
  o.kld_bin_yaw = p.getInRange("kld_bin_yaw_deg", 0.1, 45.0) * kDeg;
  const snake_common::OptionsReader init = r.map("initial_pose");
  o.initial_x = init.getFinite("x_m");
  o.initial_y = init.getFinite("y_m");
  o.initial_yaw = init.getInRange("yaw_deg", -180.0, 180.0) * kDeg;
  o.initial_std_xy = init.getInRange("std_xy_m", 0.0, 10.0);
  o.initial_std_yaw = init.getInRange("std_yaw_deg", 0.0, 180.0) * kDeg;
  const snake_common::OptionsReader m = r.map("motion");
  o.motion_a1 = m.getInRange("a1", 0.0, 1.0);
  o.motion_a2 = m.getInRange("a2", 0.0, 1.0);
  o.motion_a3 = m.getInRange("a3", 0.0, 1.0);
  o.motion_a4 = m.getInRange("a4", 0.0, 1.0);
  o.motion_min_std_xy = m.getInRange("min_std_xy_m", 0.0, 1.0);
  o.motion_min_std_yaw = m.getInRange("min_std_yaw_deg", 0.0, 28.6) * kDeg;
  const snake_common::OptionsReader u = r.map("update");
  o.update_distance = u.getInRange("min_distance_m", 0.0, 5.0);
  o.update_angle = u.getInRange("min_angle_deg", 0.0, 180.0) * kDeg;
  o.initial_updates = u.getInt("initial", 0, 1000);
  const snake_common::OptionsReader l = r.map("likelihood");
  o.likelihood_std_hit = l.getInRange("std_hit_m", 0.001, 1.0);
  o.likelihood_max_distance = l.getInRange("max_corrs_distance_m", 0.01, 5.0);
  o.likelihood_decimation = l.getInt("decimation", 1, 100);
  o.max_range = l.getInRange("max_range_m", 0.5, 100.0);
  const snake_common::OptionsReader q = r.map("quality");
  o.fitness_distance = q.getInRange("fit_distance_m", 0.001, 1.0);
  o.warn_std_xy = q.getInRange("warn_std_xy_m", 0.0, 10.0);
  o.warn_std_yaw = q.getInRange("warn_std_yaw_deg", 0.0, 180.0) * kDeg;
  o.warn_fitness = q.getInRange("warn_fitness", 0.0, 1.0);
  o.transform_tolerance = r.getInRange("transform_tolerance_s", 0.0, 5.0);
  file.finish();
  snake_common::validateIn(r, [&] { o.validate(); });
  return o;
}

}  // namespace snake_nav
