// The servo's correction model: a simulated arm whose true tool pose is a smooth function of the commanded pose
// (a common 20 mm / 1 deg error plus a part that grows with the distance from a reference, like sag and stretch)
// is measured at the standoff of a target; the corrected command lands the tool at the standoff within tolerance in
// a few iterations, and the same correction carried to contact and along a 100 mm line keeps the error small while
// open loop it is 20 mm; a wild measurement is refused and the last good correction kept; options from YAML.
#include <gtest/gtest.h>

#include <cstdio>

#include "snake_vision/registration.h"
#include "snake_vision/servo_correction.h"
#include "snake_vision/servo_node_options.h"
#include "test_geometry.h"

namespace snake_vision {
namespace {

using test::pose;

// A world-side error that moves the point @p at by (x, y, z) and turns about it by (rx, ry, rz).
Eigen::Isometry3d about(const Eigen::Vector3d& at, double x, double y, double z, double rx, double ry, double rz) {
  return Eigen::Translation3d(at) * pose(x, y, z, rx, ry, rz) * Eigen::Translation3d(-at);
}

// The true pose of the tool when its FK pose is @p fk: a common error (turning about the arm's mount at x = 1.0 m,
// like an offset of its proximal joints: about 20 mm at the tool) and a part growing with the distance of the tool
// from x = 1.3 m (the arm sagging farther out: 2 mm and 0.11 deg per 0.1 m).
Eigen::Isometry3d plant(const Eigen::Isometry3d& fk) {
  const double reach = fk.translation().x() - 1.3;
  return about(fk.translation(), 0.0, 0.0, -0.02 * reach, 0.0, 0.02 * reach, 0.0) *
         about(Eigen::Vector3d(1.0, 0.0, 1.0), 0.012, -0.010, -0.012, 0.01, -0.012, 0.008) * fk;
}

// The probe at a target on a plate facing -x at x = 1.8 (probe z along world +x, into the plate).
Eigen::Isometry3d target(double y, double z) {
  return pose(1.8, y, z, 0, 0, 0) * pose(0, 0, 0, 0, M_PI / 2, 0) * pose(0, 0, 0, 0, 0, M_PI / 2);
}

TEST(ServoCorrection, StandoffAlongTheTargetsZ) {
  const Eigen::Isometry3d t = target(0.02, 1.0);
  const Eigen::Isometry3d s = standoffPose(t, 0.2);
  EXPECT_NEAR(s.translation().x(), 1.6, 1e-12);
  EXPECT_NEAR(s.translation().y(), 0.02, 1e-12);
  EXPECT_TRUE(s.rotation().isApprox(t.rotation()));
}

TEST(ServoCorrection, ConvergesAtTheStandoffAndCarriesToContactAndAlongALine) {
  const ServoOptions o;
  double worst_contact = 0.0, worst_line = 0.0, worst_open = 1e9, worst_angle = 0.0;
  int worst_iterations = 0;
  for (double y : {-0.04, 0.0, 0.04}) {
    const Eigen::Isometry3d t = target(y, 1.0);
    const Eigen::Isometry3d s = standoffPose(t, o.standoff);
    ArmCorrection c;
    EXPECT_FALSE(c.valid());
    EXPECT_TRUE(c.command(s).isApprox(s));
    int it = 0;
    double err = 1.0, ang = 1.0;
    Eigen::Isometry3d cmd = s;
    while (it < o.max_iterations) {
      ++it;
      const Eigen::Isometry3d measured = plant(cmd);  // camera tracking x hand-eye, exact here
      const auto e = poseDifference(measured, s);
      err = e.first;
      ang = e.second;
      if (err <= o.tolerance && ang <= o.angle_tolerance) break;
      std::string why;
      ASSERT_TRUE(c.update(cmd, measured, o.gain, o.max_translation, o.max_angle, &why)) << why;
      cmd = c.command(s);
    }
    worst_iterations = std::max(worst_iterations, it);
    EXPECT_LE(err, o.tolerance);
    // Contact: the same correction 0.2 m farther.
    const auto contact = poseDifference(plant(c.command(t)), t);
    const auto open = poseDifference(plant(t), t);
    worst_contact = std::max(worst_contact, contact.first);
    worst_angle = std::max(worst_angle, contact.second);
    worst_open = std::min(worst_open, open.first);
    // A 100 mm line along y from the target.
    std::vector<Eigen::Isometry3d> line;
    for (int k = 0; k <= 10; ++k) line.push_back(target(y + 0.01 * k, 1.0));
    const auto cmds = c.command(line);
    ASSERT_EQ(cmds.size(), line.size());
    for (std::size_t k = 0; k < line.size(); ++k)
      worst_line = std::max(worst_line, poseDifference(plant(cmds[k]), line[k]).first);
  }
  std::printf("iterations %d, contact %.2f mm / %.3f deg, line %.2f mm, open loop >= %.1f mm\n", worst_iterations,
              worst_contact * 1e3, worst_angle * 180 / M_PI, worst_line * 1e3, worst_open * 1e3);
  EXPECT_LE(worst_iterations, 3);
  EXPECT_GT(worst_open, 0.015);
  // The error grows by 0.2 m x 2 % between the standoff and contact: 4 mm of the growing part; the correction leaves
  // that and no more (the servo's figure in the simulator says how much the real arm's error changes).
  EXPECT_LT(worst_contact, 0.0045);
  EXPECT_LT(worst_line, 0.0045);
}

TEST(ServoCorrection, ExactForAConstantError) {
  ArmCorrection c;
  const Eigen::Isometry3d fk = standoffPose(target(0.0, 1.0), 0.2);
  const Eigen::Isometry3d error = about(fk.translation(), 0.015, -0.01, 0.008, 0.01, 0.02, -0.01);
  ASSERT_TRUE(c.update(fk, error * fk, 1.0, 0.05, 0.14));
  EXPECT_EQ(c.measurements(), 1);
  const Eigen::Isometry3d t = target(0.03, 1.02);
  EXPECT_LT(poseDifference(error * c.command(t), t).first, 1e-9);
  EXPECT_TRUE(c.predict(fk).isApprox(error * fk));
  EXPECT_NEAR(c.translationAt(fk.translation()), (error * fk.translation() - fk.translation()).norm(), 1e-12);
  EXPECT_GT(c.angle(), 0.0);
}

TEST(ServoCorrection, WildMeasurementRefusedLastGoodKept) {
  const Eigen::Isometry3d fk = standoffPose(target(0.0, 1.0), 0.2);
  ArmCorrection c;
  ASSERT_TRUE(c.update(fk, pose(0.01, 0, 0, 0, 0, 0) * fk, 1.0, 0.05, 0.14));
  const Eigen::Isometry3d kept = c.error();
  std::string why;
  EXPECT_FALSE(c.update(fk, pose(0.08, 0, 0, 0, 0, 0) * fk, 1.0, 0.05, 0.14, &why));
  EXPECT_NE(why.find("exceeds the limit"), std::string::npos) << why;
  EXPECT_FALSE(c.update(fk, pose(0, 0, 0, 0.3, 0, 0) * fk, 1.0, 0.05, 0.14));
  EXPECT_TRUE(c.error().isApprox(kept));
  EXPECT_EQ(c.measurements(), 1);
  // A gain of 0.5 goes half way (at the tool point).
  ASSERT_TRUE(c.update(fk, pose(0.03, 0, 0, 0, 0, 0) * fk, 0.5, 0.05, 0.14));
  EXPECT_NEAR(c.translationAt(fk.translation()), 0.02, 1e-9);
  c.reset();
  EXPECT_FALSE(c.valid());
}

TEST(ServoCorrection, OptionsFromYaml) {
  const auto root = snake_common::OptionsReader::fromString(
      "servo: {standoff: 0.22, tolerance: 0.001, angle_tolerance_deg: 0.5, max_iterations: 4}", "s.yaml");
  const ServoOptions o = loadServoOptions(root.map("servo"));
  root.finish();
  EXPECT_DOUBLE_EQ(o.standoff, 0.22);
  EXPECT_EQ(o.max_iterations, 4);
  EXPECT_NEAR(o.angle_tolerance, 0.5 * M_PI / 180, 1e-12);
  const auto bad = snake_common::OptionsReader::fromString("servo: {max_iterations: 0}", "b.yaml");
  EXPECT_THROW(loadServoOptions(bad.map("servo")), snake_common::OptionsError);
}

TEST(ServoNodeOptions, ShippedFileLoads) {
  const ServoNodeOptions o = loadServoNodeOptions(SNAKE_VISION_SERVO_CONFIG);
  EXPECT_EQ(o.world_frame, "odom");
  EXPECT_EQ(o.model_topic, "capture/merged_cloud");
  EXPECT_NEAR(o.tracker.max_jump_angle, 8.0 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(o.tracker.max_jump_translation, 0.05);
  EXPECT_DOUBLE_EQ(o.tracker.min_range, 0.25);
  EXPECT_GE(o.servo.standoff, 0.15);
  EXPECT_LE(o.servo.max_iterations, 3);
  try {
    loadServoNodeOptionsFromString("visual_servo: {world_frame: odom}", "bad.yaml");
    FAIL() << "missing keys accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace snake_vision
