#include "snake_common/control_loop.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

using snake_common::DurationHistogram;
using snake_common::FixedRateLoop;

TEST(DurationHistogram, BinsAndQuantiles) {
  DurationHistogram h;
  for (int i = 0; i < 90; ++i) h.add(0.0008);  // < 1 ms
  for (int i = 0; i < 10; ++i) h.add(0.03);    // < 50 ms
  EXPECT_EQ(h.count(), 100u);
  EXPECT_DOUBLE_EQ(h.max(), 0.03);
  EXPECT_DOUBLE_EQ(h.quantile(0.5), 1e-3);
  EXPECT_DOUBLE_EQ(h.quantile(0.95), 0.03);  // the bin's edge is 50 ms, but no sample lies above 30 ms
  EXPECT_DOUBLE_EQ(h.quantile(0.85), 1e-3);
  EXPECT_EQ(h.toString(), "<1ms:90 <50ms:10");
  h.add(100.0);
  EXPECT_EQ(h.bins()[DurationHistogram::kBins - 1], 1u);
  EXPECT_DOUBLE_EQ(h.quantile(1.0), 100.0);
}

TEST(FixedRateLoop, RefusesBadArguments) {
  EXPECT_THROW(FixedRateLoop(0.0, 0), std::invalid_argument);
  EXPECT_THROW(FixedRateLoop(std::nan(""), 0), std::invalid_argument);
  EXPECT_THROW(FixedRateLoop(100.0, 100), std::invalid_argument);
}

TEST(FixedRateLoop, RunsUntilTheBodySaysStopAndCountsEveryCycle) {
  FixedRateLoop loop(1000.0, 0);
  int n = 0;
  loop.run([&] { return ++n < 20; });
  const auto s = loop.statistics();
  EXPECT_EQ(n, 20);
  EXPECT_EQ(s.cycles, 20u);
  EXPECT_EQ(s.period.count(), 19u);
  EXPECT_EQ(s.busy.count(), 20u);
}

TEST(FixedRateLoop, StopBeforeRunReturnsAtOnce) {
  FixedRateLoop loop(10.0, 0);
  loop.stop();
  int n = 0;
  loop.run([&] { return ++n < 1000; });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(loop.statistics().cycles, 0u);
}

TEST(FixedRateLoop, StopFromAnotherThread) {
  FixedRateLoop loop(500.0, 0);
  std::atomic<int> n{0};
  std::thread t([&] { loop.run([&] { return ++n > 0; }); });
  while (n.load() < 5) std::this_thread::yield();
  loop.stop();
  t.join();
  EXPECT_GE(loop.statistics().cycles, 5u);
}

TEST(FixedRateLoop, AnOverrunDoesNotCauseABurstOfCycles) {
  // One body takes 5 periods: the loop counts an overrun and starts again from then instead of running 5 cycles
  // back to back; the busy histogram shows the long cycle.
  FixedRateLoop loop(200.0, 0);
  int n = 0;
  loop.run([&] {
    ++n;
    if (n == 2) std::this_thread::sleep_for(std::chrono::milliseconds(25));
    return n < 6;
  });
  const auto s = loop.statistics();
  EXPECT_GE(s.overruns, 1u);
  EXPECT_GE(s.busy.max(), 0.025);
  loop.resetStatistics();
  EXPECT_EQ(loop.statistics().cycles, 0u);
}

namespace {

double threadCpuSeconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool pinToCpu(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return ::pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

// The classic inversion on one CPU: a normal thread holds the lock, a SCHED_FIFO 30 thread waits for it, a SCHED_FIFO
// 20 thread spins for 100 ms. Returns how long the high-priority thread waited, or a negative value where real-time
// scheduling is not permitted.
template <class Mutex>
double highPriorityWaitBehindASpinner(int cpu) {
  Mutex m;
  std::atomic<bool> locked{false}, high_started{false}, permitted{true};
  double waited = -1.0;
  std::thread low([&] {
    pinToCpu(cpu);
    std::lock_guard<Mutex> l(m);
    locked = true;
    while (!high_started) std::this_thread::yield();
    const double end = threadCpuSeconds() + 0.02;  // 20 ms of its own CPU time under the lock
    while (threadCpuSeconds() < end) {
    }
  });
  while (!locked) std::this_thread::yield();
  std::thread high([&] {
    pinToCpu(cpu);
    if (!snake_common::setRealtimePriority(30)) permitted = false;
    high_started = true;
    if (!permitted) return;
    const auto t0 = std::chrono::steady_clock::now();
    std::lock_guard<Mutex> l(m);
    waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  std::thread middle([&] {
    pinToCpu(cpu);
    while (!high_started) std::this_thread::yield();
    if (!permitted || !snake_common::setRealtimePriority(20)) return;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
    while (std::chrono::steady_clock::now() < end) {
    }
  });
  high.join();
  middle.join();
  low.join();
  return permitted ? waited : -1.0;
}

}  // namespace

TEST(PriorityInheritanceMutex, ExcludesLikeAMutex) {
  snake_common::PriorityInheritanceMutex m;
  long counter = 0;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 20000; ++i) {
        std::lock_guard<snake_common::PriorityInheritanceMutex> l(m);
        ++counter;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(counter, 80000);
}

TEST(PriorityInheritanceMutex, AHolderPreemptedByAMiddlePriorityThreadStillReleasesIt) {
  cpu_set_t allowed;
  ASSERT_EQ(::sched_getaffinity(0, sizeof allowed, &allowed), 0);
  int cpu = 0;
  while (cpu < CPU_SETSIZE && !CPU_ISSET(cpu, &allowed)) ++cpu;
  // The control: behind a std::mutex the waiter starves for the spinner's 100 ms (the holder cannot run).
  const double plain = highPriorityWaitBehindASpinner<std::mutex>(cpu);
  if (plain < 0.0) GTEST_SKIP() << "SCHED_FIFO is not permitted here";
  // With priority inheritance the holder runs at the waiter's priority and finishes its 20 ms.
  const double inherited = highPriorityWaitBehindASpinner<snake_common::PriorityInheritanceMutex>(cpu);
  std::printf("[ figures  ] wait behind a preempted holder: std::mutex %.1f ms, priority inheritance %.1f ms\n",
              1e3 * plain, 1e3 * inherited);
  EXPECT_GE(plain, 0.09);
  EXPECT_LT(inherited, 0.06);
}
