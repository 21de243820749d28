// A capture written as PCD files and a pose file reads back the same: clouds (NaN kept, organised), FK and
// registered poses, used flags and reasons, the hand-eye and the merged cloud; bad files are named.
// The recorded capture of test/data (scripts/record_vision_capture.sh) registered again from its
// files gives the model it was recorded with.
#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "snake_vision/capture_io.h"
#include "snake_vision/vision_options.h"

namespace snake_vision {
namespace {

std::string tempDir(const std::string& name) {
  const std::string d =
      (std::filesystem::temp_directory_path() / ("snake_vision_" + name + "_" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(d);
  return d;
}

Eigen::Isometry3d somePose(double s) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(s, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(s, -2 * s, 0.5 + s);
  return p;
}

TEST(CaptureIo, RoundTrip) {
  Capture c;
  c.frame = "odom";
  c.hand_eye = somePose(0.1);
  for (int i = 0; i < 3; ++i) {
    CapturedView v;
    v.id = "view_00" + std::to_string(i);
    v.cloud.reset(new Cloud(4, 3));
    for (std::size_t k = 0; k < v.cloud->size(); ++k)
      (*v.cloud)[k] = PointT(0.01f * static_cast<float>(k), static_cast<float>(i), 0.5f);
    (*v.cloud)[5] = PointT(NAN, NAN, NAN);
    v.cloud->is_dense = false;
    v.fk_pose = somePose(0.2 * i);
    v.registered_pose = somePose(0.2 * i + 0.01);
    v.used = i != 2;
    v.reason = i == 2 ? "correction from the FK pose 61.0 mm / 0.50 deg exceeds the limit" : "";
    c.views.push_back(v);
  }
  c.merged.reset(new Cloud);
  c.merged->push_back(PointT(1, 2, 3));
  const std::string dir = tempDir("roundtrip");
  writeCapture(dir, c);
  const Capture r = readCapture(dir);
  EXPECT_EQ(r.frame, "odom");
  EXPECT_TRUE(r.hand_eye.isApprox(c.hand_eye, 1e-8));
  ASSERT_EQ(r.views.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.views[i].id, c.views[i].id);
    EXPECT_EQ(r.views[i].used, c.views[i].used);
    EXPECT_EQ(r.views[i].reason, c.views[i].reason);
    EXPECT_TRUE(r.views[i].fk_pose.isApprox(c.views[i].fk_pose, 1e-8));
    EXPECT_TRUE(r.views[i].registered_pose.isApprox(c.views[i].registered_pose, 1e-8));
    ASSERT_EQ(r.views[i].cloud->width, 4u);
    ASSERT_EQ(r.views[i].cloud->height, 3u);
    EXPECT_FALSE(std::isfinite((*r.views[i].cloud)[5].x));
    EXPECT_FLOAT_EQ((*r.views[i].cloud)[7].x, (*c.views[i].cloud)[7].x);
    EXPECT_FLOAT_EQ((*r.views[i].cloud)[7].y, (*c.views[i].cloud)[7].y);
  }
  ASSERT_TRUE(r.merged);
  EXPECT_EQ(r.merged->size(), 1u);
  std::filesystem::remove_all(dir);
}

TEST(CaptureIo, PartModelFilesHoldTheSurface) {
  // A tilted plane z = 0.5 + 0.1 x, fitted and written: the PLY's vertices lie on it with its normal, and
  // surface.yaml gives the base, the parameter range and the fit.
  std::vector<Eigen::Vector3d> pts;
  Cloud part;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 30; ++j) {
      const double x = -0.1 + 0.005 * i, y = -0.075 + 0.005 * j;
      pts.emplace_back(x, y, 0.5 + 0.1 * x);
      part.push_back(PointT(static_cast<float>(x), static_cast<float>(y), static_cast<float>(0.5 + 0.1 * x)));
    }
  SurfaceFitOptions o;
  FitReport fit;
  const BSplineSurface surface = BSplineSurface::fit(pts, o, Eigen::Vector3d(0, 0, 2), &fit);
  const SurfaceMesh mesh = surface.mesh(0.01);
  ASSERT_GT(mesh.triangles.size(), 100u);
  const std::string dir = tempDir("part_model");
  writePartModel(dir, part, surface, fit, mesh, "odom");

  pcl::PolygonMesh m;
  ASSERT_EQ(pcl::io::loadPLYFile(dir + "/surface.ply", m), 0);
  pcl::PointCloud<pcl::PointNormal> v;
  pcl::fromPCLPointCloud2(m.cloud, v);
  ASSERT_EQ(v.size(), mesh.vertices.size());
  ASSERT_EQ(m.polygons.size(), mesh.triangles.size());
  const Eigen::Vector3d n = Eigen::Vector3d(-0.1, 0, 1).normalized();
  for (const auto& q : v) {
    EXPECT_NEAR(q.z, 0.5 + 0.1 * q.x, 1e-5);
    EXPECT_GT(q.getNormalVector3fMap().cast<double>().dot(n), 0.99999);
  }
  Cloud back;
  ASSERT_EQ(pcl::io::loadPCDFile(dir + "/part.pcd", back), 0);
  EXPECT_EQ(back.size(), part.size());

  const YAML::Node y = YAML::LoadFile(dir + "/surface.yaml");
  EXPECT_EQ(y["frame"].as<std::string>(), "odom");
  EXPECT_EQ(y["base"]["shape"].as<std::string>(), "plane");
  EXPECT_NEAR(y["fit"]["rms_m"].as<double>(), fit.rms, 1e-12);
  EXPECT_EQ(y["fit"]["points"].as<std::size_t>(), pts.size());
  EXPECT_NEAR(y["parameters"]["u"][1].as<double>() - y["parameters"]["u"][0].as<double>(),
              surface.uMax() - surface.uMin(), 1e-12);
  EXPECT_EQ(y["mesh"]["triangles"].as<std::size_t>(), mesh.triangles.size());
  std::filesystem::remove_all(dir);
}

TEST(CaptureIo, BadFilesAreNamed) {
  EXPECT_THROW(readCapture("/nonexistent/snake_vision"), std::runtime_error);
  const std::string dir = tempDir("bad");
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir + "/poses.txt");
    f << "frame odom\nview v0 v0.pcd 1 0 0 0 0 0 0 1 0 0 0 0 0 0\n";  // registered pose too short
  }
  try {
    readCapture(dir);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("poses.txt:2"), std::string::npos) << e.what();
  }
  Capture c;
  CapturedView v;
  v.id = "../escape";
  v.cloud.reset(new Cloud);
  c.views.push_back(v);
  EXPECT_THROW(writeCapture(dir, c), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace snake_vision

namespace snake_vision {
namespace {

// Registration re-run from the files gives the same model as from memory (PCD keeps the floats exactly).
TEST(CaptureIo, RegistrationRerunsFromTheFiles) {
  Capture c;
  for (int i = 0; i < 3; ++i) {
    CapturedView v;
    v.id = "view_" + std::to_string(i);
    v.cloud.reset(new Cloud);
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    truth.translation() = Eigen::Vector3d(0.02 * i, -0.015 * i, -0.4);
    const Eigen::Isometry3d inv = truth.inverse();
    for (int a = 0; a < 90; ++a)
      for (int b = 0; b < 90; ++b) {
        const double x = -0.15 + 0.3 * a / 89.0, y = -0.15 + 0.3 * b / 89.0;
        const double z = 0.03 * std::exp(-(x * x + y * y) / 0.003) + (x > 0.08 ? 0.02 : 0.0);
        const Eigen::Vector3d p = inv * Eigen::Vector3d(x, y, z);
        v.cloud->push_back(PointT(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
      }
    Eigen::Isometry3d err = Eigen::Isometry3d::Identity();
    err.translation() = Eigen::Vector3d(0.003 * i, 0.002, -0.001 * i);
    v.fk_pose = truth * err;
    c.views.push_back(v);
  }
  RegistrationOptions o;
  const RegistrationResult first = registerViews(c.views, o);
  ASSERT_EQ(first.views_used, 3);
  applyRegistration(first, &c);
  const std::string dir = tempDir("rerun");
  writeCapture(dir, c);
  const Capture back = readCapture(dir);
  const RegistrationResult again = registerViews(back.views, o);
  ASSERT_EQ(again.views_used, 3);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(again.views[i].pose.isApprox(first.views[i].pose, 1e-9)) << i;
    EXPECT_TRUE(back.views[i].registered_pose.isApprox(first.views[i].pose, 1e-8)) << i;
  }
  EXPECT_EQ(again.merged->size(), first.merged->size());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace snake_vision

namespace snake_vision {
namespace {

// test/data/capture_plate: 8 views of plate_behind_wall (5 good, a blinded one, one mostly of the wall, one whose FK
// pose is 60 mm off) rendered by snake_world's camera, decimated to 160 x 90, with the poses their registration gave
// when recorded. Registered again from the files with config/vision.yaml, every view is kept or left out as then,
// for the same reason, at the same pose (0.01 mm, 0.001 deg), and the merged model is the recorded one.
TEST(CaptureReplay, RecordedCaptureGivesTheSameModel) {
  const Capture rec = readCapture(SNAKE_VISION_TEST_DATA "/capture_plate");
  ASSERT_EQ(rec.views.size(), 8u);
  ASSERT_TRUE(rec.merged);
  const VisionOptions o = loadVisionOptions(SNAKE_VISION_CONFIG);
  const RegistrationResult r = registerViews(rec.views, o.registration);
  ASSERT_EQ(r.views.size(), rec.views.size());
  int used = 0;
  for (std::size_t i = 0; i < r.views.size(); ++i) {
    SCOPED_TRACE(rec.views[i].id);
    EXPECT_EQ(r.views[i].used, rec.views[i].used);
    EXPECT_EQ(r.views[i].reason, rec.views[i].reason);
    used += r.views[i].used ? 1 : 0;
    if (!rec.views[i].used) continue;
    const auto d = poseDifference(r.views[i].pose, rec.views[i].registered_pose);
    EXPECT_LT(d.first, 1e-5);
    EXPECT_LT(d.second, 1e-3 * M_PI / 180);
  }
  EXPECT_EQ(used, 5);
  for (const std::string id : {"blinded", "through_wall", "shifted_60mm"}) {
    for (const auto& v : r.views) {
      if (v.id == id) {
        EXPECT_FALSE(v.used) << id;
      }
    }
  }
  // The merged model: as many points (the voxel filter of the same points), each within 0.01 mm of the recorded one.
  ASSERT_EQ(r.merged->size(), rec.merged->size());
  const double worst = farthestFrom(*r.merged, *rec.merged);
  EXPECT_LT(worst, 1e-5);
}

}  // namespace
}  // namespace snake_vision
