// The real-time verdict the simulator nodes publish on /diagnostics.
#include <snake_sim/can/realtime_window.h>

#include <gtest/gtest.h>

using snake_sim::can::judgeRealtime;
using snake_sim::can::RealtimeLevel;
using snake_sim::can::RealtimeWindow;

TEST(RealtimeWindow, CountsLateEventsAboveTheThreshold) {
  RealtimeWindow w;
  w.add(-0.001, 1e-3);  // early: 0 late
  w.add(0.0005, 1e-3);
  w.add(0.0015, 1e-3);
  EXPECT_EQ(w.events, 3u);
  EXPECT_EQ(w.late, 1u);
  EXPECT_EQ(w.lateness.count(), 3u);
  EXPECT_DOUBLE_EQ(w.lateness.max(), 0.0015);
}

TEST(RealtimeWindow, VerdictOkWarnError) {
  RealtimeWindow w;
  w.seconds = 1.0;
  for (int i = 0; i < 100; ++i) w.add(0.0002, 1e-3);
  auto v = judgeRealtime(w, 1e-3, "frames delivered");
  EXPECT_EQ(v.level, RealtimeLevel::kOk);
  EXPECT_EQ(v.message, "real time kept: 100 frames delivered in 1.0 s, worst 0.20 ms late");

  w.add(0.003, 1e-3);  // late, but not enough to cost a driver its replies
  v = judgeRealtime(w, 1e-3, "frames delivered");
  EXPECT_EQ(v.level, RealtimeLevel::kWarn);
  EXPECT_NE(v.message.find("cannot keep real time: 1 of 101 frames delivered more than 1.0 ms late in the last "
                           "1.0 s (worst 3.00 ms)"),
            std::string::npos)
      << v.message;

  w.add(snake_sim::can::kRealtimeErrorLateness, 1e-3);
  v = judgeRealtime(w, 1e-3, "replies sent");
  EXPECT_EQ(v.level, RealtimeLevel::kError);
  EXPECT_NE(v.message.find("2 of 102 replies sent"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("the simulator's doing, not a device's"), std::string::npos) << v.message;
}
