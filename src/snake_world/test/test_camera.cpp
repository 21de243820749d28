// Ray-cast depth camera: geometry, the D435 noise model, grazing-angle dropouts, range limits, determinism.
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "snake_world/depth_camera.h"

namespace snake_world {
namespace {

/// A scene whose specimen sits far behind the camera, plus the given obstacles.
Scene sceneWith(const std::vector<SceneObject>& obstacles) {
  Scene s = parseScene(R"(
scene:
  name: test
  frame: odom
  specimen:
    name: plate
    pose: {xyz: [0, 0, -20]}
    shape: plate
    plate: {length: 0.3, width: 0.2, thickness: 0.02}
    material: {name: steel, c_l: 5900, c_s: 3230, density: 7850, attenuation: 2.3, reference_frequency: 5.0e6}
)");
  s.obstacles = obstacles;
  return s;
}

SceneObject plane(const Pose& pose, double size = 6.0) {
  SceneObject o;
  o.name = "plane";
  o.shape.type = ShapeType::kPlane;
  o.shape.size = Eigen::Vector3d(size, size, 0.0);
  o.pose = pose;
  return o;
}

/// Optical frame at @p position looking along world +x (x right = world -y, y down = world -z).
Pose lookingAlongX(const Eigen::Vector3d& position) {
  Pose p = Pose::Identity();
  p.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  p.translation() = position;
  return p;
}

TEST(Intrinsics, FromFieldOfView) {
  CameraOptions o;
  const Intrinsics k = intrinsicsFromFov(o);
  EXPECT_EQ(k.width, 1280);
  EXPECT_EQ(k.height, 720);
  EXPECT_NEAR(k.fx, 640.0 / std::tan(43.5 * M_PI / 180), 1e-9);
  EXPECT_NEAR(k.fy, 360.0 / std::tan(29.0 * M_PI / 180), 1e-9);
  EXPECT_DOUBLE_EQ(k.cx, 639.5);
  o.decimation = 4;
  const Intrinsics d = intrinsicsFromFov(o);
  EXPECT_EQ(d.width, 320);
  EXPECT_EQ(d.height, 180);
  EXPECT_NEAR(d.fx, k.fx / 4, 1e-9);
}

TEST(Options, ValidationNamesTheField) {
  CameraOptions o;
  o.max_range = 0.1;
  try {
    o.validate();
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "max_range");
  }
  o = CameraOptions();
  o.decimation = 0;
  EXPECT_THROW(o.validate(), ConfigError);
}

TEST(NoiseModel, D435Formula) {
  const CameraOptions o;
  const double f = 640.0 / std::tan(43.5 * M_PI / 180);
  const DepthNoiseModel m(o, f);
  EXPECT_NEAR(m.sigma(0.5), 0.25 * 0.08 / (f * 0.05), 1e-15);
  EXPECT_NEAR(m.sigma(1.0) / m.sigma(0.5), 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.dropoutProbability(0.0), 0.0);
  EXPECT_DOUBLE_EQ(m.dropoutProbability(o.dropout_start_angle), 0.0);
  EXPECT_NEAR(m.dropoutProbability(0.5 * M_PI), 1.0, 1e-12);
  EXPECT_GT(m.dropoutProbability(85 * M_PI / 180), m.dropoutProbability(80 * M_PI / 180));
}

TEST(Camera, PlaneAtHalfMetreMatchesTheNoiseModel) {
  // Camera at an arbitrary pose looking along +x at a plane 0.5 m ahead, full resolution.
  const Eigen::Vector3d eye(1.0, 2.0, 0.7);
  const Pose plane_pose = Pose(Eigen::Translation3d(eye + Eigen::Vector3d(0.5, 0, 0))) *
                          Eigen::AngleAxisd(-0.5 * M_PI, Eigen::Vector3d::UnitY());
  CameraOptions o;
  RayCastCamera camera(sceneWith({plane(plane_pose)}), o);
  OrganizedCloud cloud;
  camera.render(lookingAlongX(eye), &cloud);
  ASSERT_EQ(cloud.width, 1280);
  ASSERT_EQ(cloud.height, 720);
  const RenderStats& st = camera.lastStats();
  std::cout << "[ camera   ] 1280x720 plane: " << st.seconds * 1e3 << " ms/frame, " << st.rays / st.seconds / 1e6
            << " Mrays/s, " << 1.0 / st.seconds << " frames/s (" << o.threads << " threads)" << std::endl;

  double sum = 0.0, sum2 = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 < cloud.xyz.size(); i += 3) {
    if (!std::isfinite(cloud.xyz[i + 2])) continue;
    const double e = cloud.xyz[i + 2] - 0.5;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  // Every pixel sees the plane at incidence <= ~47 deg: no dropouts, all points valid.
  EXPECT_EQ(n, cloud.xyz.size() / 3);
  const double mean = sum / n, rms = std::sqrt(sum2 / n);
  const double expected = camera.noiseModel().sigma(0.5);
  std::cout << "[ camera   ] depth error mean " << mean * 1e3 << " mm, RMS " << rms * 1e3 << " mm (model "
            << expected * 1e3 << " mm)" << std::endl;
  EXPECT_LE(std::abs(mean), 0.5e-3);
  EXPECT_NEAR(rms / expected, 1.0, 0.2);
  EXPECT_NEAR(expected, 0.593e-3, 0.001e-3);

  // The points lie on their pixel rays: x / z and y / z are the normalised pixel coordinates.
  const Intrinsics& k = camera.intrinsics();
  const float* p = cloud.at(0, 0);
  EXPECT_NEAR(p[0] / p[2], -k.cx / k.fx, 1e-6);
  EXPECT_NEAR(p[1] / p[2], -k.cy / k.fy, 1e-6);
}

TEST(Camera, NoiseFreeDepthIsExact) {
  CameraOptions o;
  o.noise = false;
  o.decimation = 4;
  // Plane tilted 30 deg about the optical x axis, through (0, 0, 0.8).
  const Pose plane_pose = Pose(Eigen::Translation3d(0, 0, 0.8)) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX());
  RayCastCamera camera(sceneWith({plane(plane_pose)}), o);
  OrganizedCloud cloud;
  camera.render(Pose::Identity(), &cloud);
  const Eigen::Vector3d n = plane_pose.linear().col(2);
  double worst = 0.0;
  for (std::size_t i = 0; i + 2 < cloud.xyz.size(); i += 3) {
    if (!std::isfinite(cloud.xyz[i + 2])) continue;
    const Eigen::Vector3d q(cloud.xyz[i], cloud.xyz[i + 1], cloud.xyz[i + 2]);
    worst = std::max(worst, std::abs(n.dot(q - plane_pose.translation())));
  }
  EXPECT_LT(worst, 2e-6);
  EXPECT_GT(cloud.validCount(), cloud.xyz.size() / 3 / 2);
}

/// Sphere centre and radius minimising sum (|p - c| - r)^2: algebraic fit, then Gauss-Newton.
Eigen::Vector4d fitSphere(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::MatrixXd a(pts.size(), 4);
  Eigen::VectorXd b(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    a.row(i) << 2 * pts[i].x(), 2 * pts[i].y(), 2 * pts[i].z(), 1.0;
    b[i] = pts[i].squaredNorm();
  }
  const Eigen::Vector4d s = a.colPivHouseholderQr().solve(b);
  Eigen::Vector4d x(s[0], s[1], s[2], std::sqrt(s[3] + s.head<3>().squaredNorm()));
  for (int it = 0; it < 20; ++it) {
    Eigen::MatrixXd j(pts.size(), 4);
    Eigen::VectorXd r(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3d d = pts[i] - x.head<3>();
      const double len = d.norm();
      r[i] = len - x[3];
      j.row(i) << -d.transpose() / len, -1.0;
    }
    const Eigen::Vector4d step = j.colPivHouseholderQr().solve(-r);
    x += step;
    if (step.norm() < 1e-12) break;
  }
  return x;
}

TEST(Camera, SphereRadiusRecoveredByLeastSquares) {
  SceneObject sphere;
  sphere.name = "ball";
  sphere.shape.type = ShapeType::kSphere;
  sphere.shape.radius = 0.10;
  const Eigen::Vector3d centre(0.05, -0.03, 0.6);
  sphere.pose = Pose(Eigen::Translation3d(centre));
  CameraOptions o;
  o.decimation = 2;
  o.seed = 7;
  RayCastCamera camera(sceneWith({sphere}), o);
  OrganizedCloud cloud;
  camera.render(Pose::Identity(), &cloud);
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i + 2 < cloud.xyz.size(); i += 3) {
    if (std::isfinite(cloud.xyz[i + 2])) pts.emplace_back(cloud.xyz[i], cloud.xyz[i + 1], cloud.xyz[i + 2]);
  }
  ASSERT_GT(pts.size(), 1000u);
  const Eigen::Vector4d fit = fitSphere(pts);
  std::cout << "[ camera   ] sphere fit r = " << fit[3] * 1e3 << " mm from " << pts.size() << " points, centre error "
            << (fit.head<3>() - centre).norm() * 1e3 << " mm" << std::endl;
  EXPECT_NEAR(fit[3], 0.10, 1e-3);
  EXPECT_LT((fit.head<3>() - centre).norm(), 2e-3);
}

TEST(Camera, DropoutsFollowTheIncidenceAngle) {
  // Plane steeply inclined to the camera: the measured dropout count matches the sum of per-pixel probabilities.
  const Pose plane_pose =
      Pose(Eigen::Translation3d(0, 0, 1.0)) * Eigen::AngleAxisd(80.0 * M_PI / 180, Eigen::Vector3d::UnitY());
  CameraOptions o;
  o.decimation = 2;
  o.noise = false;
  RayCastCamera exact(sceneWith({plane(plane_pose, 20.0)}), o);
  OrganizedCloud truth;
  exact.render(Pose::Identity(), &truth);
  o.noise = true;
  RayCastCamera noisy(sceneWith({plane(plane_pose, 20.0)}), o);
  OrganizedCloud cloud;
  noisy.render(Pose::Identity(), &cloud);

  const Eigen::Vector3d n = plane_pose.linear().col(2);
  double expected = 0.0, variance = 0.0;
  std::size_t seen = 0, dropped = 0;
  for (std::size_t i = 0; i + 2 < truth.xyz.size(); i += 3) {
    if (!std::isfinite(truth.xyz[i + 2])) continue;
    const Eigen::Vector3d d = Eigen::Vector3d(truth.xyz[i], truth.xyz[i + 1], truth.xyz[i + 2]).normalized();
    const double p = noisy.noiseModel().dropoutProbability(std::acos(std::min(1.0, std::abs(n.dot(d)))));
    expected += p;
    variance += p * (1 - p);
    ++seen;
    if (!std::isfinite(cloud.xyz[i + 2])) ++dropped;
  }
  ASSERT_GT(seen, 10000u);
  std::cout << "[ camera   ] dropouts " << dropped << " of " << seen << ", expected " << expected << std::endl;
  EXPECT_GT(expected, 0.05 * seen);  // the test exercises the dropout model at all
  EXPECT_NEAR(static_cast<double>(dropped), expected, 5.0 * std::sqrt(variance) + 1.0);
}

TEST(Camera, RangeLimits) {
  CameraOptions o;
  o.decimation = 8;
  OrganizedCloud cloud;
  // Closer than the minimum range: no return, and nothing behind it shows through.
  RayCastCamera near(
      sceneWith({plane(Pose(Eigen::Translation3d(0, 0, 0.2))), plane(Pose(Eigen::Translation3d(0, 0, 0.6)))}), o);
  near.render(Pose::Identity(), &cloud);
  EXPECT_EQ(cloud.validCount(), 0u);
  RayCastCamera far(sceneWith({plane(Pose(Eigen::Translation3d(0, 0, 3.2)), 20.0)}), o);
  far.render(Pose::Identity(), &cloud);
  EXPECT_EQ(cloud.validCount(), 0u);
  RayCastCamera ok(sceneWith({plane(Pose(Eigen::Translation3d(0, 0, 2.5)), 20.0)}), o);
  ok.render(Pose::Identity(), &cloud);
  EXPECT_EQ(cloud.validCount(), cloud.xyz.size() / 3);
}

TEST(Camera, SeededAndIndependentOfThreadCount) {
  CameraOptions o;
  o.decimation = 4;
  const Scene scene = sceneWith({plane(Pose(Eigen::Translation3d(0, 0, 0.7)))});
  RayCastCamera a(scene, o);
  o.threads = 1;
  RayCastCamera b(scene, o);
  o.seed = 99;
  RayCastCamera c(scene, o);
  OrganizedCloud ca, cb, cc, ca2;
  a.render(Pose::Identity(), &ca);
  b.render(Pose::Identity(), &cb);
  c.render(Pose::Identity(), &cc);
  a.render(Pose::Identity(), &ca2);
  EXPECT_EQ(ca.xyz, cb.xyz);   // same seed, 2 threads vs 1
  EXPECT_NE(ca.xyz, cc.xyz);   // another seed
  EXPECT_NE(ca.xyz, ca2.xyz);  // the next frame draws new noise
}

/// Noise-free render of a shipped scene at 320 x 180; the output intrinsics go to @p k.
OrganizedCloud renderShippedScene(const std::string& file, const Pose& pose, Intrinsics* k) {
  CameraOptions o;
  o.decimation = 4;
  o.noise = false;
  RayCastCamera camera(loadScene(std::string(SNAKE_SCENES_DIR) + "/" + file), o);
  OrganizedCloud cloud;
  camera.render(pose, &cloud);
  *k = camera.intrinsics();
  return cloud;
}

TEST(Camera, SeesThePlateThroughTheWallHole) {
  Intrinsics k;
  // 0.35 m in front of the wall (x = 1.44 .. 1.46), on the hole axis.
  const OrganizedCloud cloud = renderShippedScene("plate_behind_wall.yaml", lookingAlongX({1.10, 0.0, 1.045}), &k);
  // Centre pixel: through the hole onto the weld cap (front face at x = 1.80, cap 2.5 mm proud, plate centre
  // z = 1.0, the ray at z = 1.045 hits the plate's face beside the cap).
  const float* centre = cloud.at(k.width / 2, k.height / 2);
  EXPECT_NEAR(centre[2], 1.80 - 1.10, 1e-3);
  // A pixel 20 deg to the side sees the wall's front face at depth 0.34 m.
  const int u = static_cast<int>(k.cx + k.fx * std::tan(20.0 * M_PI / 180));
  EXPECT_NEAR(cloud.at(u, k.height / 2)[2], 1.44 - 1.10, 1e-4);
}

TEST(Camera, WallIsWatertightAroundTheHole) {
  // Full resolution, noise-free, from off the hole axis: every ray meeting the wall's front plane outside the hole
  // returns that face (no ray slips through the tessellation), every ray through the hole goes past the wall.
  const Scene scene = loadScene(std::string(SNAKE_SCENES_DIR) + "/plate_behind_wall.yaml");
  CameraOptions o;
  o.noise = false;
  RayCastCamera camera(scene, o);
  OrganizedCloud cloud;
  const Eigen::Vector3d eye(1.10, 0.03, 1.02);
  camera.render(lookingAlongX(eye), &cloud);
  const double front = 1.44 - eye.x();
  std::size_t wall = 0, hole = 0, bad_wall = 0, bad_hole = 0;
  for (int v = 0; v < cloud.height; ++v) {
    for (int u = 0; u < cloud.width; ++u) {
      const float* p = cloud.at(u, v);
      // Where the pixel's ray crosses the front plane (odom y = -x_optical, z = -y_optical).
      const double xn = (u - camera.intrinsics().cx) / camera.intrinsics().fx;
      const double yn = (v - camera.intrinsics().cy) / camera.intrinsics().fy;
      const double y = eye.y() - front * xn, z = eye.z() - front * yn;
      const double r = std::hypot(y, z - 1.045);
      if (r > 0.075 + 1e-4 && std::abs(y) < 0.6 && z > 0.0 && z < 1.6) {
        ++wall;
        bad_wall += std::abs(p[2] - front) > 1e-4 ? 1 : 0;
      } else if (r < 0.075 - 1e-4) {
        ++hole;
        // Past the front face: onto the hole's bore (off-axis view) or beyond the wall.
        bad_hole += std::isfinite(p[2]) && p[2] < front - 1e-4 ? 1 : 0;
      }
    }
  }
  EXPECT_GT(wall, 500000u);
  EXPECT_GT(hole, 10000u);
  EXPECT_EQ(bad_wall, 0u);
  EXPECT_EQ(bad_hole, 0u);
}

TEST(Camera, RendersAnImportedMesh) {
  // The 100 mm STL cube (in mm, scaled on import), centred 0.6 m ahead: its front face at depth 0.55 m.
  SceneObject cube;
  cube.name = "cube";
  cube.shape.type = ShapeType::kMesh;
  cube.shape.mesh = std::make_shared<const TriangleMesh>(
      loadMeshFile(std::string(SNAKE_WORLD_TEST_DATA) + "/unit_cube_mm.stl", Eigen::Vector3d::Constant(0.001)));
  cube.pose = Pose(Eigen::Translation3d(0, 0, 0.6)) * Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ());
  const Scene with_mesh = sceneWith({cube});
  CameraOptions o;
  o.decimation = 4;
  o.noise = false;
  RayCastCamera camera(with_mesh, o);
  EXPECT_EQ(camera.triangleCount(), 12u + 12u);  // the cube and the specimen box
  OrganizedCloud cloud;
  camera.render(Pose::Identity(), &cloud);
  const Intrinsics& k = camera.intrinsics();
  EXPECT_NEAR(cloud.at(k.width / 2, k.height / 2)[2], 0.55, 1e-5);
  // The cube spans about +-50 mm / 0.55 m = +-5.2 deg: a pixel 10 deg off axis sees nothing.
  EXPECT_TRUE(std::isnan(cloud.at(static_cast<int>(k.cx + k.fx * std::tan(10.0 * M_PI / 180)), k.height / 2)[2]));
}

TEST(Camera, SeesThePipesGirthWeldThroughTheFrame) {
  Intrinsics k;
  // On the pipe's horizontal mid-plane (z = 1.0), 0.35 m before the weld cap's crown (x = 1.75 - 0.087).
  const double crown = 1.75 - 0.084 - 0.003;
  const OrganizedCloud cloud = renderShippedScene("pipe_girth_weld.yaml", lookingAlongX({crown - 0.35, 0.0, 1.0}), &k);
  // Centre column: the cap's crown (the ring is 16 mm wide, centred on the optical axis).
  const float* centre = cloud.at(k.width / 2, k.height / 2);
  EXPECT_NEAR(centre[2], 0.35, 2e-4);
  // 6 deg to the side (37 mm at 0.35 m): the bare pipe 3 mm further away, minus the curvature along y (none:
  // the pipe's axis runs along y), so 0.353 m.
  const int u = static_cast<int>(std::lround(k.cx + k.fx * std::tan(6.0 * M_PI / 180)));
  EXPECT_NEAR(cloud.at(u, k.height / 2)[2], 0.353, 2e-4);
  // Looking 10 deg up, the ray meets the pipe where its surface has turned away: farther than the crown.
  const int v = static_cast<int>(std::lround(k.cy - k.fy * std::tan(10.0 * M_PI / 180)));
  EXPECT_GT(cloud.at(k.width / 2, v)[2], 0.353);
}

}  // namespace
}  // namespace snake_world
