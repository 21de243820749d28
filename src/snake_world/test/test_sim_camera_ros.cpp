// rostest (test/sim_world.test): sim_camera publishes organised PointCloud2 + CameraInfo at full resolution at the
// required rate, the scene markers are latched, and the collision monitor reports the straight arm through the
// wall's hole as clear.
#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <diagnostic_msgs/DiagnosticStatus.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

namespace {

/// Idle and total CPU time of the whole machine so far (jiffies, from the first line of /proc/stat).
struct CpuTimes {
  double idle = 0.0;
  double total = 0.0;
};

CpuTimes cpuTimes() {
  std::ifstream in("/proc/stat");
  std::string cpu;
  in >> cpu;
  CpuTimes t;
  for (int i = 0; i < 8; ++i) {
    double v = 0.0;
    if (!(in >> v)) break;
    t.total += v;
    if (i == 3 || i == 4) t.idle += v;  // idle, iowait
  }
  return t;
}

bool waitFor(const std::function<bool()>& done, double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    if (done()) return true;
    ros::WallDuration(0.02).sleep();
  }
  return done();
}

/// Keeps the latest message of a topic (callbacks run on an AsyncSpinner thread).
template <class Msg>
class Latest {
 public:
  Latest(ros::NodeHandle& nh, const std::string& topic) : sub_(nh.subscribe(topic, 10, &Latest::store, this)) {}
  typename Msg::ConstPtr get() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return msg_;
  }
  /// @brief Waits up to @p seconds for a first message.
  bool wait(double seconds) const {
    return waitFor([this] { return static_cast<bool>(get()); }, seconds);
  }

 private:
  void store(const typename Msg::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    msg_ = m;
  }
  mutable std::mutex mutex_;
  typename Msg::ConstPtr msg_;
  ros::Subscriber sub_;
};

TEST(SimWorld, CameraPublishesAtFullResolution) {
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  const double measure = pnh.param("measure_seconds", 6.0);
  const double min_rate = pnh.param("min_rate", 5.0);
  const double min_rate_overloaded = pnh.param("min_rate_overloaded", 2.0);

  std::mutex mutex;
  std::vector<ros::WallTime> arrivals;
  sensor_msgs::PointCloud2::ConstPtr last_cloud;
  sensor_msgs::CameraInfo::ConstPtr last_info;
  std::atomic<int> infos{0};
  ros::Subscriber cloud_sub = nh.subscribe<sensor_msgs::PointCloud2>("camera/depth/points", 2,
                                                                     [&](const sensor_msgs::PointCloud2::ConstPtr& m) {
                                                                       std::lock_guard<std::mutex> lock(mutex);
                                                                       arrivals.push_back(ros::WallTime::now());
                                                                       last_cloud = m;
                                                                     });
  ros::Subscriber info_sub = nh.subscribe<sensor_msgs::CameraInfo>("camera/depth/camera_info", 10,
                                                                   [&](const sensor_msgs::CameraInfo::ConstPtr& m) {
                                                                     std::lock_guard<std::mutex> lock(mutex);
                                                                     last_info = m;
                                                                     ++infos;
                                                                   });
  ros::AsyncSpinner spinner(1);
  spinner.start();

  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> l(mutex);
        return arrivals.size() >= 2;
      },
      60.0))
      << "no point clouds on camera/depth/points";
  {
    std::lock_guard<std::mutex> lock(mutex);
    arrivals.clear();
  }
  const CpuTimes cpu_before = cpuTimes();
  ros::WallDuration(measure).sleep();
  const CpuTimes cpu_after = cpuTimes();
  std::vector<ros::WallTime> got;
  sensor_msgs::PointCloud2::ConstPtr cloud;
  sensor_msgs::CameraInfo::ConstPtr info;
  {
    std::lock_guard<std::mutex> lock(mutex);
    got = arrivals;
    cloud = last_cloud;
    info = last_info;
  }
  ASSERT_GE(got.size(), 2u);
  const double rate = (got.size() - 1) / (got.back() - got.front()).toSec();
  // Alone, the node needs about one of the two cores at 10 Hz (the render takes ~110 ms of CPU per frame), so the
  // machine stays partly idle.  No idle CPU over the window means other work competed for the cores (or the node is
  // CPU-bound): then only the lower bound is asserted.
  const double idle = (cpu_after.idle - cpu_before.idle) / std::max(1.0, cpu_after.total - cpu_before.total);
  const bool overloaded = idle < 0.10;
  std::cout << "[ sim_world] camera/depth/points at " << rate << " Hz, 1280x720, machine idle " << 100.0 * idle
            << " % of the window" << (overloaded ? " (overloaded: asserting the lower bound only)" : "") << std::endl;
  // In the result XML too (stdout of a rostest node goes to its log only).
  RecordProperty("rate_hz", std::to_string(rate));
  RecordProperty("idle_fraction", std::to_string(idle));
  RecordProperty("overloaded", overloaded ? "true" : "false");
  EXPECT_GE(rate, overloaded ? min_rate_overloaded : min_rate);
  EXPECT_GE(rate, min_rate_overloaded);

  ASSERT_TRUE(cloud);
  EXPECT_EQ(cloud->header.frame_id, "camera_depth_optical_frame");
  EXPECT_EQ(cloud->width, 1280u);
  EXPECT_EQ(cloud->height, 720u);
  EXPECT_FALSE(cloud->is_dense);
  ASSERT_EQ(cloud->fields.size(), 3u);
  EXPECT_EQ(cloud->fields[0].name, "x");
  EXPECT_EQ(cloud->fields[2].name, "z");
  ASSERT_EQ(cloud->data.size(), 1280u * 720u * 12u);
  // The wall fills most of the view at 0.34 m; the plate shows through the hole at 0.70 m.
  std::size_t valid = 0;
  const float* xyz = reinterpret_cast<const float*>(cloud->data.data());
  for (std::size_t i = 0; i < 1280u * 720u; ++i) valid += std::isfinite(xyz[3 * i + 2]) ? 1 : 0;
  EXPECT_GT(valid, 1280u * 720u / 2);
  const float centre_z = xyz[3 * (360 * 1280 + 640) + 2];
  EXPECT_NEAR(centre_z, 0.70, 0.01);

  ASSERT_TRUE(info);
  EXPECT_GE(infos.load(), static_cast<int>(got.size()) - 1);
  EXPECT_EQ(info->header.frame_id, "camera_depth_optical_frame");
  EXPECT_EQ(info->width, 1280u);
  EXPECT_EQ(info->height, 720u);
  EXPECT_NEAR(info->K[0], 640.0 / std::tan(43.5 * M_PI / 180), 1e-6);
  EXPECT_NEAR(info->K[4], 360.0 / std::tan(29.0 * M_PI / 180), 1e-6);
}

TEST(SimWorld, TrueCameraPoseCarriesTheHandEyeError) {
  ros::NodeHandle nh;
  Latest<geometry_msgs::PoseStamped> latest(nh, "sim/camera_true_pose");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ASSERT_TRUE(latest.wait(30.0));
  const geometry_msgs::PoseStamped::ConstPtr truth = latest.get();
  // Nominal optical frame of sim_world.test: (1.10, 0, 1.045) in odom, z along +x.  The launch file's default error
  // is (1.2, -1.2, 1.2) mm and (0.17, -0.17, 0.17) deg in the optical frame.
  const auto& p = truth->pose.position;
  const double offset = std::sqrt((p.x - 1.10) * (p.x - 1.10) + p.y * p.y + (p.z - 1.045) * (p.z - 1.045));
  EXPECT_NEAR(offset, std::sqrt(3.0) * 1.2e-3, 1e-5);
  const auto& q = truth->pose.orientation;
  // Angle between the true and nominal rotations: nominal quaternion of rpy (-90, 0, -90) deg is (-0.5, 0.5, -0.5,
  // 0.5) in (x, y, z, w).
  const double dot = std::abs(-0.5 * q.x + 0.5 * q.y - 0.5 * q.z + 0.5 * q.w);
  const double angle_deg = 2.0 * std::acos(std::min(1.0, dot)) * 180.0 / M_PI;
  EXPECT_NEAR(angle_deg, 0.295, 0.01);
  EXPECT_EQ(truth->header.frame_id, "odom");
}

TEST(SimWorld, CameraReportsOnDiagnostics) {
  ros::NodeHandle nh;
  std::mutex mutex;
  std::string hardware_id;
  bool render = false;
  ros::Subscriber sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& s : m->status) {
          if (s.name.find("depth frames") != std::string::npos) hardware_id = s.hardware_id;
          if (s.name.find("render") != std::string::npos) render = true;
        }
      });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> l(mutex);
        return !hardware_id.empty() && render;
      },
      30.0));
  EXPECT_EQ(hardware_id, "sim_camera/plate_behind_wall");
}

TEST(SimWorld, SceneMarkersAreLatched) {
  ros::NodeHandle nh;
  Latest<visualization_msgs::MarkerArray> latest(nh, "sim/scene_markers");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ASSERT_TRUE(latest.wait(30.0));
  const visualization_msgs::MarkerArray::ConstPtr markers = latest.get();
  // Plate body, weld cap, floor, wall, post, and the five defects.
  EXPECT_EQ(markers->markers.size(), 10u);
  EXPECT_EQ(markers->markers.front().header.frame_id, "odom");
}

TEST(SimWorld, CollisionMonitorReportsTheStraightArmClear) {
  ros::NodeHandle nh;
  Latest<diagnostic_msgs::DiagnosticStatus> latest(nh, "sim/collisions");
  ros::Publisher pub = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  sensor_msgs::JointState js;
  js.name.push_back("feed_joint");
  js.position.push_back(0.3);  // through the wall, short of the plate
  for (int i = 1; i <= 16; ++i) {
    js.name.push_back("snake_joint_" + std::to_string(i));
    js.position.push_back(0.0);
  }
  const bool got = waitFor(
      [&] {
        js.header.stamp = ros::Time::now();
        pub.publish(js);
        return static_cast<bool>(latest.get());
      },
      30.0);
  ASSERT_TRUE(got) << "nothing on sim/collisions";
  const diagnostic_msgs::DiagnosticStatus::ConstPtr status = latest.get();
  EXPECT_EQ(status->level, diagnostic_msgs::DiagnosticStatus::OK) << status->message;
  std::string in_collision, min_distance, object;
  for (const auto& kv : status->values) {
    if (kv.key == "in_collision") in_collision = kv.value;
    if (kv.key == "min_distance") min_distance = kv.value;
    if (kv.key == "closest_object") object = kv.value;
  }
  EXPECT_EQ(in_collision, "false");
  EXPECT_EQ(object, "wall");
  EXPECT_NEAR(std::stod(min_distance), 0.030, 1e-3);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_world");
  return RUN_ALL_TESTS();
}
