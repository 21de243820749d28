/**
 * @file options.h
 * @brief Every tunable of snake_motion_planning as one typed, validated struct, read from
 *        config/motion_planning.yaml (top-level map `motion_planning`) with snake_common::OptionsReader.
 *
 * Keys carry their unit; `_deg` values are converted to radians.  Every key is required (the shipped file lists them
 * all) and unknown keys are errors naming the dotted key path.
 */
#ifndef SNAKE_MOTION_PLANNING_OPTIONS_H
#define SNAKE_MOTION_PLANNING_OPTIONS_H

#include <string>

#include "snake_motion_planning/collision_checker.h"
#include "snake_motion_planning/insertion_planner.h"
#include "snake_motion_planning/trajectory.h"
#include "snake_motion_planning/world_model.h"

namespace snake_common {
class OptionsReader;
}  // namespace snake_common

namespace snake_motion_planning {

/// @brief All options of the motion planning core.
struct MotionPlanningOptions {
  WorldModelOptions world;     ///< `world_model`
  CollisionOptions collision;  ///< `collision`
  InsertionOptions insertion;  ///< `insertion` (with `insertion.ftl`)
  TimingOptions timing;        ///< `trajectory`
};

/**
 * @brief Reads the `motion_planning` map of a file.
 * @throws snake_common::OptionsError naming the file and key path (range errors of the structs' validate() included)
 */
MotionPlanningOptions loadMotionPlanningOptions(const std::string& path);

/// @brief As loadMotionPlanningOptions() for YAML text; @p source names it in errors.
MotionPlanningOptions parseMotionPlanningOptions(const std::string& yaml_text, const std::string& source = "<string>");

/// @brief Reads the options from a reader positioned on the `motion_planning` map (calls finish()).
MotionPlanningOptions readMotionPlanningOptions(const snake_common::OptionsReader& root);

}  // namespace snake_motion_planning

#endif  // SNAKE_MOTION_PLANNING_OPTIONS_H
