#include <cmath>

#include <gtest/gtest.h>
#include <snake_msgs/IkStatus.h>

#include "snake_ik/conversions.h"

namespace sk = snake_kinematics;

TEST(Conversions, StatusesMapOntoIkStatusMsg) {
  EXPECT_EQ(snake_ik::toMsgStatus(sk::IkStatus::kSuccess), snake_msgs::IkStatus::SUCCESS);
  EXPECT_EQ(snake_ik::toMsgStatus(sk::IkStatus::kMaxIterations), snake_msgs::IkStatus::MAX_ITERATIONS);
  EXPECT_EQ(snake_ik::toMsgStatus(sk::IkStatus::kTimeout), snake_msgs::IkStatus::TIMEOUT);
  EXPECT_EQ(snake_ik::toMsgStatus(sk::IkStatus::kNoProgress), snake_msgs::IkStatus::NO_PROGRESS);
  EXPECT_EQ(snake_ik::toMsgStatus(sk::IkStatus::kInvalidInput), snake_msgs::IkStatus::INVALID_INPUT);
  EXPECT_EQ(snake_ik::toMsgStatus(sk::FtlStatus::kSuccess), snake_msgs::IkStatus::SUCCESS);
  EXPECT_EQ(snake_ik::toMsgStatus(sk::FtlStatus::kMaxIterations), snake_msgs::IkStatus::MAX_ITERATIONS);
  EXPECT_EQ(snake_ik::toMsgStatus(sk::FtlStatus::kFeedLimit), snake_msgs::IkStatus::UNREACHABLE);
  EXPECT_EQ(snake_ik::toMsgStatus(sk::FtlStatus::kSpineEnd), snake_msgs::IkStatus::UNREACHABLE);
  EXPECT_EQ(snake_ik::toMsgStatus(sk::FtlStatus::kInvalidInput), snake_msgs::IkStatus::INVALID_INPUT);
  EXPECT_STREQ(snake_ik::msgStatusName(snake_msgs::IkStatus::UNREACHABLE), "UNREACHABLE");
  EXPECT_STREQ(snake_ik::msgStatusName(200), "UNKNOWN");
}

TEST(Conversions, PoseRoundTrip) {
  sk::Pose p = sk::Pose::Identity();
  p.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  p.translation() << 0.1, -0.2, 0.3;
  const sk::Pose back = snake_ik::fromMsg(snake_ik::toMsg(p));
  EXPECT_TRUE(back.isApprox(p, 1e-12));
  geometry_msgs::Pose unnormalised = snake_ik::toMsg(p);
  unnormalised.orientation.w *= 2;
  unnormalised.orientation.x *= 2;
  unnormalised.orientation.y *= 2;
  unnormalised.orientation.z *= 2;
  EXPECT_TRUE(snake_ik::fromMsg(unnormalised).isApprox(p, 1e-12));
  geometry_msgs::Pose zero;
  zero.orientation.w = 0;
  EXPECT_FALSE(snake_ik::fromMsg(zero).matrix().allFinite());
}

TEST(Conversions, JointStateByName) {
  const sk::ArmModel model = sk::loadArmModel(SNAKE_ARM_YAML);
  sk::DofVector x;
  for (int i = 0; i < sk::kNumDof; ++i) x[i] = 0.01 * (i + 1);
  sensor_msgs::JointState js = snake_ik::toJointState(x, model);
  ASSERT_EQ(js.name.size(), 17u);
  EXPECT_EQ(js.name[0], "feed_joint");
  EXPECT_EQ(js.name[16], "snake_joint_16");
  // Any order, extra joints ignored.
  std::swap(js.name[3], js.name[9]);
  std::swap(js.position[3], js.position[9]);
  js.name.push_back("left_wheel_joint");
  js.position.push_back(42.0);
  EXPECT_EQ(snake_ik::fromJointState(js, model), x);
  sensor_msgs::JointState missing = snake_ik::toJointState(x, model);
  missing.name.erase(missing.name.begin() + 5);
  missing.position.erase(missing.position.begin() + 5);
  try {
    snake_ik::fromJointState(missing, model);
    ADD_FAILURE() << "no exception";
  } catch (const snake_common::JointStateError& e) {
    EXPECT_NE(std::string(e.what()).find("snake_joint_5"), std::string::npos) << e.what();
  }
  sensor_msgs::JointState nan = snake_ik::toJointState(x, model);
  nan.position[2] = NAN;
  EXPECT_THROW(snake_ik::fromJointState(nan, model), snake_common::JointStateError);
  sensor_msgs::JointState twice = snake_ik::toJointState(x, model);
  twice.name[1] = "snake_joint_2";
  EXPECT_THROW(snake_ik::fromJointState(twice, model), snake_common::JointStateError);
}
