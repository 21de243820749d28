#include "snake_vision/capture_options.h"

#include <cmath>
#include <stdexcept>

#include "snake_common/options.h"

namespace snake_vision {
namespace {

using snake_common::OptionsError;
using snake_common::OptionsErrorKind;
using snake_common::OptionsReader;

Eigen::Vector3d vec3(const OptionsReader& r, const std::string& key) {
  const std::vector<double> v = r.getFiniteList(key, 3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Eigen::Vector3d unit3(const OptionsReader& r, const std::string& key) {
  const Eigen::Vector3d v = vec3(r, key);
  if (v.norm() < 1e-9) throw OptionsError(OptionsErrorKind::kInvalid, r.file(), r.keyPath(key), "must not be zero");
  return v.normalized();
}

std::string frameName(const OptionsReader& r, const std::string& key) {
  const std::string s = r.getNonEmpty(key);
  if (s.front() == '/')
    throw OptionsError(OptionsErrorKind::kInvalid, r.file(), r.keyPath(key), "tf frame ids have no leading '/'");
  return s;
}

DefaultViewpointOptions readViewpoints(const OptionsReader& r) {
  DefaultViewpointOptions o;
  o.target = vec3(r, "target");
  o.approach = unit3(r, "approach");
  o.up = unit3(r, "up");
  if (std::fabs(o.approach.dot(o.up)) > 0.99)
    throw OptionsError(OptionsErrorKind::kInvalid, r.file(), r.keyPath("approach"), "must not be along up");
  o.distances = r.getFiniteList("distances");
  if (o.distances.empty())
    throw OptionsError(OptionsErrorKind::kInvalid, r.file(), r.keyPath("distances"), "needs at least one distance");
  for (double d : o.distances)
    if (d < 0.3 || d > 0.6)
      throw OptionsError(OptionsErrorKind::kOutOfRange, r.file(), r.keyPath("distances"),
                         "each must be in [0.3, 0.6] m (the camera's working range around the region)");
  o.angles.clear();
  for (double a : r.getFiniteList("angles_deg")) {
    if (a < 0.0 || a > 60.0)
      throw OptionsError(OptionsErrorKind::kOutOfRange, r.file(), r.keyPath("angles_deg"), "each must be in [0, 60]");
    o.angles.push_back(a * M_PI / 180.0);
  }
  o.around = r.getInt("around", 1, 36);
  return o;
}

PartModelOptions readPartModel(const OptionsReader& r) {
  PartModelOptions o;
  o.enabled = r.get<bool>("enabled");
  const OptionsReader box = r.map("box");
  o.box.pose = Eigen::Isometry3d::Identity();
  o.box.pose.translation() = vec3(box, "centre");
  o.box.half_extents = vec3(box, "half_extents");
  if ((o.box.half_extents.array() <= 0.0).any())
    throw OptionsError(OptionsErrorKind::kOutOfRange, box.file(), box.keyPath("half_extents"), "must be positive");
  const OptionsReader reg = r.map("region");
  o.region.id = reg.getNonEmpty("id");
  o.region.centre = vec3(reg, "centre");
  o.region.line_direction = unit3(reg, "line_direction");
  o.region.length = reg.getInRange("length", 1e-3, 5.0);
  o.region.width = reg.getInRange("width", 1e-3, 5.0);
  o.mesh_step = r.getInRange("mesh_step", 1e-3, 0.1);
  o.specimen_frame = r.get<std::string>("specimen_frame");
  if (!o.specimen_frame.empty() && o.specimen_frame.front() == '/')
    throw OptionsError(OptionsErrorKind::kInvalid, r.file(), r.keyPath("specimen_frame"),
                       "tf frame ids have no leading '/'");
  return o;
}

CaptureNodeOptions read(const OptionsReader& root) {
  const OptionsReader r = root.map("capture");
  CaptureNodeOptions o;
  o.world_frame = frameName(r, "world_frame");
  o.tool_frame = frameName(r, "tool_frame");
  o.camera_frame = frameName(r, "camera_frame");
  o.cloud_topic = r.getNonEmpty("cloud_topic");
  o.joint_states_topic = r.getNonEmpty("joint_states_topic");
  o.move_action = r.getNonEmpty("move_action");
  o.speed_scale = r.getInRange("speed_scale", 1e-3, 1.0);
  o.move_timeout_s = r.getInRange("move_timeout_s", 1.0, 3600.0);
  o.server_wait_s = r.getInRange("server_wait_s", 0.1, 600.0);
  o.settle_velocity = r.getInRange("settle_velocity", 1e-6, 1.0);
  o.settle_samples = r.getInt("settle_samples", 1, 1000);
  o.settle_timeout_s = r.getInRange("settle_timeout_s", 0.1, 600.0);
  o.frames_per_view = r.getInt("frames_per_view", 1, 100);
  o.cloud_timeout_s = r.getInRange("cloud_timeout_s", 0.1, 600.0);
  o.tf_timeout_s = r.getInRange("tf_timeout_s", 0.01, 60.0);
  o.merged_topic = r.getNonEmpty("merged_topic");
  o.viewpoints = readViewpoints(r.map("default_viewpoints"));
  o.part_model = readPartModel(r.map("part_model"));
  root.finish();
  return o;
}

}  // namespace

CaptureNodeOptions loadCaptureNodeOptions(const std::string& path) { return read(OptionsReader::fromFile(path)); }

CaptureNodeOptions loadCaptureNodeOptionsFromString(const std::string& yaml_text, const std::string& source) {
  return read(OptionsReader::fromString(yaml_text, source));
}

Eigen::Isometry3d lookAt(const Eigen::Vector3d& position, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d d = target - position;
  if (!position.allFinite() || !target.allFinite() || !up.allFinite() || d.norm() < 1e-6)
    throw std::invalid_argument("lookAt: camera position and target must be finite and distinct");
  const Eigen::Vector3d z = d.normalized();
  Eigen::Vector3d x = z.cross(up);  // level: image right, perpendicular to up
  if (x.norm() < 1e-6) throw std::invalid_argument("lookAt: view direction is along up");
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // image down
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = position;
  return pose;
}

std::vector<Eigen::Isometry3d> defaultViewpoints(const DefaultViewpointOptions& o) {
  std::vector<Eigen::Isometry3d> out;
  const Eigen::Vector3d a = o.approach.normalized();
  Eigen::Vector3d side = o.up.cross(a);
  if (side.norm() < 1e-6) throw std::invalid_argument("defaultViewpoints: approach is along up");
  side.normalize();
  for (double d : o.distances) {
    out.push_back(lookAt(o.target + d * a, o.target, o.up));
    for (double angle : o.angles) {
      if (angle <= 0.0) continue;
      for (int k = 0; k < o.around; ++k) {
        const double phi = 2.0 * M_PI * k / o.around;
        const Eigen::Vector3d axis = std::cos(phi) * side + std::sin(phi) * a.cross(side);
        const Eigen::Vector3d dir = Eigen::AngleAxisd(angle, axis) * a;
        out.push_back(lookAt(o.target + d * dir, o.target, o.up));
      }
    }
  }
  return out;
}

}  // namespace snake_vision
