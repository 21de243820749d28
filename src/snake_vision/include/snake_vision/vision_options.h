/**
 * @file vision_options.h
 * @brief The options of snake_vision's core in one YAML file (config/vision.yaml): `surface:`, `scan_plan:`,
 *        `registration:` and `segmentation:`.
 */
#pragma once

#include <string>

#include "snake_vision/registration.h"
#include "snake_vision/scan_plan.h"
#include "snake_vision/segmentation.h"
#include "snake_vision/surface.h"

namespace snake_vision {

/** @brief Everything config/vision.yaml sets. */
struct VisionOptions {
  SurfaceFitOptions surface;         ///< `surface:` map
  ScanPlanOptions scan_plan;         ///< `scan_plan:` map
  RegistrationOptions registration;  ///< `registration:` map
  SegmentationOptions segmentation;  ///< `segmentation:` map
};

/**
 * @brief Loads a vision YAML: both maps optional (defaults), every key checked, an unknown key refused.
 * @param path file @throws snake_common::OptionsError naming the file and the key path
 */
VisionOptions loadVisionOptions(const std::string& path);

}  // namespace snake_vision
