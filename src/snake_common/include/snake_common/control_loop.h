/**
 * @file control_loop.h
 * @brief The fixed-rate control loop of the drivers (and anything else that runs a cycle), with its cycle
 *        statistics: period and cycle-time histograms, overruns, and the real-time scheduling it got.
 */
#pragma once

#include <pthread.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

namespace snake_common {

/**
 * @brief Puts the calling thread under SCHED_FIFO at @p priority (1..99).
 * @return false (nothing changes) where the system does not permit it, or for priority 0
 */
bool setRealtimePriority(int priority);

/**
 * @brief A mutex with priority inheritance (PTHREAD_PRIO_INHERIT), BasicLockable for std::lock_guard. A
 *        normal-priority thread holding it runs at the priority of the real-time thread waiting for it, so CPU load
 *        on normal threads cannot stall a real-time loop behind a lock it shares with them (a std::mutex can).
 */
class PriorityInheritanceMutex {
 public:
  /** @throws std::system_error where the system has no priority-inheritance mutexes */
  PriorityInheritanceMutex();
  ~PriorityInheritanceMutex();
  PriorityInheritanceMutex(const PriorityInheritanceMutex&) = delete;
  PriorityInheritanceMutex& operator=(const PriorityInheritanceMutex&) = delete;

  /** @throws std::system_error (a deadlock the system detects, or an invalid mutex) */
  void lock();
  void unlock();

 private:
  pthread_mutex_t mutex_;
};

/** @brief Histogram of durations with fixed, log-spaced bins (0.1 ms .. 1 s), for periods and latencies. */
class DurationHistogram {
 public:
  static constexpr int kBins = 16;
  /** @brief Upper edge of bin @p i in seconds (the last bin is open). */
  static double upperEdge(int i);
  void add(double seconds);
  void clear() { *this = DurationHistogram(); }
  std::uint64_t count() const { return count_; }
  double max() const { return max_; }
  double mean() const { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  /**
   * @brief An upper bound of the @p q quantile: the smallest bin edge below which at least fraction @p q of the
   *        samples lie, or the largest sample where that is smaller (0 without samples).
   */
  double quantile(double q) const;
  const std::array<std::uint64_t, kBins>& bins() const { return bins_; }
  /** @brief "<0.5ms:12 <1ms:3 ..." (non-empty bins only). */
  std::string toString() const;

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  double sum_ = 0.0;
  double max_ = 0.0;
};

/** @brief What a loop measured since start (or since the last reset). */
struct CycleStatistics {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;   ///< cycles that started later than one whole period after their deadline
  double last_period = 0.0;     ///< s, start to start
  double last_busy = 0.0;       ///< s, time the body took in the last cycle
  DurationHistogram period;     ///< start-to-start
  DurationHistogram busy;       ///< body durations
  DurationHistogram lateness;   ///< wake-up after the deadline
  bool realtime = false;        ///< the loop thread runs under SCHED_FIFO
};

/**
 * @brief Runs a body at a fixed rate in the calling thread until stop(): absolute deadlines (no drift), no burst
 *        of catch-up cycles after an overrun, statistics of every cycle.
 */
class FixedRateLoop {
 public:
  using Clock = std::chrono::steady_clock;

  /**
   * @param rate_hz cycles per second, > 0
   * @param realtime_priority SCHED_FIFO priority for the loop thread (0 = normal scheduling)
   * @throws std::invalid_argument for a rate that is not positive and finite or a priority outside 0..99
   */
  FixedRateLoop(double rate_hz, int realtime_priority);

  /**
   * @brief Runs @p body once per period in the calling thread until stop() (or until @p body returns false).
   *        Sets the thread's real-time priority first where asked and permitted.
   */
  void run(const std::function<bool()>& body);
  /** @brief Makes run() return after the current cycle, or at once if it has not started (thread-safe); a stopped
   *         loop does not run again. */
  void stop() { running_ = false; }
  bool running() const { return running_; }
  /** @brief A copy of the statistics (thread-safe). */
  CycleStatistics statistics() const;
  /** @brief Clears the histograms and counters (thread-safe); realtime is kept. */
  void resetStatistics();
  Clock::duration period() const { return period_; }

 private:
  Clock::duration period_;
  int priority_;
  std::atomic<bool> running_{true};  // cleared by stop(), even before run()
  mutable PriorityInheritanceMutex stats_mutex_;  // statistics() is read by normal-priority threads
  CycleStatistics stats_;
};

}  // namespace snake_common
