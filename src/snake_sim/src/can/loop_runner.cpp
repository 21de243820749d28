#include <snake_sim/can/loop_runner.h>

#include <snake_can/can_error.h>
#include <snake_common/control_loop.h>

#include <sched.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <exception>
#include <stdexcept>
#include <string>

namespace snake_sim {
namespace can {

LoopRunner::LoopRunner() : wake_fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (wake_fd_ < 0) snake_can::throwSystemError(snake_can::CanStatus::kIoError, "eventfd", errno);
}

LoopRunner::~LoopRunner() {
  stop();
  ::close(wake_fd_);
}

void LoopRunner::run(const std::function<void()>& loop) {
  running_ = true;
  loop();
}

bool LoopRunner::start(std::function<void()> loop, int realtime_priority) {
  if (realtime_priority < 0 || realtime_priority > 99)
    throw std::invalid_argument("realtime priority must be in [0, 99], not " + std::to_string(realtime_priority));
  running_ = true;
  thread_ = std::thread([this, loop = std::move(loop)] {
    try {
      loop();
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(failure_mutex_);
      failure_ = e.what();
    }
  });
  if (realtime_priority == 0) return true;
  struct sched_param p;
  p.sched_priority = realtime_priority;
  return ::pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &p) == 0;
}

void LoopRunner::stop() {
  running_ = false;
  wake();
  if (thread_.joinable()) thread_.join();
}

void LoopRunner::wake() {
  const uint64_t one = 1;
  (void)!::write(wake_fd_, &one, sizeof one);
}

void LoopRunner::drain() {
  uint64_t v;
  (void)!::read(wake_fd_, &v, sizeof v);
}

std::string LoopRunner::failure() const {
  std::lock_guard<std::mutex> lock(failure_mutex_);
  return failure_;
}

PriorityInheritanceMutex::PriorityInheritanceMutex() {
  pthread_mutexattr_t attr;
  ::pthread_mutexattr_init(&attr);
  int e = ::pthread_mutexattr_setprotocol(&attr, PTHREAD_PRIO_INHERIT);
  if (e == 0) e = ::pthread_mutex_init(&mutex_, &attr);
  ::pthread_mutexattr_destroy(&attr);
  if (e != 0) snake_can::throwSystemError(snake_can::CanStatus::kIoError, "priority-inheritance mutex", e);
}

PriorityInheritanceMutex::~PriorityInheritanceMutex() { ::pthread_mutex_destroy(&mutex_); }

void PriorityInheritanceMutex::lock() {
  const int e = ::pthread_mutex_lock(&mutex_);
  if (e != 0) snake_can::throwSystemError(snake_can::CanStatus::kIoError, "mutex lock", e);
}

void PriorityInheritanceMutex::unlock() { ::pthread_mutex_unlock(&mutex_); }

bool setRealtimePriority(int priority) { return snake_common::setRealtimePriority(priority); }

}  // namespace can
}  // namespace snake_sim
