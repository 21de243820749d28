#include <snake_sim/can/loop_runner.h>

#include <snake_can/can_error.h>

#include <sched.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <exception>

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

void LoopRunner::start(std::function<void()> loop) {
  running_ = true;
  thread_ = std::thread([this, loop = std::move(loop)] {
    try {
      loop();
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(failure_mutex_);
      failure_ = e.what();
    }
  });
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

bool setRealtimePriority(int priority) {
  if (priority < 1 || priority > 99) return false;
  struct sched_param p;
  p.sched_priority = priority;
  return ::sched_setscheduler(0, SCHED_FIFO, &p) == 0;
}

}  // namespace can
}  // namespace snake_sim
