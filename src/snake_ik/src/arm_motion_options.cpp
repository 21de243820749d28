// Options of the arm_motion node (config/arm_motion.yaml) through snake_common::OptionsReader.
#include "snake_ik/arm_motion_options.h"

#include <cmath>

#include <snake_common/options.h>

namespace snake_ik {
namespace {

ArmMotionOptions read(const snake_common::OptionsReader& root) {
  ArmMotionOptions o;
  o.default_solver = root.getChoice<std::string>(
      "default_solver", {{"pseudo_inverse", "pseudo_inverse"}, {"ftl", "ftl"}, {"hybrid", "hybrid"}});
  o.world_frame = root.getNonEmpty("world_frame");
  o.mount_frame = root.getNonEmpty("mount_frame");
  o.tf_timeout = root.getInRange("tf_timeout_s", 0.0, 10.0);
  o.joint_state_timeout = root.getInRange("joint_state_timeout_s", 0.01, 60.0);
  o.spine_rate = root.getInRange("spine_rate_hz", 0.1, 50.0);

  const snake_common::OptionsReader w = root.map("world");
  o.world.camera_topic = w.getNonEmpty("camera_topic");
  o.world.point_stride = w.getInt("point_stride", 1, 1000);
  o.world.max_point_range = w.getInRange("max_point_range_m", 0.0, 100.0);
  o.world.capture_timeout = w.getInRange("capture_timeout_s", 0.1, 60.0);
  o.world.auto_capture = w.get<bool>("auto_capture");
  o.world.auto_capture_period = w.getInRange("auto_capture_period_s", 0.1, 3600.0);
  o.world.publish_period = w.getInRange("publish_period_s", 0.05, 60.0);
  o.world.capture_at_current = w.get<bool>("capture_at_current");
  o.world.capture_settle = w.getInRange("capture_settle_s", 0.0, 30.0);
  o.world.capture_speed_scale = w.getInRange("capture_speed_scale", 0.01, 1.0);
  for (const snake_common::OptionsReader& v : w.mapList("capture_views")) {
    CaptureView view;
    view.name = v.getNonEmpty("name");
    view.feed = v.getInRange("feed_m", 0.0, 10.0);
    for (double deg : v.getFiniteList("joints_deg", 16)) view.joints.push_back(deg * M_PI / 180.0);
    o.world.capture_views.push_back(view);
  }
  if (!o.world.capture_at_current && o.world.capture_views.empty())
    w.fail("capture_views", "empty while capture_at_current is false: ~capture_world would see nothing",
           snake_common::OptionsErrorKind::kInvalid);

  const snake_common::OptionsReader m = root.map("move");
  o.move.driver_action = m.getNonEmpty("driver_action");
  o.move.halt_service = m.getNonEmpty("halt_service");
  o.move.init_service = m.getNonEmpty("init_service");
  o.move.server_wait = m.getInRange("server_wait_s", 0.0, 120.0);
  o.move.joint_step = m.getInRange("joint_step_deg", 0.01, 10.0) * M_PI / 180.0;
  o.move.goal_time_tolerance = m.getInRange("goal_time_tolerance_s", 0.0, 60.0);
  o.move.feedback_rate = m.getInRange("feedback_rate_hz", 0.5, 100.0);
  o.move.reenable_after_halt = m.get<bool>("reenable_after_halt");
  o.move.max_check_step = m.getInRange("max_check_step_m", 1e-4, 0.05);

  const snake_common::OptionsReader t = root.map("tool_path");
  o.tool_path.step = t.getInRange("step_m", 1e-4, 0.05);
  o.tool_path.max_joint_step = t.getInRange("max_joint_step_deg", 0.01, 30.0) * M_PI / 180.0;
  o.tool_path.samples_per_piece = t.getInt("samples_per_piece", 1, 100);
  root.finish();
  return o;
}

}  // namespace

ArmMotionOptions loadArmMotionOptions(const std::string& path) {
  return read(snake_common::OptionsReader::fromFile(path, "arm_motion"));
}

ArmMotionOptions parseArmMotionOptions(const std::string& yaml_text, const std::string& source) {
  return read(snake_common::OptionsReader::fromString(yaml_text, source, "arm_motion"));
}

}  // namespace snake_ik
