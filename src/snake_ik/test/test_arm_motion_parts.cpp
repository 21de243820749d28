// arm_motion's options file and the conversions / checks of motion_conversions.h (no ROS master).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <snake_common/options.h>

#include "snake_ik/arm_motion_options.h"
#include "snake_ik/motion_conversions.h"
#include "snake_kinematics/kinematics.h"
#include "snake_kinematics/spine.h"

namespace sk = snake_kinematics;

TEST(ArmMotionOptions, ShippedFileLoads) {
  const snake_ik::ArmMotionOptions o = snake_ik::loadArmMotionOptions(SNAKE_ARM_MOTION_YAML);
  EXPECT_EQ(o.default_solver, "hybrid");
  EXPECT_EQ(o.world_frame, "odom");
  EXPECT_NEAR(o.move.joint_step, M_PI / 180.0, 1e-12);
  EXPECT_GE(o.world.point_stride, 1);
  ASSERT_FALSE(o.world.capture_views.empty());  // the start pose alone does not see the wall (camera too close)
  for (const snake_ik::CaptureView& v : o.world.capture_views) EXPECT_EQ(v.joints.size(), 16u) << v.name;
  EXPECT_GT(o.move.max_check_step, 0.0);
}

TEST(ArmMotionOptions, BadValuesAreNamed) {
  const std::string good =
      "arm_motion:\n  default_solver: hybrid\n  world_frame: odom\n  mount_frame: arm_mount\n  tf_timeout_s: 0.5\n"
      "  joint_state_timeout_s: 1.0\n  spine_rate_hz: 2.0\n  world: {camera_topic: c, point_stride: 4,"
      " max_point_range_m: 1.0, capture_timeout_s: 5.0, auto_capture: false, auto_capture_period_s: 5.0, "
      "publish_period_s: 1.0, capture_at_current: true, capture_settle_s: 1.0, capture_speed_scale: 1.0,"
      " capture_views: [{name: v, feed_m: 0.0, joints_deg: [0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1]}]}\n"
      "  move: {driver_action: a, halt_service: h, init_service: i, server_wait_s: 5.0, joint_step_deg: 1.0,"
      " goal_time_tolerance_s: 2.0, feedback_rate_hz: 10.0, reenable_after_halt: true, max_check_step_m: 0.005}\n"
      "  tool_path: {step_m: 0.002, max_joint_step_deg: 3.0, samples_per_piece: 4}\n";
  EXPECT_NO_THROW(snake_ik::parseArmMotionOptions(good));
  try {
    snake_ik::parseArmMotionOptions(
        std::string(good).replace(good.find("default_solver: hybrid"), 22, "default_solver: magic"));
    FAIL() << "unknown solver accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("default_solver"), std::string::npos) << e.what();
  }
  try {
    snake_ik::parseArmMotionOptions(good + "  extra_key: 1\n");
    FAIL() << "unknown key accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("extra_key"), std::string::npos) << e.what();
  }
  try {
    snake_ik::parseArmMotionOptions(std::string(good).replace(good.find("point_stride: 4"), 15, "point_stride: 0"));
    FAIL() << "stride 0 accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("world.point_stride"), std::string::npos) << e.what();
  }
  try {
    snake_ik::parseArmMotionOptions(std::string(good).replace(good.find("0, 1, 0, 1]"), 11, "0, 1]"));
    FAIL() << "a view of 14 joints accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("joints_deg"), std::string::npos) << e.what();
  }
  try {
    std::string none =
        std::string(good).replace(good.find("capture_at_current: true"), 24, "capture_at_current: false");
    snake_ik::parseArmMotionOptions(none.replace(none.find("capture_views: [{"), 17, "capture_views: [], x: [{"));
    FAIL() << "a capture without any view accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("capture_views"), std::string::npos) << e.what();
  }
}

TEST(MotionConversions, PoseCheckNamesTheField) {
  geometry_msgs::Pose p;
  p.orientation.w = 1.0;
  EXPECT_EQ(snake_ik::checkPose(p, "target.pose"), "");
  p.position.y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(snake_ik::checkPose(p, "target.pose"), "target.pose.position: not finite");
  p.position.y = 0.0;
  p.orientation.w = 0.0;
  EXPECT_EQ(snake_ik::checkPose(p, "target.pose"), "target.pose.orientation: zero quaternion");
  p.orientation.w = std::numeric_limits<double>::infinity();
  EXPECT_EQ(snake_ik::checkPose(p, "target.pose"), "target.pose.orientation: not finite");
}

TEST(MotionConversions, ReachOfTheStraightArm) {
  const sk::ArmModel model = sk::loadArmModel(SNAKE_ARM_YAML);
  sk::DofVector x = sk::DofVector::Zero();
  const Eigen::Vector3d tool = sk::forwardKinematics(model, x).translation();
  EXPECT_LT(snake_ik::outOfReach(model, tool), 1e-9);
  const Eigen::Vector3d beyond = tool + Eigen::Vector3d(model.feed.upper + 0.3, 0.0, 0.0);
  EXPECT_NEAR(snake_ik::outOfReach(model, beyond), 0.3, 1e-9);
  EXPECT_NEAR(snake_ik::outOfReach(model, Eigen::Vector3d(0.0, 5.0, 0.0)), 5.0 - tool.norm(), 0.05);
}

TEST(MotionConversions, SpineMessageAndMarkers) {
  const sk::ArmModel model = sk::loadArmModel(SNAKE_ARM_YAML);
  const sk::CubicBSpline spine = sk::spineFromConfiguration(model, sk::DofVector::Zero());
  std_msgs::Header h;
  h.frame_id = "arm_mount";
  const snake_msgs::Spine msg = snake_ik::toSpineMsg(spine, 1000, h);
  EXPECT_EQ(msg.control_points.size(), spine.controlPoints().size());
  EXPECT_EQ(msg.knots.size(), msg.control_points.size() + 4);
  EXPECT_EQ(msg.committed, msg.control_points.size());
  const auto markers =
      snake_ik::spineMarkers(spine, 0.5 * (spine.minParameter() + spine.maxParameter()), h, "s", {1.0f, 0.0f, 0.0f});
  ASSERT_EQ(markers.markers.size(), 3u);
  EXPECT_GT(markers.markers[0].points.size(), 2u);
  EXPECT_GT(markers.markers[1].points.size(), 2u);
}

TEST(MotionConversions, CloudRoundTripDropsNaNAndStrides) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 10; ++i) pts.emplace_back(i, 2.0 * i, 3.0);
  pts[3].x() = std::numeric_limits<double>::quiet_NaN();
  std_msgs::Header h;
  h.frame_id = "camera";
  const sensor_msgs::PointCloud2 cloud = snake_ik::toCloud(pts, h);
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
  shift.translation() = Eigen::Vector3d(0, 0, 1);
  const auto back = snake_ik::fromCloud(cloud, 1, shift);
  ASSERT_EQ(back.size(), 9u);
  EXPECT_NEAR(back[3].x(), 4.0, 1e-6);
  EXPECT_NEAR(back[0].z(), 4.0, 1e-6);
  EXPECT_EQ(snake_ik::fromCloud(cloud, 2, shift).size(), 5u);
}

TEST(MotionConversions, JointInterpolationStep) {
  sk::DofVector a = sk::DofVector::Zero(), b = sk::DofVector::Zero();
  b[3] = 0.1;
  b[0] = 0.005;
  const auto w = snake_ik::interpolateJoints(a, b, 0.01);
  EXPECT_EQ(w.size(), 11u);
  EXPECT_TRUE(w.back().isApprox(b));
}

TEST(MotionConversions, ToolPathLineWithinHalfAMillimetre) {
  // A straight 100 mm tip line solved by a perfect IK callback (the pseudo-inverse would do; here an exact one is
  // replaced by the seed shifted along the feed): the path is the feed axis, so the deviation is the Hermite's.
  const sk::ArmModel model = sk::loadArmModel(SNAKE_ARM_YAML);
  const sk::DofVector seed = sk::DofVector::Zero();
  const sk::Pose t0 = sk::forwardKinematics(model, seed);
  std::vector<sk::Pose> tips;
  for (int i = 0; i <= 10; ++i) {
    sk::Pose p = t0;
    p.translation().x() += 0.01 * i;
    tips.push_back(p);
  }
  const auto ik = [&](const sk::Pose& target, const sk::DofVector& s, sk::DofVector* sol, std::string*) {
    *sol = s;
    (*sol)[0] = target.translation().x() - t0.translation().x();
    return true;
  };
  const snake_ik::ToolPathPlan plan =
      snake_ik::planToolPath(model, tips, sk::Pose::Identity(), seed, 0.002, 3.0 * M_PI / 180.0, ik);
  ASSERT_EQ(plan.error_code, 0) << plan.message;
  EXPECT_EQ(plan.point_config.size(), tips.size());
  const auto traj = snake_motion_planning::parameterize(model, plan.configurations);
  EXPECT_LT(snake_ik::pathDeviation(model, traj, sk::Pose::Identity(), plan.desired, 4), 1e-6);
  // A jump: the callback flips a joint at point 5.
  const auto jumpy = [&](const sk::Pose& target, const sk::DofVector& s, sk::DofVector* sol, std::string* why) {
    ik(target, s, sol, why);
    if (target.translation().x() > t0.translation().x() + 0.045) (*sol)[5] = 0.3;
    return true;
  };
  const snake_ik::ToolPathPlan bad =
      snake_ik::planToolPath(model, tips, sk::Pose::Identity(), seed, 0.002, 3.0 * M_PI / 180.0, jumpy);
  EXPECT_EQ(bad.error_code, 3);
  EXPECT_EQ(bad.failed_point, 5);
  EXPECT_NE(bad.message.find("joint jump"), std::string::npos) << bad.message;
}
