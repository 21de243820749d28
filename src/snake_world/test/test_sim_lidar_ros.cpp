// rostest (test/sim_lidar.test): sim_lidar publishes sensor_msgs/LaserScan on `scan` in frame `laser` with the
// configured beams and limits, from the true base pose it is given, at about the configured rate; ~fail stops the
// scans (lidar loss, shown on /diagnostics) and ~fail false brings them back.  Decided by messages: the node's own
// diagnostics count the scans it published.
#include <cmath>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_srvs/SetBool.h>

#include "snake_world/lidar.h"

namespace {

/// Waits for @p done; @p seconds only guards against a hung node (the test-time limit is the real bound).
bool waitFor(const std::function<bool()>& done, double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    if (done()) return true;
    ros::WallDuration(0.01).sleep();
  }
  return done();
}

/// The lidar node's "lidar" diagnostic status, as reported.
struct Report {
  bool fault = false;
  long published = -1;
};

class SimLidarTest : public ::testing::Test {
 protected:
  void SetUp() override {
    spinner_.start();
    pose_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("sim/base_pose", 10);
    // The base plant's stand-in: the true base pose at the start, 50 times a second.
    pose_timer_ = nh_.createWallTimer(ros::WallDuration(0.02), [this](const ros::WallTimerEvent&) {
      geometry_msgs::PoseStamped p;
      p.header.frame_id = "odom";
      p.header.stamp = ros::Time::now();
      p.pose.orientation.w = 1.0;
      pose_pub_.publish(p);
    });
    scan_sub_ = nh_.subscribe<sensor_msgs::LaserScan>("scan", 50, [this](const sensor_msgs::LaserScan::ConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      scans_.push_back(m);
    });
    diag_sub_ = nh_.subscribe<diagnostic_msgs::DiagnosticArray>(
        "/diagnostics", 50, [this](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
          for (const auto& s : m->status) {
            if (s.name != "sim_lidar: lidar") continue;
            Report r;
            for (const auto& kv : s.values) {
              if (kv.key == "fault_injected") r.fault = kv.value == "true";
              if (kv.key == "scans_published") r.published = std::stol(kv.value);
            }
            std::lock_guard<std::mutex> lock(mutex_);
            reports_.push_back(r);
          }
        });
  }

  std::size_t scanCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return scans_.size();
  }
  std::size_t reportCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return reports_.size();
  }
  Report report(std::size_t i) {
    std::lock_guard<std::mutex> lock(mutex_);
    return reports_.at(i);
  }
  bool setFail(bool fail) {
    std_srvs::SetBool srv;
    srv.request.data = fail;
    return ros::service::waitForService("sim_lidar/fail", ros::Duration(20.0)) &&
           ros::service::call("sim_lidar/fail", srv) && srv.response.success;
  }

  ros::NodeHandle nh_;
  ros::AsyncSpinner spinner_{2};
  ros::Publisher pose_pub_;
  ros::WallTimer pose_timer_;
  ros::Subscriber scan_sub_, diag_sub_;
  std::mutex mutex_;
  std::vector<sensor_msgs::LaserScan::ConstPtr> scans_;
  std::vector<Report> reports_;
};

TEST_F(SimLidarTest, PublishesScansAndStopsOnFault) {
  ros::NodeHandle pnh("~");
  std::string config;
  ASSERT_TRUE(pnh.getParam("config", config));
  const snake_world::LidarOptions options = snake_world::loadLidarOptions(config);

  // Scans: frame, beams and limits as configured; the beam straight ahead meets the crate 4.85 m from the laser.
  ASSERT_TRUE(waitFor([&] { return scanCount() >= 16; }, 30.0)) << "fewer than 16 scans on `scan`";
  sensor_msgs::LaserScan::ConstPtr first, last;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    first = scans_.front();
    last = scans_.back();
  }
  EXPECT_EQ(last->header.frame_id, "laser");
  ASSERT_EQ(last->ranges.size(), static_cast<std::size_t>(options.beamCount()));
  EXPECT_EQ(last->ranges.size(), 541u);
  EXPECT_FLOAT_EQ(last->angle_min, static_cast<float>(options.angle_min));
  EXPECT_FLOAT_EQ(last->angle_max, static_cast<float>(options.angle_max));
  EXPECT_FLOAT_EQ(last->angle_increment, static_cast<float>(options.angle_increment));
  EXPECT_FLOAT_EQ(last->range_max, static_cast<float>(options.range_max));
  EXPECT_NEAR(last->scan_time, 1.0 / options.rate, 1e-6);
  int forward_ok = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : scans_) {
      const float r = s->ranges[270];
      if (std::isfinite(r) && std::abs(r - 4.85) < 5.0 * snake_world::lidarRangeSigma(options, 4.85)) ++forward_ok;
    }
  }
  EXPECT_GE(forward_ok, 14) << "the beam straight ahead should read the crate at 4.85 m";
  // Rate from the scans' own stamps (the true poses' stamps): about the configured 15 Hz.
  const double rate = (scanCount() - 1) / (last->header.stamp - first->header.stamp).toSec();
  std::printf("[ figures  ] %zu scans at %.1f Hz by their stamps (configured %.1f Hz)\n", scanCount(), rate,
              options.rate);
  EXPECT_GT(rate, 0.5 * options.rate);
  EXPECT_LT(rate, 1.5 * options.rate);

  // Lidar loss: after the service answers, the node's own count of published scans stays put over four of its
  // reports (0.6 s, nine scan periods), and no further scan arrives here.
  ASSERT_TRUE(setFail(true));
  const std::size_t before = reportCount();
  ASSERT_TRUE(waitFor(
      [&] {
        const std::size_t n = reportCount();
        return n > before && report(n - 1).fault;
      },
      20.0));
  const std::size_t first_fault = reportCount() - 1;
  const long frozen = report(first_fault).published;
  // Counted one report later, so that a scan sent just before the fault has surely arrived.
  ASSERT_TRUE(waitFor([&] { return reportCount() >= first_fault + 2; }, 20.0));
  const std::size_t received = scanCount();
  ASSERT_TRUE(waitFor([&] { return reportCount() >= first_fault + 4; }, 20.0));
  for (std::size_t i = first_fault; i < first_fault + 4; ++i) {
    EXPECT_TRUE(report(i).fault);
    EXPECT_EQ(report(i).published, frozen) << "scans published during the fault";
  }
  EXPECT_EQ(scanCount(), received) << "scans received during the fault";
  EXPECT_LE(received, static_cast<std::size_t>(frozen));

  // Restored: scans again.
  ASSERT_TRUE(setFail(false));
  EXPECT_TRUE(waitFor([&] { return scanCount() > received; }, 20.0)) << "no scan after ~fail false";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_lidar");
  return RUN_ALL_TESTS();
}
