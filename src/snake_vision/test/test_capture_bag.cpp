// A recorded bag of one capture, replayed through the pipeline, gives the same model (issue 14).
// test/data/capture_plate.bag was recorded by scripts/record_capture_bag.sh from the capture node in sim.launch
// (plate_behind_wall, the camera at 160 x 90, config/vision_capture.yaml's default viewpoints): capture/views (each
// view's averaged cloud and FK pose), capture/merged_cloud, capture/scan_plan, capture/surface_marker.  The views
// are registered again with config/vision.yaml and the part modelled with config/vision_capture.yaml, as the node
// does; the merged cloud, the surface mesh and the scan plan must be the recorded ones.  No ROS master: the bag is
// read with rosbag_storage.  Bad bags are refused naming the file and the message.
#include <gtest/gtest.h>

#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <string>

#include "snake_vision/capture_options.h"
#include "snake_vision/capture_ros.h"
#include "snake_vision/part_model.h"
#include "snake_vision/registration.h"
#include "snake_vision/vision_options.h"

namespace snake_vision {
namespace {

const char* const kBag = SNAKE_VISION_TEST_DATA "/capture_plate.bag";

double distance(const geometry_msgs::Point& a, const geometry_msgs::Point& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
}

TEST(CaptureBag, RecordedCaptureGivesTheSameModel) {
  const std::vector<RecordedCapture> all = readCaptureBag(kBag);
  ASSERT_EQ(all.size(), 1u);
  const RecordedCapture& rec = all.front();
  EXPECT_EQ(rec.capture.frame, "odom");
  EXPECT_EQ(rec.tool_frame, "tool0");
  ASSERT_EQ(rec.viewpoints, 3u);
  ASSERT_EQ(rec.capture.views.size(), 3u);
  for (const auto& v : rec.capture.views) {
    SCOPED_TRACE(v.id);
    ASSERT_TRUE(v.cloud);
    EXPECT_EQ(v.cloud->width, 160u);  // organised as the camera gave it
    EXPECT_EQ(v.cloud->height, 90u);
  }
  ASSERT_TRUE(rec.capture.merged);
  ASSERT_TRUE(rec.plan);
  ASSERT_TRUE(rec.mesh);

  // Registration and merge: every view used, the recorded merged cloud point for point (0.01 mm).
  const VisionOptions o = loadVisionOptions(SNAKE_VISION_CONFIG);
  const RegistrationResult r = registerViews(rec.capture.views, o.registration);
  ASSERT_EQ(r.views_used, 3);
  ASSERT_TRUE(r.merged);
  EXPECT_EQ(r.merged->size(), rec.capture.merged->size());
  EXPECT_LT(farthestFrom(*r.merged, *rec.capture.merged), 1e-5);
  EXPECT_LT(farthestFrom(*rec.capture.merged, *r.merged), 1e-5);

  // The part model as the node makes it: segmentation, surface, mesh marker, scan plan.
  const CaptureNodeOptions c = loadCaptureNodeOptions(SNAKE_VISION_CAPTURE_CONFIG);
  const Eigen::Vector3d viewpoint = r.views[static_cast<std::size_t>(r.reference)].pose.translation();
  const PartSurface part = fitPart(*r.merged, c.part_model.box, o, viewpoint);
  EXPECT_LT(part.fit.rms, 0.5e-3);
  const visualization_msgs::Marker mesh =
      toMeshMarker(part.surface.mesh(c.part_model.mesh_step), rec.capture.frame, ros::Time(0));
  ASSERT_GT(mesh.points.size(), 300u);
  ASSERT_EQ(mesh.points.size(), rec.mesh->points.size());
  double mesh_worst = 0.0;
  for (std::size_t i = 0; i < mesh.points.size(); ++i)
    mesh_worst = std::max(mesh_worst, distance(mesh.points[i], rec.mesh->points[i]));
  EXPECT_LT(mesh_worst, 1e-5);

  const snake_msgs::ScanPlan plan =
      toScanPlanMsg(planOnPart(part, c.part_model.region, o.scan_plan), rec.capture.frame, ros::Time(0));
  EXPECT_EQ(plan.roi_id, rec.plan->roi_id);
  EXPECT_NEAR(plan.line_spacing, rec.plan->line_spacing, 1e-9);
  EXPECT_NEAR(plan.step, rec.plan->step, 1e-9);
  ASSERT_GT(plan.points.size(), 10u);
  ASSERT_EQ(plan.points.size(), rec.plan->points.size());
  double worst = 0.0, worst_turn = 0.0;
  for (std::size_t i = 0; i < plan.points.size(); ++i) {
    const auto &a = plan.points[i], &b = rec.plan->points[i];
    EXPECT_EQ(a.line, b.line);
    EXPECT_EQ(a.index, b.index);
    worst = std::max(worst, distance(a.pose.position, b.pose.position));
    const Eigen::Quaterniond qa(a.pose.orientation.w, a.pose.orientation.x, a.pose.orientation.y, a.pose.orientation.z),
        qb(b.pose.orientation.w, b.pose.orientation.x, b.pose.orientation.y, b.pose.orientation.z);
    worst_turn = std::max(worst_turn, qa.angularDistance(qb));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_LT(worst_turn, 1e-4 * M_PI / 180.0);
}

std::string tempBag(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("snake_vision_" + name + "_" + std::to_string(getpid()) + ".bag"))
      .string();
}

TEST(CaptureBag, BadBagsAreNamed) {
  try {
    readCaptureBag("/nonexistent/capture.bag");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/capture.bag"), std::string::npos) << e.what();
  }
  // A bag of a merged cloud only: no view.
  const std::string empty = tempBag("no_views");
  {
    rosbag::Bag bag(empty, rosbag::bagmode::Write);
    sensor_msgs::PointCloud2 c;
    bag.write("/capture/merged_cloud", ros::Time(1.0), c);
  }
  try {
    readCaptureBag(empty);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no snake_msgs/CaptureView on /capture/views"), std::string::npos) << e.what();
  }
  std::filesystem::remove(empty);
  // A view whose FK pose is no pose: named by its topic and id.
  const std::string bad = tempBag("bad_pose");
  {
    rosbag::Bag bag(bad, rosbag::bagmode::Write);
    CapturedView v;
    v.id = "view_007";
    v.cloud.reset(new Cloud(2, 2, PointT(0.f, 0.f, 0.5f)));
    snake_msgs::CaptureView m = toViewMsg(v, 1, 0, 1, 1, ros::Time(1.0), Eigen::Isometry3d::Identity(), "odom",
                                          "camera_depth_optical_frame", "tool0");
    m.fk_pose.orientation.w = 0.0;
    bag.write("/capture/views", ros::Time(1.0), m);
  }
  try {
    readCaptureBag(bad);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/capture/views"), std::string::npos) << what;
    EXPECT_NE(what.find("view_007"), std::string::npos) << what;
    EXPECT_NE(what.find("fk_pose"), std::string::npos) << what;
  }
  std::filesystem::remove(bad);
}

// What the node publishes reads back as it was: a view's cloud (organised, NaN kept) and poses.
TEST(CaptureBag, ViewMessagesRoundTrip) {
  const std::string file = tempBag("round_trip");
  CapturedView v;
  v.id = "view_001";
  v.cloud.reset(new Cloud(4, 3, PointT(0.1f, -0.2f, 0.6f)));
  v.cloud->at(2, 1).x = std::numeric_limits<float>::quiet_NaN();
  v.cloud->is_dense = false;
  v.fk_pose =
      Eigen::Translation3d(1.3, 0.02, 1.1) * Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1.0, 0.1).normalized());
  Eigen::Isometry3d hand_eye(Eigen::Translation3d(0.01, 0.02, 0.03) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()));
  {
    rosbag::Bag bag(file, rosbag::bagmode::Write);
    bag.write("/capture/views", ros::Time(2.0),
              toViewMsg(v, 4, 1, 2, 3, ros::Time(2.0), hand_eye, "odom", "camera_depth_optical_frame", "tool0"));
  }
  const std::vector<RecordedCapture> all = readCaptureBag(file);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].number, 4);
  EXPECT_EQ(all[0].viewpoints, 2u);
  EXPECT_FALSE(all[0].capture.merged);  // none recorded after the view
  EXPECT_FALSE(all[0].plan);
  ASSERT_EQ(all[0].capture.views.size(), 1u);
  const CapturedView& b = all[0].capture.views[0];
  EXPECT_EQ(b.id, "view_001");
  EXPECT_TRUE(b.fk_pose.isApprox(v.fk_pose, 1e-12));
  EXPECT_TRUE(all[0].capture.hand_eye.isApprox(hand_eye, 1e-12));
  ASSERT_EQ(b.cloud->width, 4u);
  ASSERT_EQ(b.cloud->height, 3u);
  EXPECT_FALSE(std::isfinite(b.cloud->at(2, 1).x));
  EXPECT_FLOAT_EQ(b.cloud->at(3, 2).z, 0.6f);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace snake_vision
