// Collision monitor core: the arm's link cylinders from FK and their clearance to the scene.
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "snake_kinematics/kinematics.h"
#include "snake_world/collision.h"

namespace snake_world {
namespace {

using snake_kinematics::DofVector;

class ArmInScene : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = snake_kinematics::loadArmModel(SNAKE_ARM_YAML);
    scene_ = loadScene(std::string(SNAKE_SCENES_DIR) + "/plate_behind_wall.yaml");
  }
  snake_kinematics::ArmModel model_;
  Scene scene_;
};

Pose basePose(double y, double z) { return Pose(Eigen::Translation3d(0.0, y, z)); }

TEST_F(ArmInScene, CylindersFollowTheKinematics) {
  DofVector x = DofVector::Zero();
  x[0] = 0.3;
  const std::vector<LinkCylinder> links = armCylinders(model_, Pose::Identity(), x);
  ASSERT_EQ(links.size(), 16u);  // links 1..15 (a > 0 after joint 1) and link 16 up to tool0
  EXPECT_NEAR(links.front().start.x(), 0.120 + 0.3, 1e-12);
  EXPECT_NEAR(links.front().start.z(), 1.045, 1e-12);
  const snake_kinematics::Pose tool = model_.mount * snake_kinematics::forwardKinematics(model_, x);
  EXPECT_NEAR((links.back().end - tool.translation()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(links.back().end.x(), 0.120 + 0.3 + 1.225, 1e-9);
  for (const LinkCylinder& l : links) EXPECT_DOUBLE_EQ(l.radius, 0.045);
  EXPECT_EQ(links.back().name, "snake_link_16");
}

// The collision monitor on the simulated true arm builds its cylinders from tf frame origins: a bent arm lying
// against the wall's rim is in contact, and the same arm shifted 40 mm off it is clear (frames, not joint angles).
TEST_F(ArmInScene, CylindersThroughFrameOriginsSeeTheTrueArm) {
  EXPECT_TRUE(cylindersThroughOrigins({}, 0.045).empty());
  EXPECT_TRUE(cylindersThroughOrigins({Eigen::Vector3d::Zero()}, 0.045).empty());
  DofVector x = DofVector::Zero();
  x[0] = 0.3;
  snake_kinematics::LinkFrames frames;
  snake_kinematics::linkFrames(model_, x, &frames);
  std::vector<Eigen::Vector3d> origins;
  for (int i = 0; i < snake_kinematics::kNumFrames; ++i) origins.push_back(model_.mount * frames[i].translation());
  const std::vector<LinkCylinder> from_fk = armCylinders(model_, Pose::Identity(), x);
  const std::vector<LinkCylinder> from_origins = cylindersThroughOrigins(origins, 0.045);
  ASSERT_EQ(from_origins.size(), from_fk.size());
  for (std::size_t i = 0; i < from_fk.size(); ++i) {
    EXPECT_EQ(from_origins[i].name, from_fk[i].name);
    EXPECT_NEAR((from_origins[i].start - from_fk[i].start).norm(), 0.0, 1e-12);
    EXPECT_NEAR((from_origins[i].end - from_fk[i].end).norm(), 0.0, 1e-12);
  }
  const CollisionWorld world(scene_);
  EXPECT_FALSE(world.check(from_origins).in_collision);
  // The true arm sagging 40 mm where it passes the wall (a 75 mm hole radius, a 45 mm link radius: 30 mm clear).
  std::vector<Eigen::Vector3d> sagged = origins;
  for (Eigen::Vector3d& o : sagged) {
    if (o.x() > 1.2) o.z() -= 0.040;
  }
  const CollisionReport r = world.check(cylindersThroughOrigins(sagged, 0.045));
  EXPECT_TRUE(r.in_collision);
}

TEST_F(ArmInScene, StraightArmThroughTheHoleCentreIsClear) {
  const CollisionWorld world(scene_);
  DofVector x = DofVector::Zero();
  x[0] = 0.3;  // tip at x = 1.645 m: through the wall (1.44 .. 1.46), short of the plate (1.7975)
  const CollisionReport r = world.check(armCylinders(model_, Pose::Identity(), x));
  std::cout << "[ collision] centred: min distance " << r.min_distance * 1e3 << " mm to " << r.closest.object
            << " from " << r.closest.link << " (" << r.pairs << " pairs)" << std::endl;
  EXPECT_FALSE(r.in_collision);
  EXPECT_TRUE(r.contacts.empty());
  // The nearest obstacle is the hole's rim: 75 mm - 45 mm = 30 mm (the tessellated rim is inscribed).
  EXPECT_EQ(r.closest.object, "wall");
  EXPECT_NEAR(r.min_distance, 0.030, 2e-4);
}

TEST_F(ArmInScene, ArmOffsetBy40mmHitsTheWall) {
  const CollisionWorld world(scene_);
  DofVector x = DofVector::Zero();
  x[0] = 0.3;
  for (const Eigen::Vector2d& offset : {Eigen::Vector2d(0.04, 0.0), Eigen::Vector2d(0.0, -0.04)}) {
    const CollisionReport r = world.check(armCylinders(model_, basePose(offset.x(), offset.y()), x));
    EXPECT_TRUE(r.in_collision) << offset.transpose();
    ASSERT_FALSE(r.contacts.empty());
    for (const LinkContact& c : r.contacts) EXPECT_EQ(c.object, "wall");
    EXPECT_DOUBLE_EQ(r.min_distance, 0.0);
  }
  // 25 mm off centre still clears the rim by about 5 mm.
  const CollisionReport r = world.check(armCylinders(model_, basePose(0.025, 0.0), x));
  EXPECT_FALSE(r.in_collision);
  EXPECT_NEAR(r.min_distance, 0.005, 2e-4);
}

TEST_F(ArmInScene, ShortArmStopsBeforeTheWall) {
  const CollisionWorld world(scene_);
  DofVector x = DofVector::Zero();  // tip at x = 1.345 m, 95 mm before the wall's front face
  const CollisionReport r = world.check(armCylinders(model_, basePose(0.3, 0.0), x));
  EXPECT_FALSE(r.in_collision);
  EXPECT_NEAR(r.min_distance, 1.44 - 1.345, 1e-3);
}

TEST_F(ArmInScene, FullyFedArmHitsThePlate) {
  const CollisionWorld world(scene_);
  DofVector x = DofVector::Zero();
  x[0] = 0.5;  // tip would reach x = 1.845 m, past the plate face at 1.80 m
  const CollisionReport r = world.check(armCylinders(model_, Pose::Identity(), x));
  EXPECT_TRUE(r.in_collision);
  bool plate = false;
  for (const LinkContact& c : r.contacts) plate |= c.object.rfind("welded_plate", 0) == 0;
  EXPECT_TRUE(plate);
}

TEST(PipeScene, StraightArmThroughTheFrameStopsShortOfThePipe) {
  const snake_kinematics::ArmModel model = snake_kinematics::loadArmModel(SNAKE_ARM_YAML);
  const CollisionWorld world(loadScene(std::string(SNAKE_SCENES_DIR) + "/pipe_girth_weld.yaml"));
  DofVector x = DofVector::Zero();
  x[0] = 0.3;  // tip at x = 1.645 m; the weld cap's crown at 1.75 - 0.087 = 1.663 m
  CollisionReport r = world.check(armCylinders(model, Pose::Identity(), x));
  EXPECT_FALSE(r.in_collision);
  EXPECT_EQ(r.closest.object, "pipe/weld_cap");
  EXPECT_NEAR(r.min_distance, 1.663 - 1.645, 2e-4);
  x[0] = 0.35;  // 32 mm further: into the weld cap and the pipe
  r = world.check(armCylinders(model, Pose::Identity(), x));
  EXPECT_TRUE(r.in_collision);
  // Base 0.28 m to the side, tip at x = 1.445 m: the arm (r = 45 mm) runs into the frame's post (inner face at
  // y = 0.31 m, x = 1.41 .. 1.49 m).
  x[0] = 0.1;
  r = world.check(armCylinders(model, Pose(Eigen::Translation3d(0.0, 0.28, 0.0)), x));
  EXPECT_TRUE(r.in_collision);
  ASSERT_FALSE(r.contacts.empty());
  EXPECT_EQ(r.contacts.front().object, "frame_post_left");
}

TEST(Collision, PrimitivesAndPlane) {
  Scene s = parseScene(R"(
scene:
  name: t
  frame: odom
  specimen:
    name: pipe
    pose: {xyz: [0, 0, 5]}
    shape: pipe
    pipe: {outer_diameter: 0.168, wall_thickness: 0.011, length: 0.8}
    material: {name: steel, c_l: 5900, c_s: 3230, density: 7850, attenuation: 2.3, reference_frequency: 5.0e6}
  obstacles:
    - {name: floor, type: plane, pose: {xyz: [0, 0, 0]}, size: [4, 4]}
    - {name: ball, type: sphere, pose: {xyz: [1, 0, 0.5]}, radius: 0.1}
    - {name: ghost, type: box, pose: {xyz: [0, 0, 0.5]}, size: [1, 1, 1], collision: false}
)");
  const CollisionWorld world(s);
  EXPECT_EQ(world.objectNames(), (std::vector<std::string>{"pipe", "floor", "ball"}));
  LinkCylinder link;
  link.name = "l";
  link.radius = 0.045;
  link.start = Eigen::Vector3d(0.0, 0.0, 0.2);
  link.end = Eigen::Vector3d(0.6, 0.0, 0.2);
  CollisionReport r = world.check({link});
  EXPECT_FALSE(r.in_collision);
  EXPECT_EQ(r.closest.object, "floor");
  EXPECT_NEAR(r.min_distance, 0.2 - 0.045, 1e-6);
  // Its end face 0.35 m from the ball's centre along the axis: 0.35 - 0.1 = 0.25 m to the sphere.
  link.end = Eigen::Vector3d(0.65, 0.0, 0.5);
  link.start = Eigen::Vector3d(0.3, 0.0, 0.5);
  r = world.check({link});
  EXPECT_EQ(r.closest.object, "ball");
  EXPECT_NEAR(r.min_distance, 0.25, 1e-6);
  link.end = Eigen::Vector3d(0.95, 0.0, 0.5);
  r = world.check({link});
  EXPECT_TRUE(r.in_collision);
  EXPECT_EQ(r.contacts.at(0).object, "ball");
  // Inside the pipe's bore (inner radius 73 mm) a 45 mm link on the axis is clear by 28 mm.
  link.start = Eigen::Vector3d(-0.2, 0.0, 5.0);
  link.end = Eigen::Vector3d(0.2, 0.0, 5.0);
  r = world.check({link});
  EXPECT_FALSE(r.in_collision);
  EXPECT_EQ(r.closest.object, "pipe");
  EXPECT_NEAR(r.min_distance, 0.073 - 0.045, 2e-4);
}

}  // namespace
}  // namespace snake_world
