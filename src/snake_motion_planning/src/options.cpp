/**
 * @file options.cpp
 * @brief config/motion_planning.yaml reader (see options.h).
 */
#include "snake_motion_planning/options.h"

#include <cmath>
#include <stdexcept>

#include "snake_common/options.h"

namespace snake_motion_planning {

namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

MotionPlanningOptions readMotionPlanningOptions(const snake_common::OptionsReader& root) {
  MotionPlanningOptions o;
  const snake_common::OptionsReader w = root.map("world_model");
  o.world.resolution = w.getInRange("resolution_m", 0.001, 0.5);
  o.world.max_range = w.getInRange("max_range_m", 0.0, 20.0);
  o.world.hit_probability = w.getInRange("hit_probability", 0.5001, 0.9999);
  o.world.miss_probability = w.getInRange("miss_probability", 0.0001, 0.4999);
  o.world.occupancy_threshold = w.getInRange("occupancy_threshold", 0.0001, 0.9999);
  o.world.clamping_min = w.getInRange("clamping_min", 0.0001, 0.9999);
  o.world.clamping_max = w.getInRange("clamping_max", 0.0001, 0.9999);
  o.world.self_filter_margin = w.getInRange("self_filter_margin_m", 0.0, 0.2);

  const snake_common::OptionsReader c = root.map("collision");
  o.collision.margin = c.getInRange("margin_m", 0.0, 0.1);
  o.collision.tool_length = c.getInRange("tool_length_m", 0.0, 0.5);

  const snake_common::OptionsReader p = root.map("insertion");
  o.insertion.planner = p.getChoice<PlannerType>("planner", {{"rrt_connect", PlannerType::kRrtConnect},
                                                             {"rrt_star", PlannerType::kRrtStar},
                                                             {"bit_star", PlannerType::kBitStar}});
  o.insertion.time_limit = p.getInRange("time_limit_s", 0.01, 600.0);
  o.insertion.attempt_time = p.getInRange("attempt_time_s", 0.01, 600.0);
  o.insertion.max_attempts = p.getInt("max_attempts", 1, 1000);
  o.insertion.range = p.getInRange("range_m", 0.001, 2.0);
  o.insertion.validity_resolution = p.getInRange("validity_resolution_m", 0.0005, 0.05);
  o.insertion.workspace_margin = p.getInRange("workspace_margin_m", 0.01, 5.0);
  o.insertion.path_clearance = p.getInRange("path_clearance_m", 0.0, 0.1);
  o.insertion.search_radius = p.getInRange("search_radius_m", 0.0, 0.5);
  o.insertion.centring_radius = p.getInRange("centring_radius_m", 0.001, 0.5);
  o.insertion.min_bend_radius = p.getInRange("min_bend_radius_m", 0.150, 10.0);
  o.insertion.planning_bend_radius = p.getInRange("planning_bend_radius_m", 0.150, 10.0);
  o.insertion.sample_spacing = p.getInRange("sample_spacing_m", 0.001, 0.1);
  o.insertion.lead_out = p.getInRange("lead_out_m", 0.001, 1.0);
  o.insertion.lead_in_margin = p.getInRange("lead_in_margin_m", 0.0, 1.0);
  o.insertion.goal_tolerance = p.getInRange("goal_tolerance_m", 1e-6, 0.1);
  o.insertion.ftl_step = p.getInRange("ftl_step_m", 1e-4, 0.1);
  o.insertion.approach_step = p.getInRange("approach_step_deg", 0.01, 5.0) * kDeg;
  o.insertion.seed = static_cast<unsigned int>(p.getInt("seed", 0, 1000000000));
  const snake_common::OptionsReader f = p.map("ftl");
  o.insertion.ftl.feed_gain = f.getInRange("feed_gain", 0.01, 10.0);
  o.insertion.ftl.tip_tolerance = f.getInRange("tip_tolerance_m", 1e-7, 0.01);
  o.insertion.ftl.intersection_tolerance = f.getInRange("intersection_tolerance_m", 1e-7, 0.01);
  o.insertion.ftl.max_base_iterations = f.getInt("max_base_iterations", 1, 10000);
  o.insertion.ftl.max_intersection_iterations = f.getInt("max_intersection_iterations", 1, 10000);

  const snake_common::OptionsReader t = root.map("trajectory");
  o.timing.speed_scale = t.getInRange("speed_scale", 0.001, 1.0);
  o.timing.motor_speed_fraction = t.getInRange("motor_speed_fraction", 0.01, 1.0);
  o.timing.feed_metres_per_motor_rev = t.getInRange("feed_metres_per_motor_rev", 1e-4, 1.0);
  o.timing.use_joint_velocity_cap = t.get<bool>("use_joint_velocity_cap");
  o.timing.samples_per_piece = t.getInt("samples_per_piece", 1, 1000);
  o.timing.max_iterations = t.getInt("max_iterations", 1, 1000);
  o.timing.min_piece_duration = t.getInRange("min_piece_duration_s", 1e-6, 10.0);
  root.finish();

  // Relations between keys, with the key path of the struct's field.
  auto relation = [&](const snake_common::OptionsReader& r, const char* key, auto&& validate) {
    try {
      validate();
    } catch (const std::exception& e) {
      r.fail(key, e.what());
    }
  };
  relation(w, "clamping_min", [&] { o.world.validate(); });
  relation(p, "planning_bend_radius_m", [&] {
    if (o.insertion.planning_bend_radius < o.insertion.min_bend_radius) {
      throw std::invalid_argument("must be >= min_bend_radius_m");
    }
  });
  relation(p, "attempt_time_s", [&] { o.insertion.validate(); });
  relation(c, "margin_m", [&] { o.collision.validate(); });
  relation(t, "speed_scale", [&] { o.timing.validate(); });
  return o;
}

MotionPlanningOptions loadMotionPlanningOptions(const std::string& path) {
  return readMotionPlanningOptions(snake_common::OptionsReader::fromFile(path, "motion_planning"));
}

MotionPlanningOptions parseMotionPlanningOptions(const std::string& yaml_text, const std::string& source) {
  return readMotionPlanningOptions(snake_common::OptionsReader::fromString(yaml_text, source, "motion_planning"));
}

}  // namespace snake_motion_planning
