/**
 * @file bench_tool_path.cpp
 * @brief Tool-path figures in the model (issue 13): a 100 mm straight line along the pipe's axis and a 100 mm arc
 *        around it on the robot's side of pipe_girth_weld (probe face on the surface, probe z along the inward
 *        normal), followed the way arm_motion's ~follow_tool_path does it (planToolPath with the hybrid solver seeded
 *        by the previous waypoint, parameterize, retime to the tool speed) and the deviation of the commanded tip
 *        path (FK of the sampled trajectory) from the straight / chord path between the poses.  Prints JSON.
 *   bench_tool_path --arm config/arm.yaml [--speed 0.01] [--spacing 0.005] [--step 0.002] [--max-joint-step-deg 5]
 */
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "snake_ik/motion_conversions.h"
#include "snake_kinematics/hybrid_ik.h"
#include "snake_kinematics/kinematics.h"
#include "snake_kinematics/spine.h"
#include "snake_motion_planning/trajectory.h"

namespace sk = snake_kinematics;
namespace smp = snake_motion_planning;

namespace {

// pipe_girth_weld (config/scenes/pipe_girth_weld.yaml): axis along world y at x = 1.75 m, z = 1.0 m, OD 168 mm; the
// robot base at the odom origin; arm_mount from arm.yaml.
constexpr double kAxisX = 1.75, kAxisZ = 1.0, kRadius = 0.084;

/// Probe pose on the surface at angle theta (0: facing the robot; positive up) and axial position y, world frame:
/// z along the inward normal, x along the axis.
sk::Pose probeOnPipe(double theta, double y) {
  const Eigen::Vector3d p(kAxisX - kRadius * std::cos(theta), y, kAxisZ + kRadius * std::sin(theta));
  const Eigen::Vector3d z(std::cos(theta), 0.0, -std::sin(theta));
  const Eigen::Vector3d x(0.0, 1.0, 0.0);
  sk::Pose pose = sk::Pose::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = z.cross(x);
  pose.linear().col(2) = z;
  pose.translation() = p;
  return pose;
}

struct PathFigures {
  int code = 0;
  std::string message;
  double deviation = 0.0, joint_step = 0.0, duration = 0.0, plan_time = 0.0;
  std::size_t configurations = 0;
};

PathFigures follow(const sk::ArmModel& model, const std::vector<sk::Pose>& world_tips, double speed, double step,
                   double max_jump) {
  const sk::Pose mount = model.mount;  // base_link = odom at the start
  std::vector<sk::Pose> tips;
  for (const sk::Pose& p : world_tips) tips.push_back(mount.inverse() * p);
  sk::HybridIkOptions options = sk::HybridIkOptions::withModelWeights(model);
  const sk::HybridIkSolver solver(model, options);
  const auto ik = [&](const sk::Pose& target, const sk::DofVector& seed, sk::DofVector* solution, std::string* why) {
    sk::FtlNodes nodes;
    const sk::CubicBSpline spine = sk::spineFromConfiguration(model, seed, sk::SpineExtension(), &nodes);
    const sk::IkResult r = solver.solve(spine, target, seed, &nodes);
    *solution = r.solution;
    *why = sk::toString(r.status);
    return r.success();
  };
  PathFigures f;
  const auto t0 = std::chrono::steady_clock::now();
  const snake_ik::ToolPathPlan plan =
      snake_ik::planToolPath(model, tips, model.end_effector.probe, sk::DofVector::Zero(), step, max_jump, ik);
  f.plan_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  f.code = plan.error_code;
  f.message = plan.message;
  if (plan.error_code != 0) return f;
  const int from = plan.point_config.front();
  const std::vector<sk::DofVector> path(plan.configurations.begin() + from, plan.configurations.end());
  const std::vector<sk::Pose> desired(plan.desired.begin() + from, plan.desired.end());
  smp::JointTrajectory t = smp::parameterize(model, path);
  double factor = 1.0;
  for (std::size_t i = 1; i < t.times.size(); ++i) {
    const double d = (desired[i].translation() - desired[i - 1].translation()).norm();
    factor = std::max(factor, d / (t.times[i] - t.times[i - 1]) / speed);
  }
  for (double& time : t.times) time *= factor;
  for (sk::DofVector& v : t.velocities) v /= factor;
  f.deviation = snake_ik::pathDeviation(model, t, model.end_effector.probe, desired, 8);
  f.joint_step = plan.max_joint_step;
  f.duration = t.duration();
  f.configurations = path.size();
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  std::string arm = "config/arm.yaml";
  double speed = 0.01, spacing = 0.005, step = 0.002, max_jump_deg = 5.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--arm") arm = argv[i + 1];
    else if (a == "--speed") speed = std::stod(argv[i + 1]);
    else if (a == "--spacing") spacing = std::stod(argv[i + 1]);
    else if (a == "--step") step = std::stod(argv[i + 1]);
    else if (a == "--max-joint-step-deg") max_jump_deg = std::stod(argv[i + 1]);
    else {
      std::fprintf(stderr,
                   "usage: bench_tool_path --arm config/arm.yaml [--speed m/s] [--spacing m] [--step m] "
                   "[--max-joint-step-deg deg]\n");
      return 2;
    }
  }
  const sk::ArmModel model = sk::loadArmModel(arm);
  const int n = static_cast<int>(std::round(0.100 / spacing));
  std::vector<sk::Pose> line, arc;
  for (int i = 0; i <= n; ++i) {
    const double s = -0.05 + 0.100 * i / n;
    line.push_back(probeOnPipe(0.0, s));
    arc.push_back(probeOnPipe(s / kRadius, 0.0));
  }
  // Chord sag of the arc's polyline against the true arc (the deviation is measured against the polyline).
  const double chord = 0.100 / n;
  const double sag = kRadius - std::sqrt(kRadius * kRadius - 0.25 * chord * chord);
  const PathFigures fl = follow(model, line, speed, step, max_jump_deg * M_PI / 180.0);
  const PathFigures fa = follow(model, arc, speed, step, max_jump_deg * M_PI / 180.0);
  std::printf(
      "{\n  \"max_joint_step_limit_deg\": %.2f,\n  \"tool_speed_m_s\": %.4f,\n  \"point_spacing_m\": %.4f,\n  "
      "\"interpolation_step_m\": %.4f,\n",
      max_jump_deg, speed, spacing, step);
  for (const auto& [name, f] : {std::pair<const char*, const PathFigures&>{"line", fl}, {"arc", fa}}) {
    std::printf(
        "  \"%s\": {\"status\": %d, \"message\": \"%s\", \"deviation_max_m\": %.3e, \"max_joint_step_deg\": "
        "%.3f, \"duration_s\": %.2f, \"configurations\": %zu, \"planning_time_s\": %.3f},\n",
        name, f.code, f.message.c_str(), f.deviation, f.joint_step * 180.0 / M_PI, f.duration, f.configurations,
        f.plan_time);
  }
  std::printf("  \"arc_chord_sag_m\": %.3e,\n  \"tool_path_deviation_max_m\": %.3e\n}\n", sag,
              (fl.code == 0 && fa.code == 0) ? std::max(fl.deviation, fa.deviation) : -1.0);
  return fl.code == 0 && fa.code == 0 ? 0 : 1;
}
