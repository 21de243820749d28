// ROS <-> core conversions of the nodes (no ROS master needed).
#include <cmath>
#include <limits>
#include <map>

#include <gtest/gtest.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include "snake_world/conversions.h"

namespace snake_world {
namespace {

OrganizedCloud smallCloud() {
  OrganizedCloud c;
  c.width = 3;
  c.height = 2;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  c.xyz = {0.1f, 0.2f, 0.5f,  nan,  nan,   nan,   -0.1f, 0.0f, 1.2345f,
           0.0f, 0.0f, 70.0f, 0.3f, -0.2f, 0.25f, 0.0f,  0.1f, 2.0f};
  return c;
}

TEST(Conversions, OrganisedPointCloud2) {
  sensor_msgs::PointCloud2 msg;
  toMsg(smallCloud(), "camera_depth_optical_frame", ros::Time(12.5), &msg);
  EXPECT_EQ(msg.header.frame_id, "camera_depth_optical_frame");
  EXPECT_EQ(msg.header.stamp, ros::Time(12.5));
  EXPECT_EQ(msg.width, 3u);
  EXPECT_EQ(msg.height, 2u);
  EXPECT_FALSE(msg.is_dense);
  EXPECT_EQ(msg.point_step, 12u);
  EXPECT_EQ(msg.row_step, 36u);
  sensor_msgs::PointCloud2ConstIterator<float> x(msg, "x"), y(msg, "y"), z(msg, "z");
  const OrganizedCloud c = smallCloud();
  for (int i = 0; i < 6; ++i, ++x, ++y, ++z) {
    if (std::isnan(c.xyz[3 * i])) {
      EXPECT_TRUE(std::isnan(*x));
      continue;
    }
    EXPECT_EQ(*x, c.xyz[3 * i]);
    EXPECT_EQ(*y, c.xyz[3 * i + 1]);
    EXPECT_EQ(*z, c.xyz[3 * i + 2]);
  }
}

TEST(Conversions, LaserScanFollowsRep117) {
  LidarOptions o;
  o.rate = 10.0;
  LidarScan scan;
  const float inf = std::numeric_limits<float>::infinity();
  scan.ranges = {1.5f, inf, -inf, std::numeric_limits<float>::quiet_NaN()};
  sensor_msgs::LaserScan msg;
  toMsg(scan, o, "laser", ros::Time(3.0), &msg);
  EXPECT_EQ(msg.header.frame_id, "laser");
  EXPECT_EQ(msg.header.stamp, ros::Time(3.0));
  EXPECT_FLOAT_EQ(msg.angle_min, static_cast<float>(o.angle_min));
  EXPECT_FLOAT_EQ(msg.angle_max, static_cast<float>(o.angle_max));
  EXPECT_FLOAT_EQ(msg.angle_increment, static_cast<float>(o.angle_increment));
  EXPECT_FLOAT_EQ(msg.scan_time, 0.1f);
  EXPECT_EQ(msg.time_increment, 0.0f);
  EXPECT_FLOAT_EQ(msg.range_min, static_cast<float>(o.range_min));
  EXPECT_FLOAT_EQ(msg.range_max, static_cast<float>(o.range_max));
  ASSERT_EQ(msg.ranges.size(), 4u);
  EXPECT_EQ(msg.ranges[0], 1.5f);
  EXPECT_EQ(msg.ranges[1], inf);
  EXPECT_EQ(msg.ranges[2], -inf);
  EXPECT_TRUE(std::isnan(msg.ranges[3]));
  EXPECT_TRUE(msg.intensities.empty());
}

TEST(Conversions, DepthImageInMillimetres) {
  sensor_msgs::Image img;
  toDepthImage(smallCloud(), "f", ros::Time(1.0), &img);
  EXPECT_EQ(img.encoding, "16UC1");
  EXPECT_EQ(img.step, 6u);
  ASSERT_EQ(img.data.size(), 12u);
  const auto* d = reinterpret_cast<const std::uint16_t*>(img.data.data());
  EXPECT_EQ(d[0], 500);
  EXPECT_EQ(d[1], 0);     // no return
  EXPECT_EQ(d[2], 1235);  // rounded
  EXPECT_EQ(d[3], 0);     // beyond the 16-bit range
  EXPECT_EQ(d[4], 250);
  EXPECT_EQ(d[5], 2000);
}

TEST(Conversions, CameraInfoFromIntrinsics) {
  const Intrinsics k = intrinsicsFromFov(CameraOptions());
  const sensor_msgs::CameraInfo info = toCameraInfo(k, "camera_depth_optical_frame", ros::Time(3.0));
  EXPECT_EQ(info.width, 1280u);
  EXPECT_EQ(info.height, 720u);
  EXPECT_DOUBLE_EQ(info.K[0], k.fx);
  EXPECT_DOUBLE_EQ(info.K[2], k.cx);
  EXPECT_DOUBLE_EQ(info.K[4], k.fy);
  EXPECT_DOUBLE_EQ(info.K[5], k.cy);
  EXPECT_DOUBLE_EQ(info.P[0], k.fx);
  EXPECT_EQ(info.D.size(), 5u);
}

TEST(Conversions, JointStateByName) {
  const snake_kinematics::ArmModel model = snake_kinematics::loadArmModel(SNAKE_ARM_YAML);
  snake_kinematics::DofVector x = snake_kinematics::DofVector::Zero();
  std::array<bool, snake_kinematics::kNumDof> seen{};
  sensor_msgs::JointState js;
  js.name = {"left_wheel_joint", "snake_joint_16", "feed_joint", "snake_joint_3"};
  js.position = {9.0, 0.2, 0.1, -0.3};
  updateFromJointState(js, model, &x, &seen);
  EXPECT_DOUBLE_EQ(x[0], 0.1);
  EXPECT_DOUBLE_EQ(x[3], -0.3);
  EXPECT_DOUBLE_EQ(x[16], 0.2);
  EXPECT_TRUE(seen[0] && seen[3] && seen[16]);
  EXPECT_FALSE(seen[1]);
}

TEST(Conversions, CollisionReportAsDiagnostics) {
  CollisionReport r;
  r.in_collision = true;
  r.min_distance = 0.0;
  LinkContact c;
  c.link = "snake_link_14";
  c.object = "wall";
  c.collision = true;
  r.contacts = {c};
  r.closest = c;
  const diagnostic_msgs::DiagnosticStatus s = toDiagnosticStatus(r, "sim/collisions");
  EXPECT_EQ(s.level, diagnostic_msgs::DiagnosticStatus::ERROR);
  std::map<std::string, std::string> values;
  for (const auto& kv : s.values) values[kv.key] = kv.value;
  EXPECT_EQ(values["in_collision"], "true");
  EXPECT_EQ(values["contacts"], "1");
  EXPECT_EQ(values["contact_0"], "snake_link_14|wall");
}

TEST(Conversions, SceneMarkers) {
  const Scene scene = loadScene(std::string(SNAKE_SCENES_DIR) + "/pipe_girth_weld.yaml");
  const visualization_msgs::MarkerArray m = toMarkers(scene, 1e-3, ros::Time(0.0));
  EXPECT_EQ(m.markers.size(), scene.objects().size() + scene.specimen.defects.size());
  for (const auto& marker : m.markers) {
    EXPECT_EQ(marker.header.frame_id, "odom");
    if (marker.type == visualization_msgs::Marker::TRIANGLE_LIST) {
      EXPECT_FALSE(marker.points.empty());
      EXPECT_EQ(marker.points.size() % 3, 0u);
    }
  }
}

}  // namespace
}  // namespace snake_world
