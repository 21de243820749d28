// Scene files load with the documented geometry; malformed scenes fail naming the key; tessellations are closed
// and accurate.
#include <dirent.h>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "snake_world/ray_scene.h"
#include "snake_world/scene.h"

namespace snake_world {
namespace {

std::vector<std::string> sceneFiles() {
  std::vector<std::string> out;
  DIR* dir = opendir(SNAKE_SCENES_DIR);
  if (dir == nullptr) return out;
  while (dirent* e = readdir(dir)) {
    const std::string name = e->d_name;
    if (name.size() > 5 && name.substr(name.size() - 5) == ".yaml") {
      out.push_back(std::string(SNAKE_SCENES_DIR) + "/" + name);
    }
  }
  closedir(dir);
  return out;
}

TEST(SceneFiles, EveryShippedSceneLoads) {
  const std::vector<std::string> files = sceneFiles();
  ASSERT_GE(files.size(), 2u) << "expected the shipped scenes in " << SNAKE_SCENES_DIR;
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    Scene scene;
    ASSERT_NO_THROW(scene = loadScene(f));
    EXPECT_EQ(scene.frame, "odom");
    EXPECT_FALSE(scene.specimen.defects.empty());
    for (const Defect& d : scene.specimen.defects) EXPECT_TRUE(scene.specimen.contains(d.position)) << d.id;
    const Eigen::Vector3d p = scene.specimen.pose.translation();
    EXPECT_NEAR(p.z(), 1.0, 0.1);
    // The work-cell scenes have the specimen just ahead of the robot (the floor plans plant_room* far away:
    // PlantRoom).
    if (scene.name.rfind("plant_room", 0) != 0) {
      EXPECT_GE(p.x(), 1.5);
      EXPECT_LE(p.x(), 1.9);
    }
    for (const SceneObject& o : scene.objects()) {
      const TriangleMesh m = tessellate(o.shape, scene.chord_tolerance);
      EXPECT_FALSE(m.triangles.empty()) << o.name;
    }
  }
}

TEST(SceneFiles, PlateBehindWall) {
  const Scene s = loadScene(std::string(SNAKE_SCENES_DIR) + "/plate_behind_wall.yaml");
  EXPECT_EQ(s.specimen.shape, SpecimenShape::kPlate);
  EXPECT_DOUBLE_EQ(s.specimen.length, 0.300);
  EXPECT_DOUBLE_EQ(s.specimen.width, 0.200);
  EXPECT_DOUBLE_EQ(s.specimen.thickness, 0.020);
  EXPECT_TRUE(s.specimen.weld.present);
  EXPECT_DOUBLE_EQ(s.specimen.material.c_l, 5900.0);
  EXPECT_DOUBLE_EQ(s.specimen.material.c_s, 3230.0);
  // Specimen z (into the plate) points away from the robot (+x in odom).
  EXPECT_NEAR((s.specimen.pose.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-12);
  const SceneObject* wall = nullptr;
  for (const SceneObject& o : s.obstacles) {
    if (o.name == "wall") wall = &o;
  }
  ASSERT_NE(wall, nullptr);
  EXPECT_EQ(wall->shape.type, ShapeType::kWallWithHole);
  EXPECT_DOUBLE_EQ(wall->shape.hole_radius, 0.075);
  // The hole centre lies on the straight arm's axis (y = 0, z = 1.045 m) and the wall in front of the plate.
  const Eigen::Vector2d& c = wall->shape.hole_center;
  const Eigen::Vector3d hole = wall->pose * Eigen::Vector3d(c.x(), c.y(), 0.0);
  EXPECT_NEAR(hole.y(), 0.0, 1e-12);
  EXPECT_NEAR(hole.z(), 1.045, 1e-12);
  EXPECT_LT(hole.x(), s.specimen.pose.translation().x());
  bool sdh = false, fbh = false, notch = false;
  for (const Defect& d : s.specimen.defects) {
    sdh |= d.type == DefectType::kSideDrilledHole;
    fbh |= d.type == DefectType::kFlatBottomHole;
    notch |= d.type == DefectType::kNotch;
    if (d.type != DefectType::kNotch) {
      EXPECT_GE(d.diameter, 0.001);
      EXPECT_LE(d.diameter, 0.003);
    }
  }
  EXPECT_TRUE(sdh && fbh && notch);
}

TEST(SceneFiles, PipeGirthWeld) {
  const Scene s = loadScene(std::string(SNAKE_SCENES_DIR) + "/pipe_girth_weld.yaml");
  EXPECT_EQ(s.specimen.shape, SpecimenShape::kPipe);
  EXPECT_DOUBLE_EQ(s.specimen.outer_diameter, 0.168);
  EXPECT_DOUBLE_EQ(s.specimen.thickness, 0.011);
  const std::vector<SceneObject> objects = s.objects();
  ASSERT_GE(objects.size(), 2u);
  EXPECT_EQ(objects[0].role, ObjectRole::kSpecimen);
  EXPECT_EQ(objects[0].shape.type, ShapeType::kTube);
  EXPECT_DOUBLE_EQ(objects[0].shape.inner_radius, 0.084 - 0.011);
  EXPECT_EQ(objects[1].role, ObjectRole::kWeld);
  EXPECT_NEAR(objects[1].shape.radius, 0.084 + 0.003, 1e-12);
  // The pipe axis (specimen x) runs along odom y.
  EXPECT_NEAR((s.specimen.pose.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
}

const SceneObject& object(const Scene& s, const std::string& name) {
  for (const SceneObject& o : s.obstacles) {
    if (o.name == name) return o;
  }
  throw std::runtime_error("no obstacle " + name);
}

// The navigation floor plan: the part (plate, its wall with the hole and its post) at plate_behind_wall's geometry
// shifted to the work pose (3.0, 4.3) of the base, >= 3 m from the start and out of its direct line of sight.
TEST(SceneFiles, PlantRoom) {
  const Scene s = loadScene(std::string(SNAKE_SCENES_DIR) + "/plant_room.yaml");
  const Scene cell = loadScene(std::string(SNAKE_SCENES_DIR) + "/plate_behind_wall.yaml");
  const Pose work = Pose(Eigen::Translation3d(3.0, 4.3, 0.0));
  const auto same = [](const Pose& a, const Pose& b) { return (a.matrix() - b.matrix()).norm() < 1e-9; };
  EXPECT_TRUE(same(s.specimen.pose, work * cell.specimen.pose));
  for (const char* name : {"wall", "plate_post"}) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(same(object(s, name).pose, work * object(cell, name).pose));
    EXPECT_EQ(object(s, name).shape.type, object(cell, name).shape.type);
    EXPECT_EQ(object(s, name).shape.size, object(cell, name).shape.size);
  }
  EXPECT_DOUBLE_EQ(object(s, "wall").shape.hole_radius, object(cell, "wall").shape.hole_radius);
  // The start (the origin) is >= 3 m from the work pose and the part.
  EXPECT_GE(work.translation().head<2>().norm(), 3.0);
  EXPECT_GE(s.specimen.pose.translation().head<2>().norm(), 3.0);

  // Out of direct line: every ray from the robot's footprint at the start (lidar, camera and mast heights) to a
  // point of the part (plate face, wall corners and hole) meets another solid first.
  const RayScene rays(s);
  const SceneObject& wall = object(s, "wall");
  const Eigen::Vector3d hole = wall.pose * Eigen::Vector3d(wall.shape.hole_center.x(), wall.shape.hole_center.y(), 0);
  EXPECT_NEAR((hole - work * Eigen::Vector3d(1.45, 0.0, 1.045)).norm(), 0.0, 1e-9) << "hole on the arm's axis";
  std::vector<Eigen::Vector3d> targets = {s.specimen.pose.translation(), hole};
  for (double wx : {-0.6, 0.6}) {
    for (double wy : {-0.8, 0.8}) targets.push_back(wall.pose * Eigen::Vector3d(wx, wy, 0.0));
  }
  int blocked = 0, rays_cast = 0;
  for (double x : {-0.33, 0.0, 0.33}) {
    for (double y : {-0.25, 0.0, 0.25}) {
      for (double z : {0.305, 1.045, 1.6}) {
        const Eigen::Vector3d from(x, y, z);
        for (const Eigen::Vector3d& to : targets) {
          const double d = (to - from).norm();
          const RayHit hit = rays.cast(from, (to - from) / d, d - 0.05);
          ++rays_cast;
          if (hit.hit) ++blocked;
          EXPECT_TRUE(hit.hit) << "line of sight from " << from.transpose() << " to " << to.transpose();
        }
      }
    }
  }
  EXPECT_EQ(blocked, rays_cast);
  // ... and the straight arm at the start (along +x at 1.045 m, 1.5 m with the feed) is clear of everything.
  EXPECT_FALSE(rays.cast(Eigen::Vector3d(0.12, 0.0, 1.045), Eigen::Vector3d::UnitX(), 2.5).hit);
}

const char* kGoodScene = R"(
scene:
  name: t
  frame: odom
  specimen:
    name: plate
    pose: {xyz: [1.0, 0, 1.0]}
    shape: plate
    plate: {length: 0.3, width: 0.2, thickness: 0.02}
    material: {name: steel, c_l: 5900, c_s: 3230, density: 7850, attenuation: 2.3, reference_frequency: 5.0e6}
    defects:
      - {id: a, type: side_drilled_hole, position: [0, 0, 0.01], axis: [1, 0, 0], diameter: 0.002, length: 0.04}
  obstacles:
    - {name: wall, type: wall_with_hole, pose: {xyz: [0.5, 0, 1.0], rpy_deg: [0, 90, 0]}, size: [1, 1, 0.02],
       hole_diameter: 0.15}
)";

std::string replaced(const std::string& from, const std::string& to) {
  std::string s = kGoodScene;
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

using snake_common::OptionsError;
using snake_common::OptionsErrorKind;

/// Expects one OptionsError of @p kind naming the source and the key path @p key.
void expectKeyError(const std::string& yaml, const std::string& key,
                    OptionsErrorKind kind = OptionsErrorKind::kOutOfRange) {
  try {
    parseScene(yaml, ".", "edited_scene.yaml");
    ADD_FAILURE() << "no error, expected one naming " << key;
  } catch (const OptionsError& e) {
    EXPECT_EQ(e.keyPath(), key) << e.what();
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("edited_scene.yaml: " + key, 0), 0u) << e.what();
  }
}

TEST(SceneParse, GoodSceneParses) {
  const Scene s = parseScene(kGoodScene);
  EXPECT_EQ(s.obstacles.size(), 1u);
  EXPECT_FALSE(s.specimen.weld.present);
  EXPECT_DOUBLE_EQ(s.specimen.material.attenuation_exponent, 1.0);
}

TEST(SceneParse, BadValuesNameTheirKey) {
  constexpr OptionsErrorKind kType = OptionsErrorKind::kWrongType;
  constexpr OptionsErrorKind kMissing = OptionsErrorKind::kMissing;
  expectKeyError(replaced("thickness: 0.02", "thickness: -0.02"), "scene.specimen.plate.thickness");
  expectKeyError(replaced("c_s: 3230", "c_s: 6000"), "scene.specimen.material.c_s");
  expectKeyError(replaced("density: 7850, ", ""), "scene.specimen.material.density", kMissing);
  expectKeyError(replaced("hole_diameter: 0.15", "hole_diameter: abc"), "scene.obstacles[0].hole_diameter", kType);
  expectKeyError(replaced("hole_diameter: 0.15", "hole_diameter: 1.5"), "scene.obstacles[0].hole_center");
  expectKeyError(replaced("type: wall_with_hole", "type: torus"), "scene.obstacles[0].type");
  expectKeyError(replaced("size: [1, 1, 0.02]", "size: [1, 1]"), "scene.obstacles[0].size");
  expectKeyError(replaced("axis: [1, 0, 0]", "axis: [0, 0, 0]"), "scene.specimen.defects[0].axis");
  // An SDH 40 mm long at x = 0.14 sticks out of a 300 mm plate.
  expectKeyError(replaced("position: [0, 0, 0.01]", "position: [0.14, 0, 0.01]"), "scene.specimen.defects[0].position");
  expectKeyError(replaced("shape: plate", "shape: cone"), "scene.specimen.shape");
  expectKeyError(replaced("frame: odom", "frame: [1]"), "scene.frame", kType);
  expectKeyError(replaced("xyz: [1.0, 0, 1.0]", "xyz: [1.0, 0, .nan]"), "scene.specimen.pose.xyz[2]");
  expectKeyError("scene: {name: x}", "scene.frame", kMissing);
  expectKeyError("{{{", "", OptionsErrorKind::kFile);
}

TEST(SceneParse, UnknownKeysAreRefused) {
  constexpr OptionsErrorKind kUnknown = OptionsErrorKind::kUnknownKey;
  expectKeyError(std::string(kGoodScene) + "extra: 1\n", "extra", kUnknown);
  expectKeyError(replaced("  frame: odom", "  frame: odom\n  fram: map"), "scene.fram", kUnknown);
  expectKeyError(replaced("hole_diameter: 0.15", "hole_diameter: 0.15, radius: 0.1"), "scene.obstacles[0].radius",
                 kUnknown);
  expectKeyError(replaced("length: 0.04}", "length: 0.04, height: 0.001}"), "scene.specimen.defects[0].height",
                 kUnknown);
  expectKeyError(replaced("pose: {xyz: [1.0, 0, 1.0]}", "pose: {xyz: [1.0, 0, 1.0], rpy: [0, 0, 0]}"),
                 "scene.specimen.pose.rpy", kUnknown);
  // The other shape's dimensions beside the chosen one are a mistake, not ignored.
  expectKeyError(replaced("    plate: {", "    pipe: {length: 1}\n    plate: {"), "scene.specimen.pipe", kUnknown);
  expectKeyError(replaced("reference_frequency: 5.0e6}", "reference_frequency: 5.0e6, attenuation_exp: 1}"),
                 "scene.specimen.material.attenuation_exp", kUnknown);
}

TEST(SceneParse, DuplicateNamesAreInvalid) {
  expectKeyError(replaced("  obstacles:\n",
                          "  obstacles:\n    - {name: wall, type: sphere, pose: {xyz: [3, 0, 0]}, "
                          "radius: 0.1}\n"),
                 "scene.obstacles[1].name", OptionsErrorKind::kInvalid);
}

TEST(SceneParse, MeshEntryImportsWithAssimp) {
  const std::string yaml =
      replaced("  obstacles:\n",
               "  obstacles:\n    - {name: cube, type: mesh, pose: {xyz: [2, 0, 0]}, file: unit_cube_mm.stl, "
               "scale: [0.001, 0.001, 0.001]}\n");
  const Scene s = parseScene(yaml, SNAKE_WORLD_TEST_DATA);
  ASSERT_EQ(s.obstacles.size(), 2u);
  ASSERT_TRUE(s.obstacles[0].shape.mesh);
  EXPECT_EQ(s.obstacles[0].shape.mesh->triangles.size(), 12u);
  EXPECT_NEAR(s.obstacles[0].shape.mesh->area(), 6 * 0.1 * 0.1, 1e-9);
  expectKeyError(replaced("  obstacles:\n",
                          "  obstacles:\n    - {name: cube, type: mesh, pose: {xyz: [2, 0, 0]}, "
                          "file: missing.stl}\n"),
                 "scene.obstacles[0].file", OptionsErrorKind::kInvalid);
}

TEST(Tessellation, AreasMatchTheSolids) {
  const double tol = 5e-5;
  EXPECT_NEAR(boxMesh({0.1, 0.2, 0.3}).area(), 2 * (0.02 + 0.03 + 0.06), 1e-12);
  const double r = 0.084, ri = 0.073, l = 0.8;
  const double tube = 2 * M_PI * (r + ri) * l + 2 * M_PI * (r * r - ri * ri);
  EXPECT_NEAR(tubeMesh(r, ri, l, tol).area() / tube, 1.0, 2e-3);
  EXPECT_NEAR(sphereMesh(0.1, tol).area() / (4 * M_PI * 0.01), 1.0, 2e-3);
  const double wall = 2 * (1.2 * 1.6 - M_PI * 0.075 * 0.075) + 2 * M_PI * 0.075 * 0.02 + 2 * (1.2 + 1.6) * 0.02;
  EXPECT_NEAR(wallWithHoleMesh(1.2, 1.6, 0.02, 0.075, {0.0, 0.245}, tol).area() / wall, 1.0, 1e-4);
  // Chord tolerance: the inscribed polygon stays within tol of the circle.
  const int n = circleSegments(r, tol);
  EXPECT_LE(r * (1 - std::cos(M_PI / n)), tol);
}

TEST(Tessellation, SolidsAreClosedAndOutwardWound) {
  // The divergence-theorem volume only matches when the surface is closed and consistently wound outwards.
  const double tol = 2e-5;
  EXPECT_NEAR(boxMesh({0.1, 0.2, 0.3}).volume(), 0.006, 1e-12);
  EXPECT_NEAR(cylinderMesh(0.05, 0.4, tol).volume() / (M_PI * 0.0025 * 0.4), 1.0, 2e-3);
  EXPECT_NEAR(tubeMesh(0.084, 0.073, 0.8, tol).volume() / (M_PI * (0.084 * 0.084 - 0.073 * 0.073) * 0.8), 1.0, 2e-3);
  EXPECT_NEAR(sphereMesh(0.1, tol).volume() / (4.0 / 3.0 * M_PI * 1e-3), 1.0, 2e-3);
  // Hole off centre and close to one edge, so the ring's rectangle is clipped by the wall.
  const double w = 1.0, h = 0.8, t = 0.02, r = 0.1;
  const TriangleMesh wall = wallWithHoleMesh(w, h, t, r, {0.2, -0.25}, 1e-4);
  EXPECT_NEAR(wall.volume() / ((w * h - M_PI * r * r) * t), 1.0, 1e-4);
  const double area = 2 * (w * h - M_PI * r * r) + 2 * M_PI * r * t + 2 * (w + h) * t;
  EXPECT_NEAR(wall.area() / area, 1.0, 1e-4);
  EXPECT_LT(wall.triangles.size(), 1000u);
}

// The navigator's blocked-path rostest scene: plant_room (kept equal) plus the box that appears at run time.
TEST(SceneFiles, PlantRoomObstacleIsPlantRoomPlusTheBox) {
  const Scene s = loadScene(std::string(SNAKE_SCENES_DIR) + "/plant_room.yaml");
  const Scene o = loadScene(std::string(SNAKE_SCENES_DIR) + "/plant_room_obstacle.yaml");
  ASSERT_EQ(o.obstacles.size(), s.obstacles.size() + 1);
  for (const SceneObject& a : s.obstacles) {
    SCOPED_TRACE(a.name);
    const SceneObject& b = object(o, a.name);
    EXPECT_LT((a.pose.matrix() - b.pose.matrix()).norm(), 1e-12);
    EXPECT_EQ(a.shape.type, b.shape.type);
    EXPECT_EQ(a.shape.size, b.shape.size);
  }
  EXPECT_LT((s.specimen.pose.matrix() - o.specimen.pose.matrix()).norm(), 1e-12);
  EXPECT_EQ(object(o, "late_box").shape.type, object(s, "crate").shape.type);
}

}  // namespace
}  // namespace snake_world
