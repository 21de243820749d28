#include "snake_common/control_loop.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace snake_common {

bool setRealtimePriority(int priority) {
  if (priority <= 0) return false;
  struct sched_param p {};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

PriorityInheritanceMutex::PriorityInheritanceMutex() {
  pthread_mutexattr_t attr;
  ::pthread_mutexattr_init(&attr);
  int e = ::pthread_mutexattr_setprotocol(&attr, PTHREAD_PRIO_INHERIT);
  if (e == 0) e = ::pthread_mutex_init(&mutex_, &attr);
  ::pthread_mutexattr_destroy(&attr);
  if (e != 0) throw std::system_error(e, std::generic_category(), "priority-inheritance mutex");
}

PriorityInheritanceMutex::~PriorityInheritanceMutex() { ::pthread_mutex_destroy(&mutex_); }

void PriorityInheritanceMutex::lock() {
  const int e = ::pthread_mutex_lock(&mutex_);
  if (e != 0) throw std::system_error(e, std::generic_category(), "priority-inheritance mutex lock");
}

void PriorityInheritanceMutex::unlock() { ::pthread_mutex_unlock(&mutex_); }

double DurationHistogram::upperEdge(int i) {
  // 0.1 ms * 2^(i/1.5...): edges 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500 ms, 1 s, then open.
  static constexpr double kEdges[kBins] = {1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2,
                                           5e-2, 1e-1, 2e-1, 5e-1, 1.0,  2.0,  5.0,  INFINITY};
  return kEdges[i];
}

void DurationHistogram::add(double seconds) {
  int i = 0;
  while (i < kBins - 1 && seconds > upperEdge(i)) ++i;
  ++bins_[i];
  ++count_;
  sum_ += seconds;
  if (seconds > max_) max_ = seconds;
}

double DurationHistogram::quantile(double q) const {
  if (count_ == 0) return 0.0;
  const double want = q * static_cast<double>(count_);
  std::uint64_t acc = 0;
  for (int i = 0; i < kBins; ++i) {
    acc += bins_[i];
    if (static_cast<double>(acc) >= want) return i == kBins - 1 ? max_ : std::min(upperEdge(i), max_);
  }
  return max_;
}

std::string DurationHistogram::toString() const {
  std::string s;
  char buf[48];
  for (int i = 0; i < kBins; ++i) {
    if (!bins_[i]) continue;
    const double e = upperEdge(i);
    if (std::isinf(e))
      std::snprintf(buf, sizeof(buf), ">%gms:%llu", upperEdge(i - 1) * 1e3, static_cast<unsigned long long>(bins_[i]));
    else
      std::snprintf(buf, sizeof(buf), "<%gms:%llu", e * 1e3, static_cast<unsigned long long>(bins_[i]));
    if (!s.empty()) s += ' ';
    s += buf;
  }
  return s;
}

FixedRateLoop::FixedRateLoop(double rate_hz, int realtime_priority) : priority_(realtime_priority) {
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) throw std::invalid_argument("FixedRateLoop: rate must be > 0 Hz");
  if (realtime_priority < 0 || realtime_priority > 99)
    throw std::invalid_argument("FixedRateLoop: realtime priority must be in 0..99");
  period_ = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
}

void FixedRateLoop::run(const std::function<bool()>& body) {
  const bool rt = setRealtimePriority(priority_);
  {
    std::lock_guard<PriorityInheritanceMutex> l(stats_mutex_);
    stats_.realtime = rt;
  }
  auto next = Clock::now();
  Clock::time_point last_start{};
  while (running_) {
    const auto start = Clock::now();
    const bool go_on = body();
    const auto end = Clock::now();
    {
      std::lock_guard<PriorityInheritanceMutex> l(stats_mutex_);
      ++stats_.cycles;
      stats_.last_busy = std::chrono::duration<double>(end - start).count();
      stats_.busy.add(stats_.last_busy);
      stats_.lateness.add(std::max(0.0, std::chrono::duration<double>(start - next).count()));
      if (last_start != Clock::time_point{}) {
        stats_.last_period = std::chrono::duration<double>(start - last_start).count();
        stats_.period.add(stats_.last_period);
      }
    }
    last_start = start;
    if (!go_on) break;
    next += period_;
    if (end > next + period_) {
      // Overrun by more than a period: start again from now rather than run a burst of catch-up cycles.
      std::lock_guard<PriorityInheritanceMutex> l(stats_mutex_);
      ++stats_.overruns;
      next = end;
    }
    std::this_thread::sleep_until(next);
  }
}

CycleStatistics FixedRateLoop::statistics() const {
  std::lock_guard<PriorityInheritanceMutex> l(stats_mutex_);
  return stats_;
}

void FixedRateLoop::resetStatistics() {
  std::lock_guard<PriorityInheritanceMutex> l(stats_mutex_);
  const bool rt = stats_.realtime;
  stats_ = CycleStatistics();
  stats_.realtime = rt;
}

}  // namespace snake_common
