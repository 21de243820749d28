// The simulated 2-D lidar: options (the shipped file, its agreement with base.yaml's lidar mount, errors naming the
// key), ranges against analytic geometry in a box room with a doorway, REP-117 values, the noise statistics and
// the dropout rate against the model, the scan plane at the mounting height, seeded noise.
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "snake_world/lidar.h"
#include "snake_world/ray_scene.h"

namespace snake_world {
namespace {

using snake_common::OptionsError;
using snake_common::OptionsErrorKind;

const std::string kConfig = std::string(SNAKE_CONFIG_DIR) + "/sim_lidar.yaml";

// A box room, inside x in [-2, 3], y in [-1.5, 1.5], walls 0.1 m thick and 1 m tall; the east wall (x = 3.0 .. 3.1)
// has a doorway for |y| < 0.5, and beyond it a far wall segment (x = 6.0, |y| <= 0.3).  The specimen hangs far above
// the scan plane.  {{OBSTACLE}} is replaced by extra obstacles.
const char* kRoom = R"(
scene:
  name: box_room
  frame: odom
  specimen:
    name: plate
    pose: {xyz: [0.0, 0.0, 1.8]}
    shape: plate
    plate: {length: 0.3, width: 0.2, thickness: 0.02}
    material: {name: steel, c_l: 5900, c_s: 3230, density: 7850, attenuation: 2.3, reference_frequency: 5.0e6}
    defects:
      - {id: a, type: side_drilled_hole, position: [0, 0, 0.01], axis: [1, 0, 0], diameter: 0.002, length: 0.04}
  obstacles:
    - {name: south, type: box, pose: {xyz: [0.5, -1.55, 0.5]}, size: [5.2, 0.1, 1.0]}
    - {name: north, type: box, pose: {xyz: [0.5, 1.55, 0.5]}, size: [5.2, 0.1, 1.0]}
    - {name: west, type: box, pose: {xyz: [-2.05, 0.0, 0.5]}, size: [0.1, 3.2, 1.0]}
    - {name: east_south, type: box, pose: {xyz: [3.05, -1.05, 0.5]}, size: [0.1, 1.1, 1.0]}
    - {name: east_north, type: box, pose: {xyz: [3.05, 1.05, 0.5]}, size: [0.1, 1.1, 1.0]}
    - {name: far, type: box, pose: {xyz: [6.05, 0.0, 0.5]}, size: [0.1, 0.6, 1.0]}
{{OBSTACLE}})";

std::string room(const std::string& extra = "", bool closed = false) {
  std::string s = kRoom;
  std::string add = extra;
  // Closed: a full east wall (the doorway filled).
  if (closed) add += "    - {name: door, type: box, pose: {xyz: [3.05, 0.0, 0.5]}, size: [0.1, 1.0, 1.0]}\n";
  return s.replace(s.find("{{OBSTACLE}}"), 12, add);
}

LidarOptions fullCircle() {
  LidarOptions o;
  o.angle_min = -M_PI;
  o.angle_increment = 0.5 * M_PI / 180.0;
  o.angle_max = o.angle_min + 719 * o.angle_increment;
  o.mount = Pose::Identity();
  o.mount.translation() = Eigen::Vector3d(0.25, 0.0, 0.305);
  o.range_max = 20.0;
  return o;
}

Pose basePose(double x, double y, double yaw) {
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, 0.0);
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

/// The analytic first surface along a horizontal ray in kRoom: distance (inf if none), the incidence angle, and
/// whether the ray passes within @p margin of an edge (where the tessellated corners make the answer ambiguous).
struct Expected {
  double distance = std::numeric_limits<double>::infinity();
  double incidence = 0.0;
  bool near_edge = false;
};

Expected analytic(const Eigen::Vector2d& p, const Eigen::Vector2d& d, double margin) {
  Expected e;
  const double inf = std::numeric_limits<double>::infinity();
  // Inner faces of the closed part: x = -2, y = -1.5, y = 1.5, and x = 3 outside the doorway.
  const double tx_west = d.x() < 0 ? (-2.0 - p.x()) / d.x() : inf;
  const double tx_east = d.x() > 0 ? (3.0 - p.x()) / d.x() : inf;
  const double ty = d.y() > 0 ? (1.5 - p.y()) / d.y() : (d.y() < 0 ? (-1.5 - p.y()) / d.y() : inf);
  if (ty < std::min(tx_west, tx_east)) {
    e.distance = ty;
    e.incidence = std::acos(std::abs(d.y()));
    const double x = p.x() + ty * d.x();
    e.near_edge = x < -2.0 + margin || x > 3.0 - margin;
    return e;
  }
  if (tx_west < inf) {
    e.distance = tx_west;
    e.incidence = std::acos(std::abs(d.x()));
    e.near_edge = std::abs(std::abs(p.y() + tx_west * d.y()) - 1.5) < margin;
    return e;
  }
  const double y_door = p.y() + tx_east * d.y();
  if (std::abs(y_door) >= 0.5) {
    e.distance = tx_east;
    e.incidence = std::acos(std::abs(d.x()));
    e.near_edge = std::abs(std::abs(y_door) - 0.5) < margin || std::abs(std::abs(y_door) - 1.5) < margin;
    return e;
  }
  // Through the doorway: the jambs' sides (|y| = 0.5 for x in [3.0, 3.1]), then the far wall or nothing.
  const double y_out = p.y() + (3.1 - p.x()) / d.x() * d.y();
  if (std::abs(y_out) >= 0.5 - margin || std::abs(y_door) > 0.5 - margin) {
    e.near_edge = true;
    return e;
  }
  const double t_far = (6.0 - p.x()) / d.x();
  const double y_far = p.y() + t_far * d.y();
  e.near_edge = std::abs(std::abs(y_far) - 0.3) < margin;
  if (std::abs(y_far) <= 0.3) {
    e.distance = t_far;
    e.incidence = std::acos(std::abs(d.x()));
  }
  return e;
}

TEST(LidarOptions, ShippedFileLoads) {
  const LidarOptions o = loadLidarOptions(kConfig);
  EXPECT_EQ(o.frame, "laser");
  EXPECT_EQ(o.beamCount(), 541);
  EXPECT_GE(o.rate, 10.0);
  EXPECT_LE(o.rate, 15.0);
  EXPECT_TRUE(o.noise);
  // A TiM / RPLIDAR-class model: a centimetre plus about 1 % of the range.
  EXPECT_NEAR(lidarRangeSigma(o, 0.0), 0.01, 0.005);
  EXPECT_NEAR(lidarRangeSigma(o, 5.0) / 5.0, 0.01, 0.005);
}

TEST(LidarOptions, MountIsTheUrdfsLaserJoint) {
  // config/base.yaml's lidar generates the URDF's laser_joint; the simulated lidar sits at the same place.
  const LidarOptions o = loadLidarOptions(kConfig);
  const YAML::Node lidar = YAML::LoadFile(std::string(SNAKE_CONFIG_DIR) + "/base.yaml")["base"]["lidar"];
  ASSERT_TRUE(lidar) << "config/base.yaml has no base.lidar";
  EXPECT_EQ(lidar["frame"].as<std::string>(), o.frame);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(lidar["xyz"][i].as<double>(), o.mount.translation()[i]) << i;
  const Eigen::Vector3d rpy(lidar["rpy_deg"][0].as<double>(), lidar["rpy_deg"][1].as<double>(),
                            lidar["rpy_deg"][2].as<double>());
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(rpy.z() * M_PI / 180, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rpy.y() * M_PI / 180, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rpy.x() * M_PI / 180, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_LT((r - o.mount.linear()).norm(), 1e-12);
  // On top of the base body (config/base.yaml height), below the arm.
  EXPECT_GT(o.mount.translation().z(), 0.255);
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Loads the shipped file with @p from replaced by @p to; returns the error's key path ("" if it loads).
std::string refusedKey(const std::string& from, const std::string& to,
                       OptionsErrorKind kind = OptionsErrorKind::kOutOfRange) {
  std::string text = readFile(kConfig);
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at == std::string::npos) return "";
  text.replace(at, from.size(), to);
  const std::string path = testing::TempDir() + "/edited_sim_lidar.yaml";
  std::ofstream(path) << text;
  try {
    loadLidarOptions(path);
  } catch (const OptionsError& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_EQ(e.file(), path) << e.what();
    return e.keyPath();
  }
  return "";
}

TEST(LidarOptions, ErrorsNameTheKey) {
  EXPECT_EQ(refusedKey("rate_hz: 15.0", "rate_hz: 0.0"), "sim_lidar.rate_hz");
  EXPECT_EQ(refusedKey("angle_increment_deg: 0.5", "angle_increment_deg: 0.7"), "sim_lidar.scan.angle_max_deg");
  EXPECT_EQ(refusedKey("angle_increment_deg: 0.5", "angle_increment_deg: -0.5"), "sim_lidar.scan.angle_increment_deg");
  EXPECT_EQ(refusedKey("range_min_m: 0.05", "range_min_m: 30.0"), "sim_lidar.scan.range_min_m");
  EXPECT_EQ(refusedKey("dropout_probability: 0.005", "dropout_probability: 1.0"),
            "sim_lidar.noise.dropout_probability");
  EXPECT_EQ(refusedKey("max_incidence_deg: 85.0", "max_incidence_deg: 95.0"), "sim_lidar.max_incidence_deg");
  EXPECT_EQ(refusedKey("range_max_m: 20.0", "range_max_m: far", OptionsErrorKind::kWrongType),
            "sim_lidar.scan.range_max_m");
  EXPECT_EQ(refusedKey("    enabled: true", "    enabled: true\n    colour: red", OptionsErrorKind::kUnknownKey),
            "sim_lidar.noise.colour");
  EXPECT_EQ(refusedKey("  frame: laser", "  frame_id: laser", OptionsErrorKind::kMissing), "sim_lidar.frame");
}

TEST(RayScene, HitNamesTheSolidAndItsNormal) {
  const Scene scene = parseScene(room());
  const RayScene rays(scene);
  const RayHit hit = rays.cast(Eigen::Vector3d(0.0, 0.0, 0.3), Eigen::Vector3d::UnitX() * -1.0, 10.0);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.distance, 2.0, 1e-5);
  EXPECT_EQ(rays.objectNames().at(static_cast<std::size_t>(hit.object)), "west");
  EXPECT_NEAR(std::abs(hit.normal.x()), 1.0, 1e-6);
  EXPECT_FALSE(rays.cast(Eigen::Vector3d(0.0, 0.0, 0.3), Eigen::Vector3d::UnitX() * -1.0, 1.5).hit);
  EXPECT_FALSE(rays.cast(Eigen::Vector3d(0.0, 0.0, 1.2), Eigen::Vector3d::UnitX(), 10.0).hit);  // above the walls
}

TEST(Lidar, RangesMatchTheAnalyticRoom) {
  LidarOptions o = fullCircle();
  o.noise = false;
  RayCastLidar lidar(parseScene(room()), o);
  ASSERT_EQ(lidar.beamCount(), 720);
  int checked = 0, grazing = 0, far_wall = 0, through_door_to_nothing = 0, skipped = 0;
  // In the middle, turned 20 deg (beams through the doorway), and 0.1 m from the south wall (grazing beams).
  for (const Pose& base : {basePose(0.3, -0.2, 20.0 * M_PI / 180.0), basePose(0.0, -1.4, 0.0)}) {
    LidarScan scan;
    lidar.scan(base, &scan);
    ASSERT_EQ(scan.ranges.size(), 720u);
    const Eigen::Vector2d origin = (base * o.mount).translation().head<2>();
    const double yaw = std::atan2(base.linear()(1, 0), base.linear()(0, 0));
    for (int i = 0; i < lidar.beamCount(); ++i) {
      const double a = yaw + o.angle_min + i * o.angle_increment;
      const Expected e = analytic(origin, Eigen::Vector2d(std::cos(a), std::sin(a)), 0.02);
      const double incidence_margin = std::abs(e.incidence - o.max_incidence);
      if (e.near_edge || (std::isfinite(e.distance) && incidence_margin < 0.2 * M_PI / 180)) {
        ++skipped;
        continue;
      }
      SCOPED_TRACE("beam " + std::to_string(i) + " from (" + std::to_string(origin.x()) + ", " +
                   std::to_string(origin.y()) + ")");
      if (!std::isfinite(e.distance)) {
        EXPECT_EQ(scan.ranges[i], std::numeric_limits<float>::infinity());
        EXPECT_EQ(scan.status[i], BeamStatus::kNoReturn);
        ++through_door_to_nothing;
      } else if (e.incidence > o.max_incidence) {
        EXPECT_TRUE(std::isnan(scan.ranges[i])) << scan.ranges[i];
        EXPECT_EQ(scan.status[i], BeamStatus::kGrazing);
        EXPECT_NEAR(scan.truth[i], e.distance, 1e-4);
        ++grazing;
      } else {
        EXPECT_NEAR(scan.ranges[i], e.distance, 1e-4);
        EXPECT_EQ(scan.status[i], BeamStatus::kReturn);
        if (e.distance > 5.0) ++far_wall;
      }
      ++checked;
    }
    EXPECT_EQ(scan.dropouts, 0u);
    EXPECT_EQ(scan.returns + scan.no_returns + scan.grazing + scan.too_close + scan.dropouts, scan.ranges.size());
  }
  std::printf(
      "[ figures  ] %d of 1440 beams against the analytic room (%d near edges skipped): %d through the door "
      "to the far wall, %d through it to nothing, %d lost at grazing incidence\n",
      checked, skipped, far_wall, through_door_to_nothing, grazing);
  EXPECT_GE(checked, 1350);
  EXPECT_GE(far_wall, 5);
  EXPECT_GE(through_door_to_nothing, 10);
  EXPECT_GE(grazing, 4);
}

TEST(Lidar, RangeLimitsFollowRep117) {
  LidarOptions o = fullCircle();
  o.noise = false;
  o.range_min = 0.3;
  o.range_max = 2.5;
  // A post 0.2 m ahead of the laser: closer than range_min.
  RayCastLidar lidar(parseScene(room("    - {name: post, type: box, pose: {xyz: [0.45, 0.0, 0.5]}, "
                                     "size: [0.02, 0.02, 1.0]}\n")),
                     o);
  LidarScan scan;
  lidar.scan(basePose(0.0, 0.0, 0.0), &scan);
  const int forward = 360;  // angle 0
  EXPECT_NEAR(o.angle_min + forward * o.angle_increment, 0.0, 1e-12);
  EXPECT_EQ(scan.ranges[forward], -std::numeric_limits<float>::infinity());
  EXPECT_EQ(scan.status[forward], BeamStatus::kTooClose);
  EXPECT_NEAR(scan.truth[forward], 0.19, 1e-4);
  // The west wall 2.25 m behind the laser is within range.
  EXPECT_NEAR(scan.ranges[0], 2.25, 1e-4);
  const int north = 540;  // +90 deg: the north wall 1.5 m away
  EXPECT_NEAR(scan.ranges[north], 1.5, 1e-4);
  const int east_north = 360 + 2 * 30;  // +30 deg: the north wall 1.5 / sin(30) = 3.0 m away, beyond range_max
  EXPECT_EQ(scan.ranges[east_north], std::numeric_limits<float>::infinity());
  EXPECT_EQ(scan.status[east_north], BeamStatus::kNoReturn);
  EXPECT_TRUE(std::isinf(scan.truth[east_north]));
}

TEST(Lidar, NoiseFollowsTheModel) {
  LidarOptions o = fullCircle();
  o.dropout_probability = 0.0;
  o.range_std = 0.01;
  o.range_std_fraction = 0.01;
  RayCastLidar lidar(parseScene(room("", true)), o);
  double n = 0, sum = 0, sum2 = 0, near_n = 0, near_sum2 = 0, far_n = 0, far_sum2 = 0;
  LidarScan scan;
  for (int r = 0; r < 200; ++r) {
    lidar.scan(basePose(0.2 * (r % 5) - 0.4, 0.1 * (r % 7) - 0.3, 0.05 * r), &scan);
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      if (scan.status[i] != BeamStatus::kReturn) continue;
      const double z = (scan.ranges[i] - scan.truth[i]) / lidar.rangeSigma(scan.truth[i]);
      n += 1, sum += z, sum2 += z * z;
      if (scan.truth[i] < 1.6) near_n += 1, near_sum2 += z * z;
      if (scan.truth[i] > 2.5) far_n += 1, far_sum2 += z * z;
    }
  }
  const double mean = sum / n;
  const double std = std::sqrt(sum2 / n - mean * mean);
  std::printf(
      "[ figures  ] range noise over %.0f returns: normalised error mean %.4f, std %.4f (model 0, 1); "
      "near (< 1.6 m, %.0f) std %.4f, far (> 2.5 m, %.0f) std %.4f\n",
      n, mean, std, near_n, std::sqrt(near_sum2 / near_n), far_n, std::sqrt(far_sum2 / far_n));
  EXPECT_GT(n, 100000);
  EXPECT_NEAR(mean, 0.0, 0.02);
  EXPECT_NEAR(std, 1.0, 0.1);
  // Range-dependent: the normalised spread holds near and far alike.
  EXPECT_NEAR(std::sqrt(near_sum2 / near_n), 1.0, 0.1);
  EXPECT_NEAR(std::sqrt(far_sum2 / far_n), 1.0, 0.1);
  EXPECT_EQ(scan.dropouts, 0u);
}

TEST(Lidar, DropoutRateFollowsTheOption) {
  LidarOptions o = fullCircle();
  o.dropout_probability = 0.05;
  RayCastLidar lidar(parseScene(room("", true)), o);
  double returns = 0, dropouts = 0;
  LidarScan scan;
  for (int r = 0; r < 200; ++r) {
    lidar.scan(basePose(0.0, 0.0, 0.03 * r), &scan);
    returns += static_cast<double>(scan.returns);
    dropouts += static_cast<double>(scan.dropouts);
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      if (scan.status[i] == BeamStatus::kDropout) {
        EXPECT_TRUE(std::isnan(scan.ranges[i]));
      }
    }
  }
  const double rate = dropouts / (returns + dropouts);
  std::printf("[ figures  ] dropouts %.0f of %.0f returns: %.4f (option 0.05)\n", dropouts, returns + dropouts, rate);
  EXPECT_NEAR(rate, 0.05, 0.005);

  // Without noise: no dropouts at all.
  o.noise = false;
  RayCastLidar exact(parseScene(room("", true)), o);
  exact.scan(basePose(0.0, 0.0, 0.0), &scan);
  EXPECT_EQ(scan.dropouts, 0u);
}

TEST(Lidar, ScansAtItsMountingHeight) {
  // A 0.20 m tall box 1 m ahead: below a scan plane at 0.305 m, in one at 0.10 m.  A shelf board from 0.5 to
  // 0.6 m over the same place is above both.
  const std::string obstacles =
      "    - {name: low_box, type: box, pose: {xyz: [1.5, 0.0, 0.10]}, size: [0.2, 0.6, 0.20]}\n"
      "    - {name: board, type: box, pose: {xyz: [1.5, 0.0, 0.55]}, size: [0.2, 0.6, 0.10]}\n";
  LidarOptions o = fullCircle();
  o.noise = false;
  const int forward = 360;
  LidarScan scan;
  {
    RayCastLidar lidar(parseScene(room(obstacles, true)), o);
    lidar.scan(basePose(0.0, 0.0, 0.0), &scan);
    EXPECT_NEAR(scan.ranges[forward], 3.0 - 0.25, 1e-4) << "the low box and the board are not in the scan plane";
  }
  {
    o.mount.translation().z() = 0.10;
    RayCastLidar lidar(parseScene(room(obstacles, true)), o);
    lidar.scan(basePose(0.0, 0.0, 0.0), &scan);
    EXPECT_NEAR(scan.ranges[forward], 1.4 - 0.25, 1e-4) << "the low box is in a scan plane at 0.10 m";
  }
  {
    // The mounting yaw turns the scan: laser x along the base's +y, so beam 0 deg meets the north wall.
    o.mount.translation().z() = 0.305;
    o.mount.linear() = Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    RayCastLidar lidar(parseScene(room(obstacles, true)), o);
    lidar.scan(basePose(0.0, 0.0, 0.0), &scan);
    EXPECT_NEAR(scan.ranges[forward], 1.5, 1e-4);
  }
}

TEST(Lidar, SeededNoise) {
  LidarOptions o = fullCircle();
  o.dropout_probability = 0.02;
  const Scene scene = parseScene(room("", true));
  RayCastLidar a(scene, o), b(scene, o);
  LidarScan sa, sb;
  for (int r = 0; r < 3; ++r) {
    a.scan(basePose(0.0, 0.0, 0.0), &sa);
    b.scan(basePose(0.0, 0.0, 0.0), &sb);
    for (std::size_t i = 0; i < sa.ranges.size(); ++i) {
      if (std::isnan(sa.ranges[i])) {
        EXPECT_TRUE(std::isnan(sb.ranges[i]));
      } else {
        EXPECT_EQ(sa.ranges[i], sb.ranges[i]);
      }
    }
  }
  EXPECT_EQ(a.revolutions(), 3u);
  o.seed = 2;
  RayCastLidar c(scene, o);
  LidarScan sc;
  c.scan(basePose(0.0, 0.0, 0.0), &sc);
  a.scan(basePose(0.0, 0.0, 0.0), &sa);  // revolution 3 of seed 1
  int differ = 0;
  for (std::size_t i = 0; i < sa.ranges.size(); ++i) differ += sa.ranges[i] != sc.ranges[i] ? 1 : 0;
  EXPECT_GT(differ, 600);
}

TEST(Lidar, ShippedOptionsInThePlantRoom) {
  const LidarOptions o = loadLidarOptions(kConfig);
  RayCastLidar lidar(loadScene(std::string(SNAKE_SCENES_DIR) + "/plant_room.yaml"), o);
  LidarScan scan;
  lidar.scan(basePose(0.0, 0.0, 0.0), &scan);
  ASSERT_EQ(scan.ranges.size(), 541u);
  // Closed room: every beam meets a wall or an obstacle (a few lost at grazing incidence or at random).
  EXPECT_EQ(scan.no_returns, 0u);
  EXPECT_GE(scan.returns, 500u);
  // Straight ahead (beam 270 = 0 deg) from the laser at x = 0.25: the crate's face at x = 5.1.
  EXPECT_NEAR(scan.truth[270], 4.85, 1e-4);
  EXPECT_LT(scan.seconds, 0.02) << "one revolution should take well under a scan period";
}

}  // namespace
}  // namespace snake_world
