#include "snake_common/control_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <thread>

using snake_common::DurationHistogram;
using snake_common::FixedRateLoop;

TEST(DurationHistogram, BinsAndQuantiles) {
  DurationHistogram h;
  for (int i = 0; i < 90; ++i) h.add(0.0008);  // < 1 ms
  for (int i = 0; i < 10; ++i) h.add(0.03);    // < 50 ms
  EXPECT_EQ(h.count(), 100u);
  EXPECT_DOUBLE_EQ(h.max(), 0.03);
  EXPECT_DOUBLE_EQ(h.quantile(0.5), 1e-3);
  EXPECT_DOUBLE_EQ(h.quantile(0.95), 5e-2);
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
