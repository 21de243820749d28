/**
 * @file loop_runner.h
 * @brief Runs a poll-based event loop in the caller's thread or in a background thread, with the stop flag
 *        and the eventfd that wakes the loop (shared by the bus server and the motor emulator).
 */
#pragma once

#include <pthread.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace snake_sim {
namespace can {

/** @brief Owner of one event loop's thread, stop flag and wake-up descriptor. */
class LoopRunner {
 public:
  /** @brief Creates the eventfd; throws snake_can::CanError(kIoError) if it cannot. */
  LoopRunner();
  /** @brief Stops and joins the loop. */
  ~LoopRunner();
  LoopRunner(const LoopRunner&) = delete;
  LoopRunner& operator=(const LoopRunner&) = delete;

  /** @brief Runs @p loop in the calling thread; its exceptions propagate. */
  void run(const std::function<void()>& loop);
  /**
   * @brief Runs @p loop in a background thread; an exception ends it and is kept in failure().
   * @param realtime_priority SCHED_FIFO priority (1..99) of that thread alone; 0 = the caller's scheduling
   * @return false where the system does not permit that priority (the loop runs anyway, with the caller's
   *         scheduling); true otherwise
   * @throws std::invalid_argument for a priority outside 0..99
   */
  bool start(std::function<void()> loop, int realtime_priority = 0);
  /** @brief Clears the flag, wakes the loop and joins the background thread (thread-safe). */
  void stop();
  /** @brief Makes the loop's poll() return. */
  void wake();
  /** @brief Consumes pending wake-ups (call when wakeFd() is readable). */
  void drain();

  /** @brief True until stop(). The loop polls on this between waits. */
  bool running() const { return running_.load(); }
  /** @brief Readable when wake() or stop() was called. */
  int wakeFd() const { return wake_fd_; }
  /** @brief What ended a background loop with an exception ("" if none). */
  std::string failure() const;

 private:
  int wake_fd_ = -1;
  std::atomic<bool> running_{false};
  std::thread thread_;
  mutable std::mutex failure_mutex_;
  std::string failure_;
};

/**
 * @brief A mutex with priority inheritance (PTHREAD_PRIO_INHERIT), BasicLockable for std::lock_guard: a
 *        normal-priority thread holding it (e.g. a plant reading the motors) runs at the priority of a real-time
 *        loop waiting for it, so that CPU load on the normal thread cannot stall the loop behind the lock.
 */
class PriorityInheritanceMutex {
 public:
  /** @brief Throws snake_can::CanError(kIoError) if the system has no priority-inheritance mutexes. */
  PriorityInheritanceMutex();
  ~PriorityInheritanceMutex();
  PriorityInheritanceMutex(const PriorityInheritanceMutex&) = delete;
  PriorityInheritanceMutex& operator=(const PriorityInheritanceMutex&) = delete;

  void lock();
  void unlock();

 private:
  pthread_mutex_t mutex_;
};

/**
 * @brief Puts the calling thread, and the threads it starts afterwards, under SCHED_FIFO at @p priority (1..99),
 *        so that a loaded machine delays wake-ups less; the loops sleep in poll() and use little CPU.
 *        snake_common::setRealtimePriority under the name the drivers' test rigs use.
 * @return false (and nothing changes) where the system does not permit it
 */
bool setRealtimePriority(int priority);

}  // namespace can
}  // namespace snake_sim
