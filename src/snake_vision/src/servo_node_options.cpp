#include "snake_vision/servo_node_options.h"

#include "snake_common/options.h"

namespace snake_vision {
namespace {

using snake_common::OptionsReader;

ServoNodeOptions read(const OptionsReader& root) {
  const OptionsReader r = root.map("visual_servo");
  ServoNodeOptions o;
  o.world_frame = r.getNonEmpty("world_frame");
  o.tool_frame = r.getNonEmpty("tool_frame");
  o.probe_frame = r.getNonEmpty("probe_frame");
  o.camera_frame = r.getNonEmpty("camera_frame");
  o.cloud_topic = r.getNonEmpty("cloud_topic");
  o.model_topic = r.getNonEmpty("model_topic");
  o.joint_states_topic = r.getNonEmpty("joint_states_topic");
  o.move_action = r.getNonEmpty("move_action");
  o.speed_scale = r.getInRange("speed_scale", 0.01, 1.0);
  o.move_timeout_s = r.getInRange("move_timeout_s", 1.0, 3600.0);
  o.server_wait_s = r.getInRange("server_wait_s", 0.0, 600.0);
  o.settle_velocity = r.getInRange("settle_velocity", 1e-5, 1.0);
  o.settle_samples = r.getInt("settle_samples", 1, 100);
  o.settle_timeout_s = r.getInRange("settle_timeout_s", 0.1, 600.0);
  o.measure_frames = r.getInt("measure_frames", 1, 50);
  o.measure_timeout_s = r.getInRange("measure_timeout_s", 0.1, 120.0);
  o.tf_timeout_s = r.getInRange("tf_timeout_s", 0.0, 10.0);
  o.region_radius = r.getInRange("region_radius", 0.0, 2.0);
  o.tracker = loadTrackerOptions(r.map("tracker"));
  o.servo = loadServoOptions(r.map("servo"));
  root.finish();
  return o;
}

}  // namespace

ServoNodeOptions loadServoNodeOptions(const std::string& path) { return read(OptionsReader::fromFile(path)); }

ServoNodeOptions loadServoNodeOptionsFromString(const std::string& yaml_text, const std::string& source) {
  return read(OptionsReader::fromString(yaml_text, source));
}

}  // namespace snake_vision
