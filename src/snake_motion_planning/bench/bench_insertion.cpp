/**
 * @file bench_insertion.cpp
 * @brief Insertion figures in plate_behind_wall (issue 13): 10 start poses with the robot base displaced by up to
 *        +-100 mm sideways and +-5 deg in yaw (and +-50 mm along x) from its nominal pose, the arm straight at feed 0;
 *        plan through the Ø150 mm hole to a standoff 0.1 m before the plate (tool end), follow by FTL, and print
 *        JSON: success, planning time (median, max), minimum clearance, whole-body collisions along the motion and
 *        along the retrace.
 *
 * Usage: bench_insertion [--scenes DIR] [--arm arm.yaml] [--options motion_planning.yaml] [--planner NAME]
 *        [--trials N] [--goal-at-plate-centre]   (the goal faces the plate centre, 45 mm below the hole axis,
 *        instead of the point of the plate in line with the hole)
 */
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "scene_cloud.h"
#include "snake_kinematics/kinematics.h"
#include "snake_motion_planning/insertion_planner.h"
#include "snake_motion_planning/options.h"
#include "snake_motion_planning/trajectory.h"

namespace smp = snake_motion_planning;
namespace sk = snake_kinematics;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int usage() {
  std::fprintf(stderr,
               "usage: bench_insertion --scenes DIR --arm ARM_YAML --options MOTION_PLANNING_YAML [--planner "
               "rrt_connect|rrt_star|bit_star] [--trials N] [--goal-at-plate-centre]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenes, arm, options_file, planner;
  int trials = 10;
  bool plate_centre = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--goal-at-plate-centre") {
      plate_centre = true;
      continue;
    }
    if (i + 1 >= argc) return usage();
    if (a == "--scenes") {
      scenes = argv[++i];
    } else if (a == "--arm") {
      arm = argv[++i];
    } else if (a == "--options") {
      options_file = argv[++i];
    } else if (a == "--planner") {
      planner = argv[++i];
    } else if (a == "--trials") {
      trials = std::atoi(argv[++i]);
    } else {
      return usage();
    }
  }
  if (scenes.empty() || arm.empty() || options_file.empty() || trials < 1) return usage();
  try {
    const sk::ArmModel model = sk::loadArmModel(arm);
    smp::MotionPlanningOptions options = smp::loadMotionPlanningOptions(options_file);
    if (planner == "rrt_star") options.insertion.planner = smp::PlannerType::kRrtStar;
    if (planner == "bit_star") options.insertion.planner = smp::PlannerType::kBitStar;
    if (planner == "rrt_connect") options.insertion.planner = smp::PlannerType::kRrtConnect;

    const auto w0 = std::chrono::steady_clock::now();
    smp::WorldModel world(options.world);
    const smp::test::PlateBehindWall scene =
        smp::test::loadPlateBehindWall(scenes, &world, 0.10, options.collision.tool_length, false, plate_centre);
    const double world_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    smp::CollisionChecker checker(world.snapshot(), options.collision);
    smp::InsertionPlanner insertion(model, checker, options.insertion);
    const snake_world::CollisionWorld truth(scene.scene);

    // Deterministic start poses: base (dx, dy, yaw) around the nominal pose.
    const double deg = M_PI / 180.0;
    const std::vector<std::array<double, 3>> poses = {
        {0.0, 0.0, 0.0},         {0.0, 0.10, 5 * deg},   {0.0, -0.10, -5 * deg},  {0.05, 0.10, -5 * deg},
        {-0.05, -0.10, 5 * deg}, {0.05, -0.05, 5 * deg}, {-0.05, 0.05, -5 * deg}, {0.0, 0.10, 0.0},
        {0.0, -0.10, 0.0},       {-0.05, 0.0, 5 * deg}};
    std::vector<double> times, clearances;
    int success = 0, contacts = 0, retrace_contacts = 0, waypoints = 0, scene_contacts = 0;
    double scene_distance = 1e9;
    double curvature_max = 0.0, goal_error_max = 0.0, duration_max = 0.0, motor_ratio_max = 0.0;
    std::printf(
        "{\n  \"planner\": \"%s\",\n  \"world_model_build_s\": %.3f,\n  \"occupied_cells\": %zu,\n  \"trials\": [\n",
        smp::toString(options.insertion.planner), world_s, world.occupiedCount());
    const int n = trials;
    for (int k = 0; k < n; ++k) {
      const std::array<double, 3>& d = poses[static_cast<std::size_t>(k) % poses.size()];
      smp::InsertionRequest request;
      request.mount = smp::test::mountFor(model.mount, smp::test::kNominalBaseX + d[0], d[1], d[2]);
      request.goal = scene.goal;
      const smp::InsertionPlan plan = insertion.plan(request);
      times.push_back(plan.planning_time);
      int c = 0, rc = 0;
      double traj_s = 0.0, ratio = 0.0;
      if (plan.success()) {
        ++success;
        clearances.push_back(plan.min_clearance);
        curvature_max = std::max(curvature_max, plan.max_spine_curvature);
        goal_error_max = std::max(goal_error_max, plan.goal_error);
        for (const sk::DofVector& x : plan.forwardWaypoints()) {
          if (checker.checkBody(smp::armLinkSegments(model, request.mount, x, options.collision.tool_length)).collision)
            ++c;
        }
        for (const sk::DofVector& x : plan.retraceWaypoints()) {
          if (checker.checkBody(smp::armLinkSegments(model, request.mount, x, options.collision.tool_length)).collision)
            ++rc;
        }
        const smp::test::TruthCheck t =
            smp::test::checkAgainstScene(truth, model, smp::test::basePose(smp::test::kNominalBaseX + d[0], d[1], d[2]),
                                         plan.forwardWaypoints(), options.collision.tool_length);
        scene_contacts += t.contacts;
        scene_distance = std::min(scene_distance, t.min_distance);
        const smp::JointTrajectory traj = smp::parameterize(model, plan.forwardWaypoints(), options.timing);
        const smp::TrajectoryLimits lim = smp::checkTrajectory(model, traj, options.timing, 8);
        traj_s = traj.duration();
        ratio = lim.motor_speed_ratio;
        duration_max = std::max(duration_max, traj_s);
        motor_ratio_max = std::max(motor_ratio_max, ratio);
        waypoints += static_cast<int>(plan.forwardWaypoints().size());
      }
      contacts += c;
      retrace_contacts += rc;
      std::printf(
          "    {\"dx\": %.3f, \"dy\": %.3f, \"yaw_deg\": %.1f, \"status\": \"%s\", \"planning_time_s\": %.3f, "
          "\"attempts\": %d, \"min_clearance_m\": %.4f, \"max_curvature_1_m\": %.3f, \"goal_error_m\": %.2e, "
          "\"contacts\": %d, \"retrace_contacts\": %d, \"trajectory_s\": %.1f, \"motor_speed_ratio\": %.3f, "
          "\"message\": \"%s\"}%s\n",
          d[0], d[1], d[2] / deg, smp::toString(plan.status), plan.planning_time, plan.attempts,
          plan.success() ? plan.min_clearance : 0.0, plan.max_spine_curvature, plan.goal_error, c, rc, traj_s, ratio,
          plan.message.c_str(), k + 1 < n ? "," : "");
    }
    std::printf(
        "  ],\n  \"insertion_trials\": %d,\n  \"insertion_success\": %d,\n  \"planning_time_median_s\": %.3f,\n"
        "  \"planning_time_max_s\": %.3f,\n  \"min_clearance_m\": %.4f,\n  \"contacts\": %d,\n"
        "  \"retrace_contacts\": %d,\n  \"scene_contacts\": %d,\n  \"scene_min_distance_m\": %.4f,\n"
        "  \"max_spine_curvature_1_m\": %.3f,\n  \"min_bend_radius_m\": %.3f,\n"
        "  \"goal_error_max_m\": %.2e,\n  \"trajectory_duration_max_s\": %.1f,\n  \"motor_speed_ratio_max\": %.3f\n}\n",
        n, success, median(times), times.empty() ? 0.0 : *std::max_element(times.begin(), times.end()),
        clearances.empty() ? 0.0 : *std::min_element(clearances.begin(), clearances.end()), contacts, retrace_contacts,
        scene_contacts, scene_distance, curvature_max, options.insertion.min_bend_radius, goal_error_max, duration_max,
        motor_ratio_max);
    (void)waypoints;
    return success == n ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_insertion: %s\n", e.what());
    return 1;
  }
}
