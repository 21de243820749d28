// The solvers compared by bench_ik: our pseudo-inverse (Algorithm 2) and KDL's NR_JL and LMA on the URDF chain.
#include "bench_solvers.h"

#include <memory>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>

#include "snake_kinematics/differential_ik.h"

namespace snake_kinematics {
namespace bench {

std::vector<SolverEntry>& solverTable() {
  static std::vector<SolverEntry> table;
  return table;
}

namespace {

// Same iteration budget as ours (thesis: 200); eps so that KDL's stop test implies our success tolerances
// (every twist component below 1e-5 m / 1e-5 rad).
constexpr unsigned kKdlMaxIterations = 200;
constexpr double kKdlEps = 1e-5;

KDL::JntArray toJnt(const DofVector& x) {
  KDL::JntArray q(kNumDof);
  for (int i = 0; i < kNumDof; ++i) q(i) = x[i];
  return q;
}

DofVector fromJnt(const KDL::JntArray& q) {
  DofVector x;
  for (int i = 0; i < kNumDof; ++i) x[i] = q(i);
  return x;
}

/// NR_JL does not report its iterations; it runs forward kinematics once per iteration, so count those calls.
class CountingFkSolver : public KDL::ChainFkSolverPos_recursive {
 public:
  explicit CountingFkSolver(const KDL::Chain& chain) : KDL::ChainFkSolverPos_recursive(chain) {}
  int JntToCart(const KDL::JntArray& q, KDL::Frame& p, int segment = -1) override {
    ++calls;
    return KDL::ChainFkSolverPos_recursive::JntToCart(q, p, segment);
  }
  using KDL::ChainFkSolverPos_recursive::JntToCart;
  int calls = 0;
};

const RegisterSolver kPseudoInverse(0, "pseudo_inverse", [](const BenchContext& ctx) -> SolveFn {
  DifferentialIkOptions options = DifferentialIkOptions::withModelWeights(ctx.model);
  options.record_path = false;  // the path is not needed here; recording it costs one allocation per solve
  auto solver = std::make_shared<DifferentialIkSolver>(ctx.model, options);
  return [solver](const Pose& target, const DofVector& seed) {
    const IkResult r = solver->solve(target, seed);
    return SolveOutcome{r.solution, r.iterations};
  };
});

struct NrJlState {
  explicit NrJlState(const testing::KdlReference& kdl)
      : fk(kdl.chain), vel(kdl.chain), ik(kdl.chain, kdl.lower, kdl.upper, fk, vel, kKdlMaxIterations, kKdlEps) {}
  CountingFkSolver fk;
  KDL::ChainIkSolverVel_pinv vel;
  KDL::ChainIkSolverPos_NR_JL ik;
};

const RegisterSolver kKdlNrJl(10, "kdl_nr_jl", [](const BenchContext& ctx) -> SolveFn {
  auto state = std::make_shared<NrJlState>(ctx.kdl);
  return [state](const Pose& target, const DofVector& seed) {
    KDL::JntArray out(kNumDof);
    state->fk.calls = 0;
    state->ik.CartToJnt(toJnt(seed), testing::toKdl(target), out);
    return SolveOutcome{fromJnt(out), std::max(0, state->fk.calls - 1)};
  };
});

const RegisterSolver kKdlLma(20, "kdl_lma", [](const BenchContext& ctx) -> SolveFn {
  // Unit task weights: KDL's default (1, 1, 1, 0.01, 0.01, 0.01) would stop at ~1e-3 rad, above our tolerance.
  Eigen::Matrix<double, 6, 1> weights = Eigen::Matrix<double, 6, 1>::Ones();
  auto ik = std::make_shared<KDL::ChainIkSolverPos_LMA>(ctx.kdl.chain, weights, kKdlEps, kKdlMaxIterations);
  return [ik](const Pose& target, const DofVector& seed) {
    KDL::JntArray out(kNumDof);
    ik->CartToJnt(toJnt(seed), testing::toKdl(target), out);
    return SolveOutcome{fromJnt(out), ik->lastNrOfIter};
  };
});

}  // namespace
}  // namespace bench
}  // namespace snake_kinematics
