#include "bus_common.h"

#include <poll.h>

#include <cerrno>

namespace snake_can {
namespace detail {

bool waitFd(int fd, short events, std::chrono::steady_clock::time_point deadline) {
  using Clock = std::chrono::steady_clock;
  for (;;) {
    const auto left = deadline - Clock::now();
    if (left <= Clock::duration::zero()) return false;
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
    struct timespec ts {
      static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)
    };
    struct pollfd p {
      fd, events, 0
    };
    const int r = ::ppoll(&p, 1, &ts, nullptr);
    if (r > 0) return true;
    if (r < 0 && errno != EINTR) throwSystemError(CanStatus::kIoError, "poll", errno);
  }
}

}  // namespace detail
}  // namespace snake_can
