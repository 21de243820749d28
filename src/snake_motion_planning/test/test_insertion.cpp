/**
 * @file test_insertion.cpp
 * @brief Insertion planning in plate_behind_wall: through the Ø150 mm hole to a standoff before the plate and back
 *        out along the same spine, zero collisions of the whole body along the FTL motion; a blocked hole is
 *        NO_PATH; the curvature bound and the joint limits hold on every sample.
 */
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

#include "scene_cloud.h"
#include "snake_kinematics/kinematics.h"
#include "snake_motion_planning/insertion_planner.h"
#include "snake_motion_planning/options.h"
#include "snake_motion_planning/tip_path.h"
#include "snake_motion_planning/trajectory.h"

namespace smp = snake_motion_planning;
namespace sk = snake_kinematics;

namespace {

struct Fixture {
  sk::ArmModel model = sk::loadArmModel(SNAKE_ARM_YAML);
  smp::MotionPlanningOptions options = smp::loadMotionPlanningOptions(SNAKE_MOTION_PLANNING_YAML);
};

/// Checks every waypoint of @p path: limits, and the whole body (radius + margin) clear of the world.
void expectClear(const sk::ArmModel& model, const smp::CollisionChecker& checker, const Eigen::Isometry3d& mount,
                 const std::vector<sk::DofVector>& path, const char* what) {
  int collisions = 0;
  double worst_limit = 0.0;
  for (const sk::DofVector& x : path) {
    worst_limit = std::max(worst_limit, model.limitViolation(x));
    if (checker.checkBody(smp::armLinkSegments(model, mount, x, checker.options().tool_length)).collision) ++collisions;
  }
  EXPECT_EQ(collisions, 0) << what;
  EXPECT_EQ(worst_limit, 0.0) << what;
}

}  // namespace

/// Nominal base and a displaced one (100 mm sideways, 5 deg): the second needs a curved spine.
class InsertionPoses : public ::testing::TestWithParam<std::array<double, 3>> {};

TEST_P(InsertionPoses, PlateBehindWallThroughTheHoleAndBack) {
  const std::array<double, 3> d = GetParam();
  Fixture f;
  smp::WorldModel world(f.options.world);
  const smp::test::PlateBehindWall scene =
      smp::test::loadPlateBehindWall(SNAKE_SCENES_DIR, &world, 0.10, f.options.collision.tool_length);
  ASSERT_GT(world.occupiedCount(), 1000u);
  smp::CollisionChecker checker(world.snapshot(), f.options.collision);
  smp::InsertionPlanner planner(f.model, checker, f.options.insertion);
  smp::InsertionRequest request;
  request.mount = smp::test::mountFor(f.model.mount, smp::test::kNominalBaseX + d[0], d[1], d[2]);
  request.goal = scene.goal;
  const smp::InsertionPlan plan = planner.plan(request);
  std::printf(
      "status %s (%s), planning %.3f s, %d attempts, min clearance %.4f m, max curvature %.3f 1/m, goal error "
      "%.2e m, %zu + %zu waypoints\n",
      smp::toString(plan.status), plan.message.c_str(), plan.planning_time, plan.attempts, plan.min_clearance,
      plan.max_spine_curvature, plan.goal_error, plan.approach.size(), plan.insertion.size());
  ASSERT_TRUE(plan.success()) << plan.message;
  EXPECT_LE(plan.max_spine_curvature, 1.0 / f.options.insertion.min_bend_radius);
  // Curvature bound checked here on its own, every 2 mm of the spine from the arm base to the goal.
  const Eigen::Isometry3d inv = request.mount.inverse();
  const sk::CubicBSpline& spine = *plan.spine;
  const double u0 = spine.closestPoint(inv * plan.tip_path.front()).u;
  const double u1 = spine.closestPoint(inv * scene.goal.translation()).u;
  int samples = 0;
  double worst = 0.0;
  for (double s = spine.arcLength(spine.minParameter(), u0); s <= spine.arcLength(spine.minParameter(), u1);
       s += 0.002) {
    worst = std::max(worst, spine.curvature(spine.parameterAtArcLength(s)));
    ++samples;
  }
  std::printf("spine curvature: %d samples, max %.3f 1/m (bend radius >= %.3f m), bound %.3f 1/m\n", samples, worst,
              worst > 0 ? 1.0 / worst : 1e9, 1.0 / f.options.insertion.min_bend_radius);
  EXPECT_GT(samples, 100);
  EXPECT_LE(worst, 1.0 / f.options.insertion.min_bend_radius);
  EXPECT_GE(1.0 / std::max(worst, 1e-9), 0.150) << "SPEC section 5 virtual-path minimum";
  EXPECT_GT(plan.min_clearance, 0.0);
  EXPECT_LT(plan.goal_error, f.options.insertion.goal_tolerance);
  expectClear(f.model, checker, request.mount, plan.forwardWaypoints(), "forward");
  expectClear(f.model, checker, request.mount, plan.retraceWaypoints(), "retrace");
  // The trajectory of the planned motion keeps the motor, joint-speed and position limits on every sample.
  for (const std::vector<sk::DofVector>& path : {plan.forwardWaypoints(), plan.retraceWaypoints()}) {
    const smp::JointTrajectory traj = smp::parameterize(f.model, path, f.options.timing);
    const smp::TrajectoryLimits lim = smp::checkTrajectory(f.model, traj, f.options.timing, 20);
    std::printf("trajectory: %.1f s, %d samples, motor speed %.4f of its limit, position violation %.1e\n",
                traj.duration(), lim.samples, lim.motor_speed_ratio, lim.position_violation);
    EXPECT_LE(lim.motor_speed_ratio, 1.0);
    EXPECT_LE(lim.joint_speed_ratio, 1.0);
    EXPECT_EQ(lim.position_violation, 0.0);
  }
  // Independent of the perceived world: the scene's own solids (the collision monitor's model).
  const snake_world::CollisionWorld truth(scene.scene);
  const smp::test::TruthCheck t =
      smp::test::checkAgainstScene(truth, f.model, smp::test::basePose(smp::test::kNominalBaseX + d[0], d[1], d[2]),
                                   plan.forwardWaypoints(), f.options.collision.tool_length);
  std::printf("against the scene itself: %d contacts, min distance %.4f m\n", t.contacts, t.min_distance);
  EXPECT_EQ(t.contacts, 0);
  EXPECT_GT(t.min_distance, 0.0);
  // The tip went through the hole: some tool0 position lies beyond the wall's front face within the hole radius.
  bool through = false;
  for (const sk::DofVector& x : plan.insertion) {
    const Eigen::Vector3d tip = request.mount * sk::forwardKinematics(f.model, x).translation();
    if (std::fabs(tip.x() - scene.wall_front_x) < 0.01) {
      EXPECT_LT((tip - scene.hole_centre).tail<2>().norm(), scene.hole_radius - 0.045);
      through = true;
    }
  }
  EXPECT_TRUE(through);
  // Retrace by FTL backwards along the same spine (Algorithm 3 with a negative distance): 0.2 m back out of the
  // hole, the whole body checked at every step, and the configurations match the forward motion's at the same feed.
  std::vector<sk::DofVector> back;
  const std::string why = planner.follow(*plan.spine, request.mount, plan.insertion.back(), -0.2, &back);
  EXPECT_EQ(why, "");
  expectClear(f.model, checker, request.mount, back, "FTL back out");
  const double feed = back.back()[0];
  double nearest = 1e9;
  for (const sk::DofVector& x : plan.insertion) {
    if (std::fabs(x[0] - feed) < 0.006) nearest = std::min(nearest, (x - back.back()).tail<16>().cwiseAbs().maxCoeff());
  }
  EXPECT_LT(nearest, 2.0 * M_PI / 180.0) << "the arm backs out along the same spine";
}

INSTANTIATE_TEST_SUITE_P(Poses, InsertionPoses,
                         ::testing::Values(std::array<double, 3>{0.0, 0.0, 0.0},
                                           std::array<double, 3>{0.0, 0.10, 5.0 * M_PI / 180.0},
                                           std::array<double, 3>{-0.05, -0.10, 5.0 * M_PI / 180.0}));

TEST(Insertion, BlockedHoleIsNoPath) {
  Fixture f;
  f.options.insertion.time_limit = 1.0;
  f.options.insertion.attempt_time = 0.5;
  smp::WorldModel world(f.options.world);
  const smp::test::PlateBehindWall scene =
      smp::test::loadPlateBehindWall(SNAKE_SCENES_DIR, &world, 0.10, f.options.collision.tool_length, true);
  smp::CollisionChecker checker(world.snapshot(), f.options.collision);
  smp::InsertionPlanner planner(f.model, checker, f.options.insertion);
  smp::InsertionRequest request;
  request.mount = smp::test::mountFor(f.model.mount, smp::test::kNominalBaseX, 0.0, 0.0);
  request.goal = scene.goal;
  const smp::InsertionPlan plan = planner.plan(request);
  EXPECT_EQ(plan.status, smp::InsertionStatus::kNoPath) << smp::toString(plan.status) << ": " << plan.message;
  EXPECT_TRUE(plan.insertion.empty());
  EXPECT_FALSE(plan.spine.has_value());
}

TEST(Insertion, TypedRefusals) {
  Fixture f;
  smp::WorldModel world(f.options.world);
  const smp::test::PlateBehindWall scene =
      smp::test::loadPlateBehindWall(SNAKE_SCENES_DIR, &world, 0.10, f.options.collision.tool_length);
  smp::CollisionChecker checker(world.snapshot(), f.options.collision);
  smp::InsertionPlanner planner(f.model, checker, f.options.insertion);
  smp::InsertionRequest request;
  request.mount = smp::test::mountFor(f.model.mount, smp::test::kNominalBaseX, 0.0, 0.0);
  request.goal = scene.goal;

  smp::InsertionRequest nan = request;
  nan.start[3] = std::nan("");
  EXPECT_EQ(planner.plan(nan).status, smp::InsertionStatus::kInvalidInput);

  smp::InsertionRequest outside = request;
  outside.start[2] = 1.0;  // rad, beyond the +-30 deg limit
  EXPECT_EQ(planner.plan(outside).status, smp::InsertionStatus::kInvalidInput);

  smp::InsertionRequest in_plate = request;
  in_plate.goal.translation() = scene.scene.specimen.pose.translation() + Eigen::Vector3d(0.005, 0.0, 0.0);
  EXPECT_EQ(planner.plan(in_plate).status, smp::InsertionStatus::kGoalInCollision);

  // A goal just past the hole, its straight lead-out through the hole: on the hole's axis it plans; 25 mm off it the
  // lead-out's sphere (57 mm) reaches past the 75 mm rim, a refusal that says so.
  smp::InsertionRequest in_hole = request;
  in_hole.goal.translation() = scene.hole_centre + Eigen::Vector3d(0.09, 0.0, 0.0);
  const smp::InsertionPlan straight = planner.plan(in_hole);
  EXPECT_TRUE(straight.success()) << straight.message;
  in_hole.goal.translation().y() += 0.025;
  const smp::InsertionPlan off_axis = planner.plan(in_hole);
  EXPECT_EQ(off_axis.status, smp::InsertionStatus::kGoalInCollision) << off_axis.message;
  EXPECT_NE(off_axis.message.find("lead-out"), std::string::npos) << off_axis.message;

  smp::InsertionRequest far = request;
  far.goal.translation() += Eigen::Vector3d(1.0, 0.0, 0.0);
  const smp::InsertionPlan far_plan = planner.plan(far);
  EXPECT_EQ(far_plan.status, smp::InsertionStatus::kOutOfReach) << far_plan.message;

  smp::InsertionRequest stuck = request;
  stuck.mount = smp::test::mountFor(f.model.mount, 0.15, 0.2, 0.0);  // the straight arm's tip inside the wall
  EXPECT_EQ(planner.plan(stuck).status, smp::InsertionStatus::kStartInCollision);
}

TEST(Insertion, OptionsAreValidated) {
  Fixture f;
  smp::WorldModel world(f.options.world);
  smp::CollisionChecker checker(world.snapshot(), f.options.collision);
  smp::InsertionOptions o = f.options.insertion;
  o.min_bend_radius = 0.10;  // below the SPEC section 5 virtual-path minimum
  EXPECT_THROW(smp::InsertionPlanner(f.model, checker, o), smp::WorldModelError);
  o = f.options.insertion;
  o.planning_bend_radius = 0.5 * o.min_bend_radius;
  EXPECT_THROW(smp::InsertionPlanner(f.model, checker, o), smp::WorldModelError);
}
