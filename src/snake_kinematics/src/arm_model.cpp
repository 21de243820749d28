#include "snake_kinematics/arm_model.h"

#include <algorithm>
#include <cmath>

#include <snake_common/options.h>

namespace snake_kinematics {
namespace {

using snake_common::OptionsReader;

constexpr double kDegToRad = M_PI / 180.0;

template <std::size_t N>
std::array<double, N> readPositiveArray(const OptionsReader& r, const std::string& key) {
  const std::vector<double> v = r.getFiniteList(key, N);
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    if (v[i] <= 0.0) r.fail(key + "[" + std::to_string(i) + "]", "must be > 0");
    out[i] = v[i];
  }
  return out;
}

DhRow readDhRow(const OptionsReader& row) {
  DhRow out;
  out.joint = row.getNonEmpty("joint");
  out.alpha = row.getFinite("alpha_deg") * kDegToRad;
  out.a = row.getFinite("a");
  out.d = row.getFinite("d");
  out.theta_offset = row.getFinite("theta_offset_deg") * kDegToRad;
  const double lower_deg = row.getFinite("lower_deg");
  const double upper_deg = row.getFinite("upper_deg");
  // The straight arm (all joints 0) is the reference of the limit weights (eq. 3-17), so 0 must be inside.
  if (lower_deg >= 0.0 || lower_deg < -180.0) row.fail("lower_deg", "must be in [-180, 0)");
  if (upper_deg <= 0.0 || upper_deg > 180.0) row.fail("upper_deg", "must be in (0, 180]");
  out.lower = lower_deg * kDegToRad;
  out.upper = upper_deg * kDegToRad;
  out.weight = row.getNonNegative("weight");
  out.cos_alpha = std::cos(out.alpha);
  out.sin_alpha = std::sin(out.alpha);
  return out;
}

ArmModel readDocument(const OptionsReader& root) {
  ArmModel model;
  const OptionsReader arm = root.map("arm");
  model.base_frame = arm.getNonEmpty("base_frame");
  model.tip_frame = arm.getNonEmpty("tip_frame");
  model.mount = readOrigin(arm, "mount");

  const OptionsReader feed = arm.map("feed");
  model.feed.joint = feed.getNonEmpty("joint");
  model.feed.lower = feed.getFinite("lower");
  model.feed.upper = feed.getFinite("upper");
  if (model.feed.upper <= model.feed.lower) feed.fail("upper", "must be > arm.feed.lower");
  model.feed.max_velocity = feed.getPositive("max_velocity");
  model.feed.weight = feed.getNonNegative("weight");

  model.link_diameter = arm.getPositive("link_diameter");

  const std::vector<OptionsReader> dh = arm.mapList("dh");
  if (dh.size() != static_cast<std::size_t>(kNumJoints)) {
    arm.fail("dh", "must be a list of exactly " + std::to_string(kNumJoints) + " rows (got " +
                       std::to_string(dh.size()) + ")");
  }
  for (int i = 0; i < kNumJoints; ++i) model.dh[i] = readDhRow(dh[i]);
  model.tool = readOrigin(arm, "tool");
  model.max_joint_velocity = arm.getPositive("max_joint_velocity_deg") * kDegToRad;

  const OptionsReader ee = root.map("end_effector");
  const OptionsReader compliance = ee.map("compliance");
  model.end_effector.compliance_travel = compliance.getNonNegative("travel");
  model.end_effector.compliance_tilt = compliance.getNonNegative("tilt_deg") * kDegToRad;
  model.end_effector.probe = readOrigin(ee, "probe");
  model.end_effector.camera = readOrigin(ee, "camera");

  const OptionsReader cd = root.map("cable_drive");
  CableDriveParams& p = model.cable_drive;
  p.hole_radius = cd.getPositive("hole_radius");
  p.hole_spacing = cd.getPositive("hole_spacing_deg") * kDegToRad;
  p.hole_angle_offset = cd.getFinite("hole_angle_offset_deg") * kDegToRad;
  double max_limit = 0.0;
  for (const DhRow& row : model.dh) max_limit = std::max({max_limit, -row.lower, row.upper});
  if (cd.has("disc_offset")) {
    p.disc_offset = cd.getPositive("disc_offset");
  } else {
    cd.ignore("disc_offset");
    p.disc_offset = 0.5 * model.link_diameter * std::tan(0.5 * max_limit);
  }
  p.drum_pitch = cd.getPositive("drum_pitch");
  p.cable_diameter = cd.getPositive("cable_diameter");
  p.drum_diameter = readPositiveArray<kNumSegments>(cd, "drum_diameter");
  p.gear_ratio = readPositiveArray<kNumSegments>(cd, "gear_ratio");
  p.max_motor_speed = cd.getPositive("max_motor_speed_deg") * kDegToRad;
  p.max_joint_step = cd.getPositive("max_joint_step_deg") * kDegToRad;
  p.slack_fraction = cd.getNonNegative("slack_fraction");
  if (p.slack_fraction >= 1.0) cd.fail("slack_fraction", "must be < 1");
  // A cable hole must lie inside the link's outline.
  if (p.hole_radius >= 0.5 * model.link_diameter) cd.fail("hole_radius", "must be < link_diameter/2");
  // Cable gaps 2 (h cos(q/2) - y sin(q/2)) must stay positive at the limits (|y| <= hole_radius) ...
  if (p.disc_offset <= p.hole_radius * std::tan(0.5 * max_limit)) {
    cd.fail("disc_offset", "must be > hole_radius * tan(max joint limit / 2)");
  }
  // ... and two discs must fit on the shortest link between joints.
  for (int i = 1; i < kNumJoints; ++i) {
    if (2.0 * p.disc_offset >= model.dh[i].a) {
      cd.fail("disc_offset", "must be < half of arm.dh[" + std::to_string(i) + "].a");
    }
  }
  root.finish();
  return model;
}

}  // namespace

Pose readOrigin(const OptionsReader& parent, const std::string& key, bool rpy_optional) {
  const OptionsReader origin = parent.map(key);
  const std::vector<double> xyz = origin.getFiniteList("xyz", 3);
  std::vector<double> rpy{0.0, 0.0, 0.0};
  if (!rpy_optional || origin.has("rpy_deg")) {
    rpy = origin.getFiniteList("rpy_deg", 3);
  } else {
    origin.ignore("rpy_deg");
  }
  Pose pose = Pose::Identity();
  pose.linear() = rpyToRotation(rpy[0] * kDegToRad, rpy[1] * kDegToRad, rpy[2] * kDegToRad);
  pose.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  return pose;
}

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

std::vector<std::string> ArmModel::jointNames() const {
  std::vector<std::string> names{feed.joint};
  for (const DhRow& row : dh) names.push_back(row.joint);
  return names;
}

ArmModel parseArmModel(const std::string& yaml_text, const std::string& source) {
  return readDocument(OptionsReader::fromString(yaml_text, source));
}

ArmModel loadArmModel(const std::string& path) { return readDocument(OptionsReader::fromFile(path)); }

}  // namespace snake_kinematics
