// rostest of sim_arm_plant (test/plant/sim_arm_plant.test): the true arm is published under sim/ at the plant rate,
// off the nominal arm by the plant's errors, and follows the motors of the in-process emulator on the bus; a true
// feed past its limit is counted on sim/limit_violations.
#include <snake_can/brake.h>
#include <snake_can/can_bus.h>
#include <snake_can/rmd.h>

#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/UInt64.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>

namespace {

struct Recorder {
  std::mutex mutex;
  sensor_msgs::JointState joints;
  geometry_msgs::PoseStamped tool;
  int joint_messages = 0;
  int tool_messages = 0;
  std::uint64_t limit_violations = 0;  ///< sim/limit_violations (latched)
};

bool spinUntil(const std::function<bool()>& done, double timeout_s, snake_can::CanBus* bus = nullptr) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    if (bus) {  // keep our receive queue empty
      snake_can::Frame f;
      while (bus->read(f, std::chrono::nanoseconds(0)) == snake_can::CanStatus::kOk) {
      }
    }
    if (done()) return true;
    ros::WallDuration(0.005).sleep();
  }
  return false;
}

TEST(SimArmPlantNode, PublishesTheTrueArmAndFollowsTheMotors) {
  ros::NodeHandle nh;
  Recorder rec;
  ros::Subscriber js = nh.subscribe<sensor_msgs::JointState>("sim/joint_states", 100, [&rec](const auto& m) {
    std::lock_guard<std::mutex> lock(rec.mutex);
    rec.joints = *m;
    ++rec.joint_messages;
  });
  ros::Subscriber tp = nh.subscribe<geometry_msgs::PoseStamped>("sim/tool_pose", 100, [&rec](const auto& m) {
    std::lock_guard<std::mutex> lock(rec.mutex);
    rec.tool = *m;
    ++rec.tool_messages;
  });
  ros::Subscriber lv = nh.subscribe<std_msgs::UInt64>("sim/limit_violations", 10, [&rec](const auto& m) {
    std::lock_guard<std::mutex> lock(rec.mutex);
    rec.limit_violations = m->data;
  });
  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener tf_listener(tf_buffer);
  ASSERT_TRUE(spinUntil([&] { return rec.joint_messages > 0 && rec.tool_messages > 0; }, 20.0));

  // Rate: about 100 Hz.
  const int before = rec.joint_messages;
  spinUntil([] { return false; }, 1.0);
  const int per_second = rec.joint_messages - before;
  EXPECT_GE(per_second, 70);
  EXPECT_LE(per_second, 130);

  ASSERT_EQ(rec.joints.name.size(), 17u);
  EXPECT_EQ(rec.joints.name[0], "feed_joint");
  EXPECT_EQ(rec.joints.name[16], "snake_joint_16");
  EXPECT_EQ(rec.tool.header.frame_id, "arm_mount");
  // The straight arm at feed 0: nominal tip at x = 8 * 61 + 7 * 89 + 114 mm, off by the plant's errors.
  const double nominal_x = 8 * 0.061 + 7 * 0.089 + 0.114;
  const geometry_msgs::Point p = rec.tool.pose.position;  // a copy: the callbacks keep updating rec
  const double error = std::sqrt(std::pow(p.x - nominal_x, 2) + p.y * p.y + p.z * p.z);
  EXPECT_GT(error, 0.002);
  EXPECT_LT(error, 0.060);
  EXPECT_LT(p.z, 0.0);  // the arm sags

  geometry_msgs::TransformStamped t;
  ASSERT_NO_THROW(t = tf_buffer.lookupTransform("arm_mount", "sim/tool0", ros::Time(0), ros::Duration(2.0)));
  EXPECT_NEAR(t.transform.translation.x, p.x, 0.005);
  EXPECT_NO_THROW(tf_buffer.lookupTransform("arm_mount", "sim/camera_depth_optical_frame", ros::Time(0),
                                            ros::Duration(2.0)));

  // Release the feed brake and turn the feed motor one revolution: the true feed follows (0.02 m per revolution).
  std::string uri;
  ASSERT_TRUE(ros::param::get("~bus_uri", uri));
  std::unique_ptr<snake_can::CanBus> bus = snake_can::openCanBus(uri);
  snake_can::brake::Request release;
  release.command = snake_can::brake::Command::kSet;
  release.engage_mask = snake_can::brake::kAllBrakes & ~snake_can::brake::bit(25);
  release.sequence = 1;
  bus->write(snake_can::brake::encodeRequest(release));
  spinUntil([] { return false; }, 0.2, bus.get());
  bus->write(snake_can::rmd::encodeRequest(snake_can::rmd::positionAbsolute(25, 2.0 * M_PI, 4.0 * M_PI)));
  const bool fed = spinUntil(
      [&] {
        std::lock_guard<std::mutex> lock(rec.mutex);
        return std::fabs(rec.joints.position[0] - 0.020) < 1e-4;
      },
      5.0, bus.get());
  EXPECT_TRUE(fed) << "feed " << rec.joints.position[0];
  EXPECT_GT(rec.tool.pose.position.x, p.x + 0.019);
  EXPECT_EQ(rec.limit_violations, 0u) << "the true arm left its limits inside them";

  // Past the feed's lower limit (0 m) by more than the 2 mm allowance: the plant counts the true states there.
  bus->write(snake_can::rmd::encodeRequest(snake_can::rmd::positionAbsolute(25, -0.5 * M_PI, 4.0 * M_PI)));
  const bool counted = spinUntil(
      [&] {
        std::lock_guard<std::mutex> lock(rec.mutex);
        return rec.limit_violations > 0;
      },
      5.0, bus.get());
  EXPECT_TRUE(counted) << "feed " << rec.joints.position[0] << " m and no violation counted";
  EXPECT_LT(rec.joints.position[0], -0.002);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_plant_node");
  return RUN_ALL_TESTS();
}
