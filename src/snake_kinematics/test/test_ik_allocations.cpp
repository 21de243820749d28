// Checks "no heap allocation in the iteration loop": this binary replaces the global operator new to count calls.
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include "snake_kinematics/differential_ik.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  ++g_allocations;
  const std::size_t a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace sk = snake_kinematics;

TEST(IkAllocations, SolveAllocatesOnlyThePath) {
  const sk::ArmModel model = sk::loadArmModel(SNAKE_ARM_YAML);
  sk::DifferentialIkOptions options = sk::DifferentialIkOptions::withModelWeights(model);
  const sk::DofVector lo = model.lowerLimits(), hi = model.upperLimits();
  std::mt19937 rng(31);
  std::vector<sk::Pose> targets;
  for (int n = 0; n < 50; ++n) {
    sk::DofVector x;
    for (int i = 0; i < sk::kNumDof; ++i) x[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
    targets.push_back(sk::forwardKinematics(model, x));
  }
  for (const bool record : {false, true}) {
    options.record_path = record;
    const sk::DifferentialIkSolver solver(model, options);
    for (const sk::Pose& target : targets) {
      const long before = g_allocations.load();
      const sk::IkResult r = solver.solve(target, sk::DofVector::Zero());
      const long used = g_allocations.load() - before;
      EXPECT_TRUE(r.success());
      EXPECT_GT(r.iterations, 0);
      // Whatever the number of iterations: none without the path, exactly one (the reserve) with it.
      EXPECT_EQ(used, record ? 1 : 0) << r.iterations << " iterations";
    }
  }
}
