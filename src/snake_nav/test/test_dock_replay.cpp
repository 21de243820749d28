// Offline replay of a recorded navigation run (test/data/nav_dock.bag, scripts/record_nav_bag.sh: the docking phase
// at the work pose in the simulator).  Every recorded scan is registered again by snake_nav::DockEstimator, started
// from the work pose, and compared with the simulator's true base pose recorded at the same stamp (the simulated
// lidar stamps each scan with the true pose it was cast from); the mount comes from the bag's tf_static.  The run
// itself: the goal succeeded ("docked"), the last true pose within 5 mm / 0.2 deg of the work pose, every cmd_vel
// within the base's limits.  No ROS master: the bag is read with rosbag_storage.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include <actionlib_msgs/GoalStatus.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <move_base_msgs/MoveBaseActionResult.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>

#include "snake_nav/docking.h"
#include "snake_nav/navigator_options.h"

namespace sn = snake_nav;

namespace {

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

}  // namespace

TEST(DockReplay, RecordedScansRegisterAgainstTheTruth) {
  const std::string repo = SNAKE_REPO_ROOT;
  const sn::NavigatorOptions options = sn::loadNavigatorOptions(repo + "/config/navigator.yaml");
  const sn::DockEstimator estimator(options.docking);
  const sn::Pose2 work{3.0, 4.3, 0.0};  // the work pose in the scene (sim/) frame

  rosbag::Bag bag(repo + "/src/snake_nav/test/data/nav_dock.bag", rosbag::bagmode::Read);
  std::map<std::uint64_t, sn::Pose2> truth;
  std::vector<sensor_msgs::LaserScan::ConstPtr> scans;
  sn::Pose2 mount;
  bool have_mount = false, succeeded = false;
  std::string result_text;
  double max_v = 0.0, max_w = 0.0;
  sn::Pose2 last_truth;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    if (auto p = m.instantiate<geometry_msgs::PoseStamped>(); p && m.getTopic() == "/sim/base_pose") {
      last_truth = {p->pose.position.x, p->pose.position.y, yawOf(p->pose.orientation)};
      truth[p->header.stamp.toNSec()] = last_truth;
    } else if (auto s = m.instantiate<sensor_msgs::LaserScan>()) {
      scans.push_back(s);
    } else if (auto t = m.instantiate<tf2_msgs::TFMessage>()) {
      for (const auto& tr : t->transforms) {
        if (tr.child_frame_id == "laser") {
          mount = {tr.transform.translation.x, tr.transform.translation.y, yawOf(tr.transform.rotation)};
          have_mount = true;
        }
      }
    } else if (auto r = m.instantiate<move_base_msgs::MoveBaseActionResult>()) {
      succeeded = r->status.status == actionlib_msgs::GoalStatus::SUCCEEDED;
      result_text = r->status.text;
    } else if (auto c = m.instantiate<geometry_msgs::Twist>()) {
      max_v = std::max(max_v, std::abs(c->linear.x));
      max_w = std::max(max_w, std::abs(c->angular.z));
    }
  }
  ASSERT_TRUE(have_mount) << "no base_link -> laser in the bag's tf_static";
  ASSERT_GE(scans.size(), 100u);
  EXPECT_TRUE(succeeded) << result_text;
  EXPECT_NE(result_text.find("docked"), std::string::npos) << result_text;
  EXPECT_LE(max_v, 1.0);
  EXPECT_LE(max_w, 1.0);
  EXPECT_LT(std::hypot(last_truth.x - work.x, last_truth.y - work.y), 0.005);
  EXPECT_LT(std::abs(sn::wrapAngle(last_truth.yaw - work.yaw)), 0.2 * M_PI / 180.0);

  std::size_t compared = 0;
  double max_xy = 0.0, max_yaw = 0.0, sum_xy = 0.0;
  for (const auto& s : scans) {
    const auto it = truth.find(s->header.stamp.toNSec());
    if (it == truth.end()) continue;
    sn::PlanarScan ps;
    ps.ranges = s->ranges;
    ps.angle_min = s->angle_min;
    ps.angle_increment = s->angle_increment;
    ps.range_min = s->range_min;
    ps.range_max = s->range_max;
    ps.mount = mount;
    const sn::Pose2 dock_T_base = sn::compose(sn::inverse(work), it->second);
    if (std::hypot(dock_T_base.x, dock_T_base.y) > 0.3) continue;
    const sn::DockEstimate e = estimator.estimate(sn::scanPoints(ps, options.docking.max_range), {0.0, 0.0, 0.0});
    ASSERT_TRUE(e.ok) << e.reason;
    const double exy = std::hypot(e.dock_T_base.x - dock_T_base.x, e.dock_T_base.y - dock_T_base.y);
    const double eyaw = std::abs(sn::wrapAngle(e.dock_T_base.yaw - dock_T_base.yaw));
    max_xy = std::max(max_xy, exy);
    max_yaw = std::max(max_yaw, eyaw);
    sum_xy += exy;
    ++compared;
  }
  std::printf("replay: %zu scans registered against the recorded truth: mean %.2f mm, max %.2f mm / %.3f deg\n",
              compared, 1e3 * sum_xy / std::max<std::size_t>(1, compared), 1e3 * max_xy, max_yaw * 180.0 / M_PI);
  EXPECT_GE(compared, 100u);
  // Single scans (the navigator averages 15 before each decision): recorded 2.8 mm mean, 11.4 mm / 0.36 deg max.
  EXPECT_LT(sum_xy / static_cast<double>(compared), 0.004);
  EXPECT_LT(max_xy, 0.015);
  EXPECT_LT(max_yaw, 0.5 * M_PI / 180.0);
}
