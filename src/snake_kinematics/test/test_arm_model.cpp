#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <snake_common/options.h>

#include "snake_kinematics/arm_model.h"

namespace sk = snake_kinematics;

namespace {

std::string shippedYaml() {
  std::ifstream in(SNAKE_ARM_YAML);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Replaces the first occurrence of @p from by @p to, failing the test if absent.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "fixture text not found: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

using snake_common::OptionsError;
using snake_common::OptionsErrorKind;

/// Expects parseArmModel to throw one OptionsError of @p kind whose key path is @p key and whose message names the
/// source and the key.
void expectError(const std::string& yaml, const std::string& key, OptionsErrorKind kind) {
  try {
    sk::parseArmModel(yaml, "edited_arm.yaml");
    ADD_FAILURE() << "no exception, expected one naming " << key;
  } catch (const OptionsError& e) {
    EXPECT_EQ(e.keyPath(), key) << e.what();
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_EQ(e.file(), "edited_arm.yaml");
    EXPECT_EQ(std::string(e.what()).rfind("edited_arm.yaml: " + key, 0), 0u) << e.what();
  }
}

}  // namespace

TEST(ArmModel, LoadsShippedYaml) {
  const sk::ArmModel m = sk::loadArmModel(SNAKE_ARM_YAML);
  EXPECT_EQ(m.base_frame, "snake_link_0");
  EXPECT_EQ(m.tip_frame, "tool0");
  EXPECT_EQ(m.feed.joint, "feed_joint");
  EXPECT_DOUBLE_EQ(m.feed.lower, 0.0);
  EXPECT_DOUBLE_EQ(m.feed.upper, 0.5);
  EXPECT_DOUBLE_EQ(m.feed.weight, 200.0);
  EXPECT_DOUBLE_EQ(m.link_diameter, 0.090);
  // SPEC section 4 table: joint 1 alpha 0 a 0; even joints +90 deg / 61 mm; odd joints >= 3: -90 deg / 89 mm.
  for (int i = 0; i < sk::kNumJoints; ++i) {
    const int joint = i + 1;
    EXPECT_EQ(m.dh[i].joint, "snake_joint_" + std::to_string(joint));
    const double alpha = joint == 1 ? 0.0 : (joint % 2 == 0 ? M_PI / 2 : -M_PI / 2);
    const double a = joint == 1 ? 0.0 : (joint % 2 == 0 ? 0.061 : 0.089);
    EXPECT_NEAR(m.dh[i].alpha, alpha, 1e-15) << joint;
    EXPECT_DOUBLE_EQ(m.dh[i].a, a) << joint;
    EXPECT_NEAR(m.dh[i].lower, -M_PI / 6, 1e-15);
    EXPECT_NEAR(m.dh[i].upper, M_PI / 6, 1e-15);
    EXPECT_NEAR(m.dh[i].cos_alpha, std::cos(alpha), 1e-15);
    EXPECT_NEAR(m.dh[i].sin_alpha, std::sin(alpha), 1e-15);
  }
  EXPECT_TRUE(m.tool.translation().isApprox(Eigen::Vector3d(0.114, 0, 0)));
  // Roll -90 deg (arm.yaml): tool y = link-16 -z, tool z = link-16 y.
  EXPECT_TRUE(m.tool.linear().col(0).isApprox(Eigen::Vector3d::UnitX(), 1e-15));
  EXPECT_TRUE(m.tool.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ(), 1e-15));
  EXPECT_TRUE(m.tool.linear().col(2).isApprox(Eigen::Vector3d::UnitY(), 1e-15));
  EXPECT_TRUE(m.mount.translation().isApprox(Eigen::Vector3d(0.120, 0, 1.045)));
  EXPECT_NEAR(m.max_joint_velocity, 10.0 * M_PI / 180, 1e-15);
  // Probe: rpy (90, 0, 90) deg maps probe z onto tool x and probe x onto tool y (arm.yaml comment).
  const Eigen::Matrix3d rp = m.end_effector.probe.linear();
  EXPECT_TRUE(rp.col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE(rp.col(0).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(rp.col(1).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_NEAR(m.end_effector.compliance_travel, 0.015, 1e-15);
  EXPECT_NEAR(m.end_effector.compliance_tilt, 10.0 * M_PI / 180, 1e-15);
  // Camera pitched 12 deg down: its x axis points down (negative z) towards the probe.
  EXPECT_LT(m.end_effector.camera.linear().col(0).z(), 0.0);
  const sk::CableDriveParams& c = m.cable_drive;
  EXPECT_DOUBLE_EQ(c.hole_radius, 0.040);
  EXPECT_NEAR(c.hole_spacing, 15.0 * M_PI / 180, 1e-15);
  EXPECT_DOUBLE_EQ(c.drum_pitch, 0.006);
  EXPECT_DOUBLE_EQ(c.cable_diameter, 0.0025);
  EXPECT_DOUBLE_EQ(c.drum_diameter[0], 0.027);
  EXPECT_DOUBLE_EQ(c.drum_diameter[7], 0.067);
  EXPECT_DOUBLE_EQ(c.gear_ratio[0], 25);
  EXPECT_DOUBLE_EQ(c.gear_ratio[7], 4);
  EXPECT_DOUBLE_EQ(c.slack_fraction, 0.3);
}

TEST(ArmModel, LimitsAndWeightsVectors) {
  const sk::ArmModel m = sk::loadArmModel(SNAKE_ARM_YAML);
  const sk::DofVector lo = m.lowerLimits(), hi = m.upperLimits(), w = m.defaultWeights();
  EXPECT_DOUBLE_EQ(lo[sk::kFeedIndex], 0.0);
  EXPECT_DOUBLE_EQ(hi[sk::kFeedIndex], 0.5);
  EXPECT_DOUBLE_EQ(w[sk::kFeedIndex], 200.0);
  for (int i = 1; i < sk::kNumDof; ++i) {
    EXPECT_DOUBLE_EQ(lo[i], m.dh[i - 1].lower);
    EXPECT_DOUBLE_EQ(hi[i], m.dh[i - 1].upper);
    EXPECT_DOUBLE_EQ(w[i], 1.0);
  }
  sk::DofVector x = sk::DofVector::Zero();
  EXPECT_TRUE(m.withinLimits(x));
  EXPECT_EQ(m.limitViolation(x), 0.0);
  x[3] = m.dh[2].upper + 0.01;
  x[0] = -0.002;
  EXPECT_FALSE(m.withinLimits(x));
  EXPECT_NEAR(m.limitViolation(x), 0.01, 1e-15);
  x[3] = 0.0;
  EXPECT_NEAR(m.limitViolation(x), 0.002, 1e-15);
}

TEST(ArmModel, RpyIsUrdfFixedAxis) {
  const Eigen::Matrix3d r = sk::rpyToRotation(0.1, -0.2, 0.3);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX())).toRotationMatrix();
  EXPECT_TRUE(r.isApprox(expected, 1e-15));
}

TEST(ArmModel, MissingFileNamesPath) {
  try {
    sk::loadArmModel("/nonexistent/arm.yaml");
    ADD_FAILURE() << "no exception";
  } catch (const OptionsError& e) {
    EXPECT_EQ(e.kind(), OptionsErrorKind::kFile);
    EXPECT_EQ(e.file(), "/nonexistent/arm.yaml");
  }
}

TEST(ArmModel, InvalidYamlNamesKey) {
  const std::string y = shippedYaml();
  const std::string row3 = "{joint: snake_joint_4, alpha_deg:   90.0, a: 0.061, d: 0.0, theta_offset_deg: 0.0, "
                           "lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}";
  ASSERT_NE(y.find(row3), std::string::npos);
  constexpr OptionsErrorKind kMissing = OptionsErrorKind::kMissing;
  constexpr OptionsErrorKind kRange = OptionsErrorKind::kOutOfRange;
  constexpr OptionsErrorKind kType = OptionsErrorKind::kWrongType;
  // Missing keys at every level.
  expectError(replaced(y, "base_frame: snake_link_0", "xbase_frame: snake_link_0"), "arm.base_frame", kMissing);
  expectError(replaced(y, "    weight: 200.0", "    xweight: 200.0"), "arm.feed.weight", kMissing);
  expectError(replaced(y, row3,
                       "{joint: snake_joint_4, alpha_deg: 90.0, a: 0.061, d: 0.0, theta_offset_deg: 0.0, "
                       "upper_deg: 30.0, weight: 1.0}"),
              "arm.dh[3].lower_deg", kMissing);
  expectError(replaced(y, "tool: {xyz", "tool_: {xyz"), "arm.tool", kMissing);
  expectError(replaced(y, "drum_pitch: 0.006", "drum_pitchx: 0.006"), "cable_drive.drum_pitch", kMissing);
  expectError(replaced(y, "probe: {xyz: [0.072, 0.0, 0.0], rpy_deg", "probe: {xyz: [0.072, 0.0, 0.0], rpy"),
              "end_effector.probe.rpy_deg", kMissing);
  // Limits <= 0 / sign errors.
  expectError(replaced(y, row3, replaced(row3, "upper_deg: 30.0", "upper_deg: 0.0")), "arm.dh[3].upper_deg", kRange);
  expectError(replaced(y, row3, replaced(row3, "lower_deg: -30.0", "lower_deg: 5.0")), "arm.dh[3].lower_deg", kRange);
  expectError(replaced(y, "upper: 0.500", "upper: 0.0"), "arm.feed.upper", kRange);
  expectError(replaced(y, "hole_radius: 0.040", "hole_radius: -0.040"), "cable_drive.hole_radius", kRange);
  expectError(replaced(y, "hole_radius: 0.040", "hole_radius: 0.050"), "cable_drive.hole_radius", kRange);
  expectError(replaced(y, "slack_fraction: 0.3", "slack_fraction: 1.5"), "cable_drive.slack_fraction", kRange);
  expectError(replaced(y, row3, replaced(row3, "weight: 1.0", "weight: -1.0")), "arm.dh[3].weight", kRange);
  // NaN / inf / not a number.
  expectError(replaced(y, row3, replaced(row3, "a: 0.061", "a: .nan")), "arm.dh[3].a", kRange);
  expectError(replaced(y, "link_diameter: 0.090", "link_diameter: .inf"), "arm.link_diameter", kRange);
  expectError(replaced(y, "max_velocity: 0.05", "max_velocity: fast"), "arm.feed.max_velocity", kType);
  expectError(replaced(y, "gear_ratio: [25, 28", "gear_ratio: [25, .nan"), "cable_drive.gear_ratio[1]", kRange);
  expectError(replaced(y, "base_frame: snake_link_0", "base_frame: [snake_link_0]"), "arm.base_frame", kType);
  // Wrong counts.
  expectError(replaced(y, "    - " + row3 + "  # pitch\n", ""), "arm.dh", kRange);
  expectError(replaced(y, "gear_ratio: [25, 28, 28, 25, 16, 7, 4, 4]", "gear_ratio: [25, 28, 28, 25, 16, 7, 4]"),
              "cable_drive.gear_ratio", kRange);
  expectError(replaced(y, "mount: {xyz: [0.120, 0.0, 1.045]", "mount: {xyz: [0.120, 0.0]"), "arm.mount.xyz", kRange);
  // Not YAML at all / wrong structure: the file is named, no key.
  expectError("arm: [unclosed", "", OptionsErrorKind::kFile);
  expectError("42", "", kType);
  expectError("other: 1", "arm", kMissing);
}

TEST(ArmModel, UnknownKeysAreRefusedAtEveryLevel) {
  const std::string y = shippedYaml();
  constexpr OptionsErrorKind kUnknown = OptionsErrorKind::kUnknownKey;
  expectError(y + "\nextra_section: {a: 1}\n", "extra_section", kUnknown);
  expectError(replaced(y, "    weight: 200.0", "    weight: 200.0\n    wieght: 1.0"), "arm.feed.wieght", kUnknown);
  expectError(replaced(y, "weight: 1.0}  # pitch", "weight: 1.0, offset: 0}  # pitch"), "arm.dh[1].offset", kUnknown);
  expectError(replaced(y, "tool: {xyz: [0.114, 0.0, 0.0],", "tool: {xyz: [0.114, 0.0, 0.0], rpy: [0, 0, 0],"),
              "arm.tool.rpy", kUnknown);
  expectError(replaced(y, "slack_fraction: 0.3", "slack_fraction: 0.3\n  slack: 0.3"), "cable_drive.slack", kUnknown);
  // A typo of the optional disc_offset is not silently the default.
  expectError(replaced(y, "slack_fraction: 0.3", "slack_fraction: 0.3\n  disc_ofset: 0.015"), "cable_drive.disc_ofset",
              kUnknown);
}

TEST(ArmModel, DhRowMustBeMap) {
  const std::string y = shippedYaml();
  const std::string row0 = "{joint: snake_joint_1, alpha_deg:    0.0, a: 0.000, d: 0.0, theta_offset_deg: 0.0, "
                           "lower_deg: -30.0, upper_deg: 30.0, weight: 1.0}";
  expectError(replaced(y, row0, "5"), "arm.dh[0]", OptionsErrorKind::kWrongType);
}

TEST(ArmModel, JointNamesInDofOrder) {
  const sk::ArmModel m = sk::loadArmModel(SNAKE_ARM_YAML);
  const std::vector<std::string> names = m.jointNames();
  ASSERT_EQ(names.size(), static_cast<std::size_t>(sk::kNumDof));
  EXPECT_EQ(names[sk::kFeedIndex], m.feed.joint);
  for (int i = 0; i < sk::kNumJoints; ++i) EXPECT_EQ(names[i + 1], m.dh[i].joint);
}
