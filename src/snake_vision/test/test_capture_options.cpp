// The capture node's options (config/vision_capture.yaml) and its default viewpoints; the pipe rostest's options
// (test/config/vision_capture_pipe.yaml, test/config/vision_pipe.yaml).
#include <gtest/gtest.h>

#include <cmath>

#include "snake_common/options.h"
#include "snake_vision/capture_options.h"
#include "snake_vision/vision_options.h"

namespace {

using snake_vision::loadCaptureNodeOptionsFromString;

std::string shipped() {
  std::FILE* f = std::fopen(SNAKE_VISION_CAPTURE_CONFIG, "rb");
  EXPECT_NE(f, nullptr);
  std::string s;
  char buf[4096];
  std::size_t n;
  while (f && (n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  if (f) std::fclose(f);
  return s;
}

TEST(CaptureOptions, PipeTestFilesLoad) {
  const snake_vision::CaptureNodeOptions o =
      snake_vision::loadCaptureNodeOptions(SNAKE_VISION_TEST_DATA "/../config/vision_capture_pipe.yaml");
  EXPECT_NEAR(o.part_model.region.centre.x(), 1.666, 1e-9);
  EXPECT_NEAR(o.part_model.region.line_direction.z(), 1.0, 1e-9);
  const snake_vision::VisionOptions v =
      snake_vision::loadVisionOptions(SNAKE_VISION_TEST_DATA "/../config/vision_pipe.yaml");
  EXPECT_EQ(v.surface.base, snake_vision::BaseShape::kCylinder);
  EXPECT_NEAR(v.surface.axis_hint.y(), 1.0, 1e-9);
}

TEST(CaptureOptions, ShippedFileLoads) {
  const snake_vision::CaptureNodeOptions o = snake_vision::loadCaptureNodeOptions(SNAKE_VISION_CAPTURE_CONFIG);
  EXPECT_EQ(o.world_frame, "odom");
  EXPECT_EQ(o.tool_frame, "tool0");
  EXPECT_EQ(o.move_action, "arm_motion/move_tool");
  EXPECT_GE(o.frames_per_view, 1);
  EXPECT_TRUE(o.part_model.enabled);
  EXPECT_EQ(o.part_model.specimen_frame, "specimen");
  EXPECT_NEAR(o.part_model.region.line_direction.norm(), 1.0, 1e-12);
}

TEST(CaptureOptions, BadKeysNamed) {
  const std::string text = shipped();
  auto expectError = [&](const std::string& from, const std::string& to, const std::string& key) {
    std::string t = text;
    const std::size_t at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    try {
      loadCaptureNodeOptionsFromString(t, "test.yaml");
      ADD_FAILURE() << "accepted " << to;
    } catch (const snake_common::OptionsError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expectError("distances: [0.48]", "distances: [0.8]", "capture.default_viewpoints.distances");
  expectError("frames_per_view: 3", "frames_per_view: 0", "capture.frames_per_view");
  expectError("world_frame: odom", "world_frame: /odom", "capture.world_frame");
  expectError("approach: [-0.968, 0.0, 0.25]", "approach: [0.0, 0.0, 0.0]", "capture.default_viewpoints.approach");
  expectError("mesh_step: 0.005", "mesh_step: 0.005\n    colour: red", "colour");
  expectError("specimen_frame: specimen", "specimen_frame: /specimen", "capture.part_model.specimen_frame");
  expectError("half_extents: [0.06, 0.19, 0.14]", "half_extents: [0.06, -0.19, 0.14]",
              "capture.part_model.box.half_extents");
}

TEST(CaptureOptions, LookAtIsAnOpticalFrameLevelWithUp) {
  const Eigen::Vector3d target(1.8, 0, 1), cam(1.35, 0.05, 1.1), up = Eigen::Vector3d::UnitZ();
  const Eigen::Isometry3d p = snake_vision::lookAt(cam, target, up);
  EXPECT_NEAR((p.linear().col(2) - (target - cam).normalized()).norm(), 0.0, 1e-12);  // z forward
  EXPECT_NEAR(p.linear().col(0).dot(up), 0.0, 1e-12);                                 // x level
  EXPECT_LT(p.linear().col(1).dot(up), 0.0);                                          // y down
  EXPECT_NEAR(p.linear().determinant(), 1.0, 1e-12);
  EXPECT_THROW(snake_vision::lookAt(target, target, up), std::invalid_argument);
}

TEST(CaptureOptions, DefaultViewpointsLookAtTheTargetFromTheirDistance) {
  snake_vision::DefaultViewpointOptions o;
  o.distances = {0.3, 0.6};
  o.angles = {10.0 * M_PI / 180};
  o.around = 4;
  const auto poses = snake_vision::defaultViewpoints(o);
  ASSERT_EQ(poses.size(), 10u);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Vector3d d = o.target - poses[i].translation();
    EXPECT_NEAR(d.norm(), i < 5 ? 0.3 : 0.6, 1e-9);
    EXPECT_NEAR(poses[i].linear().col(2).dot(d.normalized()), 1.0, 1e-9);
    const double off = std::acos(std::clamp(-d.normalized().dot(o.approach), -1.0, 1.0));
    EXPECT_NEAR(off, i % 5 == 0 ? 0.0 : 10.0 * M_PI / 180, 1e-9);
  }
}

}  // namespace
