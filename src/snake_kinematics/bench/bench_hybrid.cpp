// Registers the hybrid solver (Algorithm 4, 4 segments = 8 joints on the spine, virtual weight 75) in bench_ik.
//
// bench_ik's interface gives a target and a seed only, while the hybrid also needs a spine.  The spine is the seed's
// own shape (spineFromConfiguration(): base line behind the arm, the segment nodes, 0.5 m ahead of tool0), built
// inside the timed call; only when the seed equals the previous call's seed (the straight-arm start) is the spine
// reused, as a spine manager would keep it between solves.  The hybrid keeps joints 1-8 on that spine while its
// tail can reach the target from there and otherwise releases spine joints (HybridIkOptions::min_spine_joints = 0,
// the default): bench_ik's targets are fully random 16-joint configurations, so from the straight arm most of them
// need joints 1-8 bent, i.e. a release (bench_ik reports the share of solves that kept all 8 on the spine).
#include "bench_solvers.h"

#include <memory>
#include <optional>

#include "snake_kinematics/hybrid_ik.h"
#include "snake_kinematics/spine.h"

namespace snake_kinematics {
namespace bench {
namespace {

struct HybridState {
  explicit HybridState(const ArmModel& model) : model(model), solver(model, makeOptions(model)) {}
  static HybridIkOptions makeOptions(const ArmModel& model) {
    HybridIkOptions o = HybridIkOptions::withModelWeights(model);
    o.ik.record_path = false;
    return o;
  }
  const ArmModel& model;
  HybridIkSolver solver;
  DofVector last_seed = DofVector::Constant(std::numeric_limits<double>::quiet_NaN());
  std::optional<CubicBSpline> spine;
  FtlNodes nodes;  ///< the seed's node parameters on the spine (known from the interpolation)
};

const RegisterSolver kHybrid(30, "hybrid", [](const BenchContext& ctx) -> SolveFn {
  auto state = std::make_shared<HybridState>(ctx.model);
  return [state](const Pose& target, const DofVector& seed) {
    if (!state->spine || seed != state->last_seed) {
      state->spine.emplace(spineFromConfiguration(state->model, seed, SpineExtension(), &state->nodes));
      state->last_seed = seed;
    }
    const IkResult r = state->solver.solve(*state->spine, target, seed, &state->nodes);
    return SolveOutcome{r.solution, r.iterations, r.spine_joints};
  };
});

}  // namespace
}  // namespace bench
}  // namespace snake_kinematics
