/**
 * @file test_options.cpp
 * @brief config/motion_planning.yaml loads into typed options; bad values and unknown keys are refused with the key.
 */
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "snake_common/options.h"
#include "snake_motion_planning/options.h"

namespace smp = snake_motion_planning;

namespace {
std::string shipped() {
  std::ifstream in(SNAKE_MOTION_PLANNING_YAML);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The shipped file with the first occurrence of @p from replaced by @p to.
std::string edited(const std::string& from, const std::string& to) {
  std::string s = shipped();
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

std::string errorOf(const std::string& text) {
  try {
    smp::parseMotionPlanningOptions(text, "motion_planning.yaml");
  } catch (const snake_common::OptionsError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Options, ShippedFileLoads) {
  const smp::MotionPlanningOptions o = smp::loadMotionPlanningOptions(SNAKE_MOTION_PLANNING_YAML);
  EXPECT_EQ(o.world.resolution, 0.005);
  EXPECT_EQ(o.collision.margin, 0.010);
  EXPECT_EQ(o.insertion.planner, smp::PlannerType::kRrtConnect);
  EXPECT_GE(o.insertion.min_bend_radius, 0.150);
  EXPECT_NEAR(o.insertion.approach_step, 0.5 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(o.insertion.ftl.max_base_iterations, 100);
  EXPECT_EQ(o.timing.speed_scale, 1.0);
  EXPECT_TRUE(o.timing.use_joint_velocity_cap);
}

TEST(Options, BadValuesNameTheKey) {
  EXPECT_NE(errorOf(edited("resolution_m: 0.005", "resolution_m: 0.0")).find("world_model.resolution_m"),
            std::string::npos);
  EXPECT_NE(errorOf(edited("min_bend_radius_m: 0.30", "min_bend_radius_m: 0.10")).find("insertion.min_bend_radius_m"),
            std::string::npos);
  EXPECT_NE(errorOf(edited("planner: rrt_connect", "planner: prm")).find("insertion.planner"), std::string::npos);
  EXPECT_NE(errorOf(edited("planning_bend_radius_m: 0.32", "planning_bend_radius_m: 0.2"))
                .find("insertion.planning_bend_radius_m"),
            std::string::npos);
  EXPECT_NE(errorOf(edited("margin_m: 0.010", "margin_m: 0.010\n    colour: red")).find("collision.colour"),
            std::string::npos);
  EXPECT_NE(errorOf(edited("feed_gain: 1.1", "feed_gain: .nan")).find("insertion.ftl.feed_gain"), std::string::npos);
  EXPECT_NE(errorOf(edited("    speed_scale: 1.0", "")).find("trajectory.speed_scale"), std::string::npos);
}
