#include "snake_vision/vision_options.h"

namespace snake_vision {

VisionOptions loadVisionOptions(const std::string& path) {
  const snake_common::OptionsReader r = snake_common::OptionsReader::fromFile(path);
  VisionOptions o;
  if (r.hasMap("surface")) o.surface = loadSurfaceFitOptions(r.map("surface"));
  if (r.hasMap("scan_plan")) o.scan_plan = loadScanPlanOptions(r.map("scan_plan"));
  if (r.hasMap("registration")) o.registration = loadRegistrationOptions(r.map("registration"));
  if (r.hasMap("segmentation")) o.segmentation = loadSegmentationOptions(r.map("segmentation"));
  r.finish();
  return o;
}

}  // namespace snake_vision
