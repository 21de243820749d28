/**
 * @file bus_statistics.h
 * @brief The bus figures of the driver's diagnostics: cycle rate, bus load and reply round trips over a sliding
 *        window (the last second), and a histogram of every round trip since start.
 */
#pragma once

#include <snake_common/control_loop.h>

#include <cstdint>
#include <deque>
#include <utility>

namespace snake_arm_driver {

/** @brief Sliding-window bus statistics, fed by the control thread (not thread-safe). */
class BusStatistics {
 public:
  /** @param window_s length of the window, s (> 0) */
  explicit BusStatistics(double window_s = 1.0) : window_(window_s) {}

  /** @brief A reply that came @p round_trip s after its request, at time @p t (s). */
  void addRoundTrip(double t, double round_trip);
  /** @brief The end of a cycle at time @p t (s) that put @p bits on the bus; drops what left the window. */
  void endCycle(double t, uint64_t bits);

  /** @brief Cycles per second over the window (0 before two cycles). */
  double cycleRate() const;
  /** @brief Bits on the wire over the window / @p bitrate, 0..1 (0 before two cycles). */
  double busLoad(double bitrate) const;
  /** @brief 99th percentile of the round trips in the window, s (0 without replies). */
  double roundTripP99() const;
  /** @brief Every round trip since start. */
  const snake_common::DurationHistogram& roundTrips() const { return round_trips_; }

 private:
  double span() const;

  double window_;
  std::deque<std::pair<double, uint64_t>> bits_;  ///< (end of cycle, bits)
  std::deque<std::pair<double, double>> rtt_;     ///< (time, round trip)
  snake_common::DurationHistogram round_trips_;
};

}  // namespace snake_arm_driver
