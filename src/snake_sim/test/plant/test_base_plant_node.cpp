// rostest of sim_base_plant (test/plant/sim_base_plant.test): the test serves the base's CAN bus in process, sends
// 0xA2 speed commands to the wheel drives (ids 1 and 2) for 2 s, and checks that the true base pose, published only
// under sim/, moved by v t within the slip noise.
#include <snake_can/can_bus.h>
#include <snake_can/rmd.h>
#include <snake_sim/can/sim_bus_server.h>

#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <string>

namespace {

constexpr double kWheelRadius = 0.085;  // config/sim_base_plant.yaml (= config/base.yaml)
constexpr double kGearRatio = 10.0;

struct Recorder {
  geometry_msgs::PoseStamped pose;
  int messages = 0;
};

// Spins, and keeps our receive queue empty (the motors answer every command).
bool spinUntil(const std::function<bool()>& done, double timeout_s, snake_can::CanBus* bus = nullptr) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    if (bus) {
      snake_can::Frame f;
      while (bus->read(f, std::chrono::nanoseconds(0)) == snake_can::CanStatus::kOk) {
      }
    }
    if (done()) return true;
    ros::WallDuration(0.002).sleep();
  }
  return false;
}

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

TEST(SimBasePlantNode, SpeedCommandsDriveTheTrueBase) {
  std::string socket;
  ASSERT_TRUE(ros::param::get("~socket", socket));
  snake_sim::can::SimBusOptions bus_options;
  bus_options.socket_path = socket;
  snake_sim::can::SimBusServer server(bus_options);
  server.start();

  ros::NodeHandle nh;
  Recorder rec;
  ros::Subscriber sub = nh.subscribe<geometry_msgs::PoseStamped>("sim/base_pose", 100, [&rec](const auto& m) {
    rec.pose = *m;
    ++rec.messages;
  });
  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener tf_listener(tf_buffer);
  ASSERT_TRUE(spinUntil([&] { return rec.messages > 0; }, 20.0)) << "no sim/base_pose";

  // Rate: about 100 Hz; at rest at the odom origin.
  const int before = rec.messages;
  spinUntil([] { return false; }, 1.0);
  const int per_second = rec.messages - before;
  EXPECT_GE(per_second, 70);
  EXPECT_LE(per_second, 130);
  EXPECT_EQ(rec.pose.header.frame_id, "odom");
  EXPECT_NEAR(rec.pose.pose.position.x, 0.0, 1e-9);
  EXPECT_NEAR(rec.pose.pose.position.y, 0.0, 1e-9);
  geometry_msgs::TransformStamped t;
  ASSERT_NO_THROW(t = tf_buffer.lookupTransform("odom", "sim/base_link", ros::Time(0), ros::Duration(2.0)));

  // Forward at v = r * wheel: the left drive is mirrored, so its motor turns the other way.
  std::unique_ptr<snake_can::CanBus> bus = snake_can::openCanBus(server.uri());
  const double wheel = 5.0;  // rad/s
  const double v = kWheelRadius * wheel;
  const double duration = 2.0;
  namespace rmd = snake_can::rmd;
  bus->write(rmd::encodeRequest(rmd::speedControl(1, -wheel * kGearRatio)));
  bus->write(rmd::encodeRequest(rmd::speedControl(2, wheel * kGearRatio)));
  const ros::WallTime started = ros::WallTime::now();
  spinUntil([&] { return ros::WallTime::now() - started > ros::WallDuration(duration / 2); }, duration, bus.get());
  const double x_mid = rec.pose.pose.position.x;
  EXPECT_GT(x_mid, 0.2 * v * duration);  // moving forwards (+x), not backwards or turning
  spinUntil([&] { return ros::WallTime::now() - started > ros::WallDuration(duration); }, duration, bus.get());
  bus->write(rmd::encodeRequest(rmd::speedControl(1, 0.0)));
  bus->write(rmd::encodeRequest(rmd::speedControl(2, 0.0)));
  const double sent = (ros::WallTime::now() - started).toSec();

  // Wait until the base stands still (the ramps up and down are symmetric, so the distance is v * sent).
  double last_x = -1.0;
  int still = 0;
  spinUntil(
      [&] {
        const double x = rec.pose.pose.position.x;
        still = std::fabs(x - last_x) < 1e-9 ? still + 1 : 0;
        last_x = x;
        return still > 50;
      },
      5.0, bus.get());
  const geometry_msgs::Pose p = rec.pose.pose;
  const double yaw = yawOf(p.orientation);
  std::printf("[ figures  ] commanded %.3f m (%.3f m/s for %.3f s): true x %.4f m, y %.4f m, yaw %.4f rad\n", v * sent,
              v, sent, p.position.x, p.position.y, yaw);
  // Within the slip noise (2 % per wheel, 10 ms correlation: ~0.2 % on the mean over 2 s) and the timing of the
  // two stop frames.
  EXPECT_NEAR(p.position.x, v * sent, 0.03 * v * sent + 0.01);
  EXPECT_LT(std::fabs(p.position.y), 0.03);
  EXPECT_LT(std::fabs(yaw), 0.05);
  ASSERT_NO_THROW(t = tf_buffer.lookupTransform("odom", "sim/base_link", ros::Time(0), ros::Duration(2.0)));
  EXPECT_NEAR(t.transform.translation.x, p.position.x, 1e-6);

  // Turn in place: both motors the same way turns the base counter-clockwise at r (wr - wl) / separation.
  const double yaw0 = yaw;
  const double omega = kWheelRadius * 2.0 * 2.0 / 0.420;  // wheel 2 rad/s each way: 0.81 rad/s
  bus->write(rmd::encodeRequest(rmd::speedControl(1, 2.0 * kGearRatio)));
  bus->write(rmd::encodeRequest(rmd::speedControl(2, 2.0 * kGearRatio)));
  const ros::WallTime turn = ros::WallTime::now();
  spinUntil([&] { return ros::WallTime::now() - turn > ros::WallDuration(1.0); }, 2.0, bus.get());
  bus->write(rmd::encodeRequest(rmd::speedControl(1, 0.0)));
  bus->write(rmd::encodeRequest(rmd::speedControl(2, 0.0)));
  const double turned_for = (ros::WallTime::now() - turn).toSec();
  spinUntil([] { return false; }, 1.0, bus.get());
  const double turned = yawOf(rec.pose.pose.orientation) - yaw0;
  EXPECT_NEAR(turned, omega * turned_for, 0.05 * omega * turned_for + 0.02);
  EXPECT_NEAR(rec.pose.pose.position.x, p.position.x, 0.02);  // turning in place (up to the lateral slip)

  server.stop();
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_base_plant_node");
  return RUN_ALL_TESTS();
}
