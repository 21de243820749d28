#include "snake_kinematics/arm_model.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace snake_kinematics {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

YAML::Node child(const YAML::Node& node, const std::string& key, const std::string& path) {
  if (!node.IsMap()) throw ArmModelError(path.empty() ? "<document>" : path, "must be a map");
  const YAML::Node value = node[key];
  if (!value) throw ArmModelError(path.empty() ? key : path + "." + key, "missing");
  return value;
}

double toDouble(const YAML::Node& value, const std::string& path) {
  double v = 0.0;
  try {
    v = value.as<double>();
  } catch (const YAML::Exception&) {
    throw ArmModelError(path, "not a number");
  }
  if (!std::isfinite(v)) throw ArmModelError(path, "must be finite (got NaN or inf)");
  return v;
}

double readDouble(const YAML::Node& node, const std::string& key, const std::string& path) {
  return toDouble(child(node, key, path), path + "." + key);
}

double readPositive(const YAML::Node& node, const std::string& key, const std::string& path) {
  const double v = readDouble(node, key, path);
  if (v <= 0.0) throw ArmModelError(path + "." + key, "must be > 0");
  return v;
}

double readNonNegative(const YAML::Node& node, const std::string& key, const std::string& path) {
  const double v = readDouble(node, key, path);
  if (v < 0.0) throw ArmModelError(path + "." + key, "must be >= 0");
  return v;
}

std::string readString(const YAML::Node& node, const std::string& key, const std::string& path) {
  const YAML::Node value = child(node, key, path);
  if (!value.IsScalar() || value.Scalar().empty()) throw ArmModelError(path + "." + key, "must be a non-empty string");
  return value.Scalar();
}

template <std::size_t N>
std::array<double, N> readArray(const YAML::Node& node, const std::string& key, const std::string& path) {
  const YAML::Node value = child(node, key, path);
  const std::string where = path + "." + key;
  if (!value.IsSequence() || value.size() != N) {
    throw ArmModelError(where, "must be a list of " + std::to_string(N) + " numbers");
  }
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = toDouble(value[i], where + "[" + std::to_string(i) + "]");
  return out;
}

template <std::size_t N>
std::array<double, N> readPositiveArray(const YAML::Node& node, const std::string& key, const std::string& path) {
  const std::array<double, N> out = readArray<N>(node, key, path);
  for (std::size_t i = 0; i < N; ++i) {
    if (out[i] <= 0.0) throw ArmModelError(path + "." + key + "[" + std::to_string(i) + "]", "must be > 0");
  }
  return out;
}

/// {xyz: [x, y, z], rpy_deg: [r, p, y]} as a URDF-style origin.
Pose readPose(const YAML::Node& node, const std::string& key, const std::string& path) {
  const YAML::Node value = child(node, key, path);
  const std::string where = path + "." + key;
  const std::array<double, 3> xyz = readArray<3>(value, "xyz", where);
  const std::array<double, 3> rpy = readArray<3>(value, "rpy_deg", where);
  Pose pose = Pose::Identity();
  pose.linear() = rpyToRotation(rpy[0] * kDegToRad, rpy[1] * kDegToRad, rpy[2] * kDegToRad);
  pose.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  return pose;
}

DhRow readDhRow(const YAML::Node& row, const std::string& path) {
  DhRow out;
  out.joint = readString(row, "joint", path);
  out.alpha = readDouble(row, "alpha_deg", path) * kDegToRad;
  out.a = readDouble(row, "a", path);
  out.d = readDouble(row, "d", path);
  out.theta_offset = readDouble(row, "theta_offset_deg", path) * kDegToRad;
  const double lower_deg = readDouble(row, "lower_deg", path);
  const double upper_deg = readDouble(row, "upper_deg", path);
  // The straight arm (all joints 0) is the reference of the limit weights (eq. 3-17), so 0 must be inside.
  if (lower_deg >= 0.0 || lower_deg < -180.0) throw ArmModelError(path + ".lower_deg", "must be in [-180, 0)");
  if (upper_deg <= 0.0 || upper_deg > 180.0) throw ArmModelError(path + ".upper_deg", "must be in (0, 180]");
  out.lower = lower_deg * kDegToRad;
  out.upper = upper_deg * kDegToRad;
  out.weight = readNonNegative(row, "weight", path);
  out.cos_alpha = std::cos(out.alpha);
  out.sin_alpha = std::sin(out.alpha);
  return out;
}

ArmModel parseRoot(const YAML::Node& root) {
  ArmModel model;
  const YAML::Node arm = child(root, "arm", "");
  const std::string a = "arm";
  model.base_frame = readString(arm, "base_frame", a);
  model.tip_frame = readString(arm, "tip_frame", a);
  model.mount = readPose(arm, "mount", a);

  const YAML::Node feed = child(arm, "feed", a);
  const std::string f = "arm.feed";
  model.feed.joint = readString(feed, "joint", f);
  model.feed.lower = readDouble(feed, "lower", f);
  model.feed.upper = readDouble(feed, "upper", f);
  if (model.feed.upper <= model.feed.lower) throw ArmModelError(f + ".upper", "must be > arm.feed.lower");
  model.feed.max_velocity = readPositive(feed, "max_velocity", f);
  model.feed.weight = readNonNegative(feed, "weight", f);

  model.link_diameter = readPositive(arm, "link_diameter", a);

  const YAML::Node dh = child(arm, "dh", a);
  if (!dh.IsSequence() || dh.size() != static_cast<std::size_t>(kNumJoints)) {
    throw ArmModelError("arm.dh", "must be a list of exactly " + std::to_string(kNumJoints) + " rows (got " +
                                      std::to_string(dh.IsSequence() ? dh.size() : 0) + ")");
  }
  for (int i = 0; i < kNumJoints; ++i) {
    model.dh[i] = readDhRow(dh[i], "arm.dh[" + std::to_string(i) + "]");
  }
  model.tool = readPose(arm, "tool", a);
  model.max_joint_velocity = readPositive(arm, "max_joint_velocity_deg", a) * kDegToRad;

  const YAML::Node ee = child(root, "end_effector", "");
  const YAML::Node compliance = child(ee, "compliance", "end_effector");
  model.end_effector.compliance_travel = readNonNegative(compliance, "travel", "end_effector.compliance");
  model.end_effector.compliance_tilt = readNonNegative(compliance, "tilt_deg", "end_effector.compliance") * kDegToRad;
  model.end_effector.probe = readPose(ee, "probe", "end_effector");
  model.end_effector.camera = readPose(ee, "camera", "end_effector");

  const YAML::Node cd = child(root, "cable_drive", "");
  const std::string c = "cable_drive";
  CableDriveParams& p = model.cable_drive;
  p.hole_radius = readPositive(cd, "hole_radius", c);
  p.hole_spacing = readPositive(cd, "hole_spacing_deg", c) * kDegToRad;
  p.hole_angle_offset = readDouble(cd, "hole_angle_offset_deg", c) * kDegToRad;
  double max_limit = 0.0;
  for (const DhRow& row : model.dh) max_limit = std::max({max_limit, -row.lower, row.upper});
  if (cd["disc_offset"]) {
    p.disc_offset = readPositive(cd, "disc_offset", c);
  } else {
    p.disc_offset = 0.5 * model.link_diameter * std::tan(0.5 * max_limit);
  }
  p.drum_pitch = readPositive(cd, "drum_pitch", c);
  p.cable_diameter = readPositive(cd, "cable_diameter", c);
  p.drum_diameter = readPositiveArray<kNumSegments>(cd, "drum_diameter", c);
  p.gear_ratio = readPositiveArray<kNumSegments>(cd, "gear_ratio", c);
  p.max_motor_speed = readPositive(cd, "max_motor_speed_deg", c) * kDegToRad;
  p.max_joint_step = readPositive(cd, "max_joint_step_deg", c) * kDegToRad;
  p.slack_fraction = readNonNegative(cd, "slack_fraction", c);
  if (p.slack_fraction >= 1.0) throw ArmModelError(c + ".slack_fraction", "must be < 1");
  // A cable hole must lie inside the link's outline.
  if (p.hole_radius >= 0.5 * model.link_diameter) throw ArmModelError(c + ".hole_radius", "must be < link_diameter/2");
  // Cable gaps 2 (h cos(q/2) - y sin(q/2)) must stay positive at the limits (|y| <= hole_radius) ...
  if (p.disc_offset <= p.hole_radius * std::tan(0.5 * max_limit)) {
    throw ArmModelError(c + ".disc_offset", "must be > hole_radius * tan(max joint limit / 2)");
  }
  // ... and two discs must fit on the shortest link between joints.
  for (int i = 1; i < kNumJoints; ++i) {
    if (2.0 * p.disc_offset >= model.dh[i].a) {
      throw ArmModelError(c + ".disc_offset", "must be < half of arm.dh[" + std::to_string(i) + "].a");
    }
  }
  return model;
}

}  // namespace

Eigen::Matrix3d rpyToRotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

DofVector ArmModel::lowerLimits() const {
  DofVector v;
  v[kFeedIndex] = feed.lower;
  for (int i = 0; i < kNumJoints; ++i) v[i + 1] = dh[i].lower;
  return v;
}

DofVector ArmModel::upperLimits() const {
  DofVector v;
  v[kFeedIndex] = feed.upper;
  for (int i = 0; i < kNumJoints; ++i) v[i + 1] = dh[i].upper;
  return v;
}

DofVector ArmModel::defaultWeights() const {
  DofVector v;
  v[kFeedIndex] = feed.weight;
  for (int i = 0; i < kNumJoints; ++i) v[i + 1] = dh[i].weight;
  return v;
}

double ArmModel::limitViolation(const DofVector& x) const {
  const DofVector over = (x - upperLimits()).cwiseMax(lowerLimits() - x);
  return std::max(0.0, over.maxCoeff());
}

bool ArmModel::withinLimits(const DofVector& x) const {
  return (x.array() >= lowerLimits().array()).all() && (x.array() <= upperLimits().array()).all();
}

ArmModel parseArmModel(const std::string& yaml_text) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ArmModelError("<document>", std::string("YAML syntax error: ") + e.what());
  }
  try {
    return parseRoot(root);
  } catch (const YAML::Exception& e) {
    // Structural surprises (a scalar where a map is expected, ...) not caught by the typed readers above.
    throw ArmModelError("<document>", std::string("malformed: ") + e.what());
  }
}

ArmModel loadArmModel(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ArmModelError(path, "cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  return parseArmModel(text.str());
}

}  // namespace snake_kinematics
