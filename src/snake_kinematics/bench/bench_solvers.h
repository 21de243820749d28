/**
 * @file bench_solvers.h
 * @brief The solver table of bench_ik: every IK solver compared on the same targets registers itself here.
 *
 * To add a solver (e.g. K2's "hybrid"), create a file bench/bench_<name>.cpp (CMake builds every .cpp of bench/
 * into bench_ik, no CMakeLists edit needed) containing one registration:
 *
 *   #include "bench_solvers.h"
 *   #include "snake_kinematics/hybrid_ik.h"
 *   namespace snake_kinematics { namespace bench {
 *   static const RegisterSolver kHybrid(30, "hybrid", [](const BenchContext& ctx) -> SolveFn {
 *     auto solver = std::make_shared<HybridIkSolver>(ctx.model, ...options...);
 *     return [solver](const Pose& target, const DofVector& seed) {
 *       const auto r = solver->solve(target, seed);
 *       return SolveOutcome{r.solution, r.iterations};
 *     };
 *   });
 *   }}
 *
 * The factory runs once; the returned SolveFn is what gets timed.  bench_ik judges every solver the same way
 * (position <= 0.05 mm, orientation <= 0.05 deg with our FK, every limit held), so a solver need not report success.
 * Targets are tool0 poses in the arm_mount frame; DofVector is feed first, then snake_joint_1..16.
 */
#ifndef SNAKE_KINEMATICS_BENCH_SOLVERS_H
#define SNAKE_KINEMATICS_BENCH_SOLVERS_H

#include <functional>
#include <string>
#include <vector>

#include "kdl_reference.h"
#include "snake_kinematics/arm_model.h"
#include "snake_kinematics/kinematics.h"

namespace snake_kinematics {
namespace bench {

/// @brief What a solver factory may use: the arm model and KDL's arm_mount -> tool0 chain from the URDF.
struct BenchContext {
  const ArmModel& model;
  const testing::KdlReference& kdl;  ///< chain arm_mount -> tool0 (feed_joint first), URDF limits
};

/// @brief A solver's answer: the configuration it ends at and the iterations it used (-1 if unknown).
struct SolveOutcome {
  DofVector solution;
  int iterations = -1;
  int spine_joints = -1;  ///< hybrid: joints that stayed on the spine (-1: not a spine solver)
};

/// @brief One timed solve.
using SolveFn = std::function<SolveOutcome(const Pose& target, const DofVector& seed)>;
/// @brief Builds a SolveFn once per run.
using SolverFactory = std::function<SolveFn(const BenchContext&)>;

/// @brief An entry of the table; entries run in ascending @c order.
struct SolverEntry {
  int order;
  std::string name;
  SolverFactory make;
};

/// @brief The table, filled by RegisterSolver objects at static-initialisation time.
std::vector<SolverEntry>& solverTable();

/// @brief Registers a solver: `static const RegisterSolver kMine(order, "name", factory);` in a bench/*.cpp file.
struct RegisterSolver {
  RegisterSolver(int order, std::string name, SolverFactory make) {
    solverTable().push_back(SolverEntry{order, std::move(name), std::move(make)});
  }
};

}  // namespace bench
}  // namespace snake_kinematics

#endif  // SNAKE_KINEMATICS_BENCH_SOLVERS_H
