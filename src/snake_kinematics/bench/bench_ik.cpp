// bench_ik: every registered IK solver (bench_solvers.h) on the same seeded random reachable 6-D targets, from the
// straight arm and from a seed within +-5 deg of the answer; writes JSON to --out and stdout.
//
//   devel/lib/snake_kinematics/bench_ik [--arm config/arm.yaml] [--urdf urdf/snake.urdf]
//                                        [--out bench/results/ik.json] [--samples 1000] [--seed 42]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench_solvers.h"

namespace sk = snake_kinematics;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kPositionTolerance = 0.05e-3;         // m (issue #3 success criterion)
constexpr double kOrientationTolerance = 0.05 * kDeg;  // rad
constexpr double kNearJoint = 5 * kDeg;                // near seed: +-5 deg per joint ...
constexpr double kNearFeed = 0.010;                    // ... and +-10 mm of feed

struct Args {
  std::string arm = "config/arm.yaml";
  std::string urdf = "urdf/snake.urdf";
  std::string out = "bench/results/ik.json";
  int samples = 1000;
  unsigned seed = 42;
  int repeats = 3;
};

[[noreturn]] void usage(const std::string& error) {
  std::cerr << "bench_ik: " << error << "\nusage: bench_ik [--arm FILE] [--urdf FILE] [--out FILE] [--samples N]"
            << " [--seed S] [--repeats R]\n";
  std::exit(2);
}

Args parseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") usage("help");
    if (i + 1 >= argc) usage("missing value after " + flag);
    const std::string value = argv[++i];
    if (flag == "--arm") {
      a.arm = value;
    } else if (flag == "--urdf") {
      a.urdf = value;
    } else if (flag == "--out") {
      a.out = value;
    } else if (flag == "--samples") {
      a.samples = std::atoi(value.c_str());
      if (a.samples < 1) usage("--samples must be >= 1");
    } else if (flag == "--seed") {
      a.seed = static_cast<unsigned>(std::strtoul(value.c_str(), nullptr, 10));
    } else if (flag == "--repeats") {
      a.repeats = std::atoi(value.c_str());
      if (a.repeats < 1) usage("--repeats must be >= 1");
    } else {
      usage("unknown flag " + flag);
    }
  }
  return a;
}

struct Problem {
  sk::Pose target;
  sk::DofVector straight_seed;
  sk::DofVector near_seed;
};

std::vector<Problem> makeProblems(const sk::ArmModel& model, int n, unsigned seed) {
  std::mt19937 rng(seed);
  const sk::DofVector lo = model.lowerLimits(), hi = model.upperLimits();
  std::vector<Problem> problems;
  problems.reserve(n);
  for (int k = 0; k < n; ++k) {
    sk::DofVector answer;
    for (int i = 0; i < sk::kNumDof; ++i) answer[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
    sk::DofVector near = answer;
    near[sk::kFeedIndex] += std::uniform_real_distribution<double>(-kNearFeed, kNearFeed)(rng);
    std::uniform_real_distribution<double> joint_offset(-kNearJoint, kNearJoint);
    for (int i = 1; i < sk::kNumDof; ++i) near[i] += joint_offset(rng);
    problems.push_back(
        Problem{sk::forwardKinematics(model, answer), sk::DofVector::Zero(), near.cwiseMax(lo).cwiseMin(hi)});
  }
  return problems;
}

struct Stats {
  double success_rate = 0.0;
  double median_ms = 0.0;
  double p95_ms = 0.0;
  double max_ms = 0.0;
  double max_limit_violation_rad = 0.0;
  double max_feed_violation_m = 0.0;
  double median_iterations = -1.0;
  double median_position_error_m = 0.0;
  double median_orientation_error_rad = 0.0;
  double whole_spine_rate = -1.0;  ///< spine solvers: share of solves that kept every spine joint on the spine
};

constexpr int kHybridSpineJoints = 8;  // bench_hybrid.cpp: the real arm's 4 segments on the spine

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double pos = p * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

// Every target is solved in `repeats` passes over all targets (a solver's state, such as the hybrid's spine of the
// last seed, carries over between consecutive targets only, as in one pass); per target the fastest pass counts,
// so a burst of load from other jobs on this shared machine does not decide a ratio. The answers are the first
// pass's (the solvers are deterministic).
Stats run(const sk::bench::SolveFn& solve, const sk::ArmModel& model, const std::vector<Problem>& problems, bool near,
          int repeats) {
  using Clock = std::chrono::steady_clock;
  const sk::DofVector lo = model.lowerLimits(), hi = model.upperLimits();
  std::vector<double> ms(problems.size(), INFINITY), iterations, pos_err, ori_err;
  std::vector<sk::bench::SolveOutcome> outcomes(problems.size());
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t k = 0; k < problems.size(); ++k) {
      const Problem& p = problems[k];
      const Clock::time_point t0 = Clock::now();
      sk::bench::SolveOutcome out = solve(p.target, near ? p.near_seed : p.straight_seed);
      const Clock::time_point t1 = Clock::now();
      ms[k] = std::min(ms[k], std::chrono::duration<double, std::milli>(t1 - t0).count());
      if (r == 0) outcomes[k] = std::move(out);
    }
  }
  int ok = 0, spine_solves = 0, whole_spine = 0;
  Stats s;
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Problem& p = problems[k];
    const sk::bench::SolveOutcome& out = outcomes[k];
    if (out.iterations >= 0) iterations.push_back(out.iterations);
    if (out.spine_joints >= 0) {
      ++spine_solves;
      whole_spine += out.spine_joints == kHybridSpineJoints;
    }
    const sk::DofVector& x = out.solution;
    double joint_violation = 0.0;
    for (int i = 1; i < sk::kNumDof; ++i) joint_violation = std::max({joint_violation, x[i] - hi[i], lo[i] - x[i]});
    const double feed_violation = std::max({0.0, x[0] - hi[0], lo[0] - x[0]});
    s.max_limit_violation_rad = std::max(s.max_limit_violation_rad, joint_violation);
    s.max_feed_violation_m = std::max(s.max_feed_violation_m, feed_violation);
    double position = INFINITY, orientation = INFINITY;
    if (x.allFinite()) {
      const sk::Pose reached = sk::forwardKinematics(model, x);
      position = (reached.translation() - p.target.translation()).norm();
      orientation = sk::rotationDistance(reached, p.target);
    }
    pos_err.push_back(position);
    ori_err.push_back(orientation);
    ok += position <= kPositionTolerance && orientation <= kOrientationTolerance && model.withinLimits(x);
  }
  s.success_rate = static_cast<double>(ok) / problems.size();
  s.median_ms = percentile(ms, 0.5);
  s.p95_ms = percentile(ms, 0.95);
  s.max_ms = *std::max_element(ms.begin(), ms.end());
  if (!iterations.empty()) s.median_iterations = percentile(iterations, 0.5);
  s.median_position_error_m = percentile(pos_err, 0.5);
  s.median_orientation_error_rad = percentile(ori_err, 0.5);
  if (spine_solves > 0) s.whole_spine_rate = static_cast<double>(whole_spine) / spine_solves;
  return s;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

std::string statsJson(const Stats& s, const Stats* nr_jl, const std::string& indent) {
  std::ostringstream o;
  o << "{\n"
    << indent << "  \"success_rate\": " << num(s.success_rate) << ",\n"
    << indent << "  \"median_ms\": " << num(s.median_ms) << ",\n"
    << indent << "  \"p95_ms\": " << num(s.p95_ms) << ",\n"
    << indent << "  \"max_ms\": " << num(s.max_ms) << ",\n"
    << indent << "  \"max_limit_violation_rad\": " << num(s.max_limit_violation_rad) << ",\n"
    << indent << "  \"max_feed_violation_m\": " << num(s.max_feed_violation_m) << ",\n"
    << indent << "  \"median_iterations\": " << (s.median_iterations < 0 ? "null" : num(s.median_iterations)) << ",\n"
    << indent << "  \"median_position_error_m\": " << num(s.median_position_error_m) << ",\n"
    << indent << "  \"median_orientation_error_rad\": " << num(s.median_orientation_error_rad);
  if (s.whole_spine_rate >= 0) o << ",\n" << indent << "  \"whole_spine_rate\": " << num(s.whole_spine_rate);
  if (nr_jl) {
    o << ",\n"
      << indent << "  \"median_speedup_vs_kdl_nr_jl\": " << num(nr_jl->median_ms / s.median_ms) << ",\n"
      << indent << "  \"p95_speedup_vs_kdl_nr_jl\": " << num(nr_jl->p95_ms / s.p95_ms) << ",\n"
      << indent << "  \"success_rate_minus_kdl_nr_jl\": " << num(s.success_rate - nr_jl->success_rate);
  }
  o << "\n" << indent << "}";
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parseArgs(argc, argv);
  sk::ArmModel model;
  sk::testing::KdlReference kdl;
  try {
    model = sk::loadArmModel(args.arm);
    kdl = sk::testing::KdlReference::load(args.urdf, "arm_mount", model.tip_frame);
  } catch (const std::exception& e) {
    std::cerr << "bench_ik: " << e.what() << "\n";
    return 1;
  }
  if (kdl.chain.getNrOfJoints() != static_cast<unsigned>(sk::kNumDof)) {
    std::cerr << "bench_ik: the URDF chain arm_mount -> " << model.tip_frame << " has " << kdl.chain.getNrOfJoints()
              << " joints, expected " << sk::kNumDof << "\n";
    return 1;
  }
  std::vector<sk::bench::SolverEntry> table = sk::bench::solverTable();
  std::stable_sort(table.begin(), table.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  const std::vector<Problem> problems = makeProblems(model, args.samples, args.seed);
  const sk::bench::BenchContext ctx{model, kdl};

  // Run every solver on both starts; keep KDL NR_JL's figures for the ratios.
  std::map<std::string, std::map<std::string, Stats>> results;
  for (const auto& entry : table) {
    const sk::bench::SolveFn solve = entry.make(ctx);
    for (const bool near : {false, true}) {
      results[entry.name][near ? "near_seed" : "straight_arm"] = run(solve, model, problems, near, args.repeats);
      std::cerr << "bench_ik: " << entry.name << (near ? " near_seed" : " straight_arm") << " done\n";
    }
  }

  std::ostringstream json;
  json << "{\n"
       << "  \"benchmark\": \"ik\",\n"
       << "  \"samples\": " << args.samples << ",\n"
       << "  \"seed\": " << args.seed << ",\n"
       << "  \"repeats\": " << args.repeats << ",\n"
       << "  \"timing\": \"every target solved in repeats passes over all targets (solver state carries over between "
          "consecutive targets only); per target the fastest pass counts; answers from the first pass\",\n"
       << "  \"targets\": \"forward kinematics of uniform random in-limit configurations (feed + 16 joints), full 6-D "
          "pose of tool0 in arm_mount\",\n"
       << "  \"starts\": {\"straight_arm\": \"all zeros\", \"near_seed\": \"answer + U(-5 deg, 5 deg) per joint, "
          "U(-10 mm, 10 mm) feed, clipped to the limits\"},\n"
       << "  \"success\": {\"position_m\": " << num(kPositionTolerance)
       << ", \"orientation_rad\": " << num(kOrientationTolerance) << ", \"limits\": \"all held, no tolerance\"},\n"
       << "  \"solvers\": {";
  bool first = true;
  for (const auto& entry : table) {
    json << (first ? "\n" : ",\n") << "    \"" << entry.name << "\": {";
    first = false;
    bool first_start = true;
    for (const char* start : {"straight_arm", "near_seed"}) {
      const bool kdl_reference = entry.name == "kdl_nr_jl" || results.count("kdl_nr_jl") == 0;
      const Stats* nr_jl = kdl_reference ? nullptr : &results["kdl_nr_jl"][start];
      json << (first_start ? "\n" : ",\n") << "      \"" << start
           << "\": " << statsJson(results[entry.name][start], nr_jl, "      ");
      first_start = false;
    }
    json << "\n    }";
  }
  json << "\n  }\n}\n";

  std::cout << json.str();
  const std::filesystem::path out(args.out);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  std::ofstream file(out);
  file << json.str();
  if (!file) {
    std::cerr << "bench_ik: cannot write " << args.out << "\n";
    return 1;
  }
  std::cerr << "bench_ik: wrote " << args.out << "\n";
  return 0;
}
