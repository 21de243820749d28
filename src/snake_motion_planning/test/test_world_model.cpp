/**
 * @file test_world_model.cpp
 * @brief World model: ray insertion, the self filter, clear / save / load, occupied cell centres; collision checks
 *        and clearance of link cylinders with FCL.
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "snake_kinematics/kinematics.h"
#include "snake_motion_planning/collision_checker.h"
#include "snake_motion_planning/world_model.h"

namespace smp = snake_motion_planning;
namespace sk = snake_kinematics;

namespace {

/// Points on a 0.4 x 0.4 m square in the plane x = @p x, centred on (y, z) = (0, 0), 5 mm apart.
std::vector<Eigen::Vector3d> square(double x) {
  std::vector<Eigen::Vector3d> out;
  for (double y = -0.2; y <= 0.2; y += 0.005) {
    for (double z = -0.2; z <= 0.2; z += 0.005) out.emplace_back(x, y, z);
  }
  return out;
}

smp::WorldModelOptions options() {
  smp::WorldModelOptions o;
  o.resolution = 0.01;
  return o;
}

}  // namespace

TEST(WorldModel, RayInsertionMarksEndsOccupiedAndRaysFree) {
  smp::WorldModel world(options());
  const smp::InsertStats s = world.insertPointCloud(square(1.003), Eigen::Vector3d::Zero());
  EXPECT_EQ(s.points_inserted, s.points_in);
  EXPECT_TRUE(world.isOccupied(Eigen::Vector3d(1.003, 0.0, 0.0)));
  EXPECT_TRUE(world.isOccupied(Eigen::Vector3d(1.003, 0.153, -0.103)));
  EXPECT_FALSE(world.isOccupied(Eigen::Vector3d(0.5, 0.0, 0.0)));  // free along the rays
  EXPECT_FALSE(world.isOccupied(Eigen::Vector3d(1.5, 0.0, 0.0)));  // unknown behind the wall
  const std::vector<Eigen::Vector3d> cells = world.occupiedCellCentres();
  EXPECT_EQ(cells.size(), world.occupiedCount());
  EXPECT_GT(cells.size(), 1000u);
  for (const Eigen::Vector3d& c : cells) EXPECT_NEAR(c.x(), 1.005, 1e-6);

  // A second view from the other side: the square stays, a moved one appears.
  const std::uint64_t rev = world.revision();
  world.insertPointCloud(square(1.303), Eigen::Vector3d(2.0, 0.0, 0.0));
  EXPECT_GT(world.revision(), rev);
  EXPECT_TRUE(world.isOccupied(Eigen::Vector3d(1.303, 0.0, 0.0)));
  EXPECT_TRUE(world.isOccupied(Eigen::Vector3d(1.003, 0.0, 0.0)));

  world.clear();
  EXPECT_EQ(world.occupiedCount(), 0u);
}

TEST(WorldModel, SelfFilterDropsPointsOnTheArmsOwnLinks) {
  const sk::ArmModel model = sk::loadArmModel(SNAKE_ARM_YAML);
  smp::WorldModel world(options());
  sk::DofVector x = sk::DofVector::Zero();
  x[1] = 0.3;
  x[4] = -0.2;
  const std::vector<smp::LinkSegment> links = smp::armLinkSegments(model, Eigen::Isometry3d::Identity(), x, 0.072);
  ASSERT_EQ(links.size(), 17u);  // 16 links (joint 1 on the base origin) + the tool
  // Points on every link's surface, an obstacle point far away and a NaN.
  std::vector<Eigen::Vector3d> cloud;
  for (const smp::LinkSegment& l : links) {
    const Eigen::Vector3d axis = (l.end - l.start).normalized();
    const Eigen::Vector3d side = axis.unitOrthogonal();
    for (double t = 0.0; t <= 1.0; t += 0.25) cloud.push_back(l.start + t * (l.end - l.start) + l.radius * side);
  }
  const std::size_t own = cloud.size();
  cloud.emplace_back(0.5, 0.5, 0.5);
  cloud.emplace_back(std::nan(""), 0.0, 0.0);
  const smp::InsertStats s = world.insertPointCloud(cloud, Eigen::Vector3d(0.0, 0.0, 0.5), links);
  EXPECT_EQ(s.points_self, own);
  EXPECT_EQ(s.points_non_finite, 1u);
  EXPECT_EQ(s.points_inserted, 1u);
  EXPECT_EQ(world.occupiedCount(), 1u);
  EXPECT_TRUE(world.isOccupied(Eigen::Vector3d(0.5, 0.5, 0.5)));
}

TEST(WorldModel, SaveAndLoadBinary) {
  smp::WorldModel world(options());
  world.insertPointCloud(square(1.003), Eigen::Vector3d::Zero());
  const std::string path = ::testing::TempDir() + "world_model_test.bt";
  world.save(path);
  smp::WorldModel other(options());
  other.load(path);
  EXPECT_EQ(other.occupiedCount(), world.occupiedCount());
  EXPECT_TRUE(other.isOccupied(Eigen::Vector3d(1.003, 0.0, 0.0)));
  smp::WorldModelOptions coarse = options();
  coarse.resolution = 0.02;
  smp::WorldModel wrong(coarse);
  EXPECT_THROW(wrong.load(path), smp::WorldModelError);
  EXPECT_THROW(other.load(path + ".missing"), smp::WorldModelError);
  EXPECT_THROW(world.save("/nonexistent-dir/x.bt"), smp::WorldModelError);
}

TEST(WorldModel, OptionsAreValidated) {
  smp::WorldModelOptions o = options();
  o.resolution = 0.0;
  EXPECT_THROW(smp::WorldModel w(o), smp::WorldModelError);
  o = options();
  o.hit_probability = 0.4;
  EXPECT_THROW(smp::WorldModel w(o), smp::WorldModelError);
}

TEST(CollisionChecker, LinkCylindersAgainstTheOctree) {
  smp::WorldModel world(options());
  world.insertPointCloud(square(1.003), Eigen::Vector3d::Zero());
  smp::CollisionOptions co;
  co.margin = 0.01;
  smp::CollisionChecker checker(world.snapshot(), co);
  // A link along x ending 100 mm before the wall (its cells span 1.00 <= x < 1.01).
  smp::LinkSegment link{Eigen::Vector3d(0.5, 0.0, 0.0), Eigen::Vector3d(0.9, 0.0, 0.0), 0.045};
  EXPECT_FALSE(checker.linkInCollision(link, 0.0));
  EXPECT_FALSE(checker.checkBody({link}).collision);
  const double c = checker.clearance({link}, 0.2);
  const double d = checker.distance({link});
  std::printf("clearance by bisection %.4f m, by FCL distance %.4f m\n", c, d);
  EXPECT_NEAR(c, 0.1, 0.001);
  EXPECT_NEAR(c, d, 0.001);
  // 8 mm from the wall: the 10 mm margin counts in checkBody, not in clearance.
  smp::LinkSegment close{Eigen::Vector3d(0.5, 0.0, 0.0), Eigen::Vector3d(0.992, 0.0, 0.0), 0.045};
  EXPECT_TRUE(checker.checkBody({link, close}).collision);
  EXPECT_EQ(checker.checkBody({link, close}).first_link, 1);
  EXPECT_NEAR(checker.clearance({close}), 0.008, 0.001);
  // Side-on: a link parallel to the wall 60 mm in front of it: clear with radius 45 mm, colliding with +20 mm.
  smp::LinkSegment side{Eigen::Vector3d(0.94, -0.1, 0.0), Eigen::Vector3d(0.94, 0.1, 0.0), 0.045};
  EXPECT_FALSE(checker.linkInCollision(side, 0.0));
  EXPECT_TRUE(checker.linkInCollision(side, 0.02));
  EXPECT_TRUE(checker.sphereInCollision(Eigen::Vector3d(1.003, 0.0, 0.0), 0.01));
  EXPECT_FALSE(checker.sphereInCollision(Eigen::Vector3d(0.8, 0.0, 0.0), 0.1));

  smp::WorldModel empty(options());
  smp::CollisionChecker none(empty.snapshot(), co);
  EXPECT_FALSE(none.checkBody({close}).collision);
  EXPECT_EQ(none.clearance({close}, 0.1), 0.1);
}

TEST(WorldModel, PrunedLeavesAreListedAsCells) {
  smp::WorldModel world(options());
  // A 4 x 4 x 4 cm block aligned to the tree, seen often enough to clamp: octomap prunes it into larger leaves.
  std::vector<Eigen::Vector3d> block;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 4; ++k) block.emplace_back(0.405 + 0.01 * i, 0.405 + 0.01 * j, 0.405 + 0.01 * k);
    }
  }
  for (int n = 0; n < 20; ++n) world.insertPointCloud(block, Eigen::Vector3d(0.0, 0.0, 0.0));
  const std::vector<Eigen::Vector3d> cells = world.occupiedCellCentres();
  EXPECT_EQ(cells.size(), world.occupiedCount());
  for (const Eigen::Vector3d& p : block) {
    double nearest = 1.0;
    for (const Eigen::Vector3d& c : cells) nearest = std::min(nearest, (c - p).cwiseAbs().maxCoeff());
    EXPECT_LT(nearest, 1e-6) << p.transpose();
  }
}

TEST(CollisionChecker, WholeMotionIsCheckedNotOnlyItsWaypoints) {
  const sk::ArmModel model = sk::loadArmModel(SNAKE_ARM_YAML);
  const Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  // A 20 mm block on the straight arm's axis, 1.0 m out: the straight arm passes through it.
  std::vector<Eigen::Vector3d> block;
  for (double x = 1.0; x <= 1.02; x += 0.004) {
    for (double y = -0.01; y <= 0.01; y += 0.004) {
      for (double z = -0.01; z <= 0.01; z += 0.004) block.emplace_back(x, y, z);
    }
  }
  smp::WorldModel world(options());
  world.insertPointCloud(block, Eigen::Vector3d(1.01, 0.0, 1.0));  // seen from above
  smp::CollisionOptions co;
  co.margin = 0.01;
  co.tool_length = 0.072;
  const smp::CollisionChecker checker(world.snapshot(), co);
  sk::DofVector left = sk::DofVector::Zero(), right = sk::DofVector::Zero();
  left[1] = -20.0 * M_PI / 180.0;  // snake_joint_1 (yaw) swings the whole arm across the block
  right[1] = 20.0 * M_PI / 180.0;
  ASSERT_FALSE(checker.checkBody(smp::armLinkSegments(model, mount, left, co.tool_length)).collision);
  ASSERT_FALSE(checker.checkBody(smp::armLinkSegments(model, mount, right, co.tool_length)).collision);
  ASSERT_TRUE(checker.checkBody(smp::armLinkSegments(model, mount, sk::DofVector::Zero(), co.tool_length)).collision);

  // Two waypoints, both free: the sweep between them is not.
  const smp::MotionCheck swept = smp::checkMotion(checker, model, mount, {left, right}, 0.005);
  EXPECT_TRUE(swept.collision);
  EXPECT_EQ(swept.segment, 0u);
  EXPECT_GT(swept.fraction, 0.3);
  EXPECT_LT(swept.fraction, 0.7);
  EXPECT_GE(swept.link, 0);
  EXPECT_GT(swept.checks, 10u);
  EXPECT_NE(swept.describe(2).find("touches the world model between waypoints 0 and 1 of 2"), std::string::npos)
      << swept.describe(2);
  // Where: the touching link's axis passes within its radius + margin (+ a cell) of the block at (1.01, 0, 0).
  const Eigen::Vector3d block_centre(1.01, 0.0, 0.0), axis = swept.link_end - swept.link_start;
  const double t = std::clamp((block_centre - swept.link_start).dot(axis) / axis.squaredNorm(), 0.0, 1.0);
  EXPECT_LT((swept.link_start + t * axis - block_centre).norm(), 0.5 * model.link_diameter + co.margin + 0.02)
      << swept.describe(2);
  EXPECT_NE(swept.describe(2).find("its axis from ("), std::string::npos) << swept.describe(2);

  // A free swing on one side: checked in steps of at most 5 mm at every link end.
  sk::DofVector near = left;
  near[1] = -10.0 * M_PI / 180.0;
  const smp::MotionCheck free = smp::checkMotion(checker, model, mount, {left, near}, 0.005);
  EXPECT_FALSE(free.collision);
  EXPECT_EQ(free.describe(2), "");
  EXPECT_LE(free.max_step, 0.005 + 1e-9);
  EXPECT_GT(free.max_step, 0.004);
  EXPECT_GE(free.checks, 1.3 * 10.0 * M_PI / 180.0 / 0.005);  // the tool end travels ~0.23 m

  EXPECT_THROW(smp::checkMotion(checker, model, mount, {}, 0.005), std::invalid_argument);
  EXPECT_THROW(smp::checkMotion(checker, model, mount, {left}, 0.0), std::invalid_argument);
}
