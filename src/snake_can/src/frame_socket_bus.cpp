#include <snake_can/frame_socket_bus.h>

#include <snake_can/sim_protocol.h>

#include "bus_common.h"

#include <fcntl.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

namespace snake_can {
namespace {

using Clock = std::chrono::steady_clock;

CanStatus statusOfErrno(int err) {
  switch (err) {
    case EPIPE:
    case ECONNRESET:
    case ENOTCONN: return CanStatus::kClosed;
    case ENETDOWN: return CanStatus::kInterfaceDown;
    case ENOBUFS: return CanStatus::kBufferFull;
    default: return CanStatus::kIoError;
  }
}

}  // namespace

socklen_t makeUnixAddress(const std::string& path, struct sockaddr_un& addr) {
  std::memset(&addr, 0, sizeof addr);
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof addr.sun_path)
    throw CanError(CanStatus::kInvalidArgument, "unix socket path '" + path + "' is empty or too long");
  std::memcpy(addr.sun_path, path.data(), path.size());
  // "@name" names Linux's abstract namespace: a leading NUL, no file to clean up.
  if (path[0] == '@') addr.sun_path[0] = '\0';
  return static_cast<socklen_t>(offsetof(struct sockaddr_un, sun_path) + path.size());
}

FrameSocketBus::FrameSocketBus(int fd, std::string uri, bool user_space_filter)
    : fd_(fd), uri_(std::move(uri)), user_space_filter_(user_space_filter) {}

FrameSocketBus::~FrameSocketBus() { ::close(fd_); }

void FrameSocketBus::write(const Frame& frame) {
  if (frame.can_dlc > CAN_MAX_DLEN) throw CanError(CanStatus::kInvalidArgument, "DLC above 8 on " + uri_);
  // Error frames are the simulator's fault injection (e.g. the restart): they must pass a bus-off.
  if (bus_off_ && !isErrorFrame(frame))
    throw CanError(CanStatus::kBusOff, "cannot send " + toString(frame) + " on " + uri_);
  const auto deadline = Clock::now() + write_timeout_;
  for (;;) {
    const ssize_t n = ::send(fd_, &frame, sizeof frame, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(sizeof frame)) return;
    if (n >= 0) throw CanError(CanStatus::kIoError, "short write on " + uri_);
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EAGAIN) {
      if (!detail::waitFd(fd_, POLLOUT, deadline))
        throw CanError(CanStatus::kTimeout, "no transmit queue space on " + uri_ + " in time");
      continue;
    }
    if (err == ENOBUFS) {
      // SocketCAN reports a full tx queue as ENOBUFS and poll() may still say writable: back off briefly.
      if (Clock::now() >= deadline) throwSystemError(CanStatus::kBufferFull, "send on " + uri_, err);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      continue;
    }
    throwSystemError(statusOfErrno(err), "send on " + uri_, err);
  }
}

CanStatus FrameSocketBus::read(Frame& frame, std::chrono::nanoseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const ssize_t n = ::recv(fd_, &frame, sizeof frame, MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(sizeof frame)) {
      if (isErrorFrame(frame)) {
        const CanStatus s = detail::classifyErrorFrame(frame, bus_off_, error_mask_.load());
        if (s != CanStatus::kOk) return s;
        continue;
      }
      if (frame.can_dlc > CAN_MAX_DLEN) throw CanError(CanStatus::kProtocolError, "DLC above 8 received on " + uri_);
      if (user_space_filter_) {
        std::lock_guard<std::mutex> lock(option_mutex_);
        if (!filter_.accepts(frame)) continue;
      }
      return CanStatus::kOk;
    }
    if (n == 0) throw CanError(CanStatus::kClosed, "peer closed " + uri_);
    if (n > 0) throw CanError(CanStatus::kProtocolError, "record of " + std::to_string(n) + " bytes on " + uri_);
    const int err = errno;
    if (err == EINTR) continue;
    if (err != EAGAIN) throwSystemError(statusOfErrno(err), "recv on " + uri_, err);
    if (timeout <= std::chrono::nanoseconds::zero() || !detail::waitFd(fd_, POLLIN, deadline)) return CanStatus::kTimeout;
  }
}

void FrameSocketBus::setErrorMask(can_err_mask_t mask) {
  error_mask_ = mask & CAN_ERR_MASK;
  applyErrorMask(mask & CAN_ERR_MASK);
}

// ---------------------------------------------------------------------------------------------------------------

namespace {

int openRawCanSocket(const std::string& interface) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT)
      throwSystemError(CanStatus::kUnsupported,
                       "this kernel has no AF_CAN / CAN_RAW support, so SocketCAN (" + interface + ") is unavailable",
                       err);
    throwSystemError(CanStatus::kIoError, "socket(PF_CAN)", err);
  }
  struct ifreq ifr;
  std::memset(&ifr, 0, sizeof ifr);
  if (interface.empty() || interface.size() >= sizeof ifr.ifr_name) {
    ::close(fd);
    throw CanError(CanStatus::kInvalidArgument, "bad CAN interface name '" + interface + "'");
  }
  std::memcpy(ifr.ifr_name, interface.data(), interface.size());
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    ::close(fd);
    throwSystemError(CanStatus::kIoError, "no CAN interface '" + interface + "'", err);
  }
  struct sockaddr_can addr;
  std::memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<struct sockaddr*>(&addr), sizeof addr) < 0) {
    const int err = errno;
    ::close(fd);
    throwSystemError(CanStatus::kIoError, "bind CAN_RAW to " + interface, err);
  }
  // Bus-off and restart are always needed to track the controller state; the rest follows setErrorMask().
  const can_err_mask_t mask = CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;
  ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask);
  return fd;
}

int connectSimSocket(const std::string& path) {
  struct sockaddr_un addr;
  const socklen_t len = makeUnixAddress(path, addr);
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd < 0) throwSystemError(CanStatus::kIoError, "socket(AF_UNIX, SOCK_SEQPACKET)", errno);
  if (::connect(fd, reinterpret_cast<struct sockaddr*>(&addr), len) < 0) {
    const int err = errno;
    ::close(fd);
    throwSystemError(CanStatus::kIoError, "no simulated CAN bus listening at '" + path + "'", err);
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  return fd;
}

}  // namespace

SocketCanBus::SocketCanBus(const std::string& interface)
    : FrameSocketBus(openRawCanSocket(interface), "socketcan://" + interface, false) {}

void SocketCanBus::setFilters(const std::vector<struct can_filter>& filters) {
  if (::setsockopt(fd(), SOL_CAN_RAW, CAN_RAW_FILTER, filters.empty() ? nullptr : filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(struct can_filter))) < 0)
    throwSystemError(CanStatus::kIoError, "CAN_RAW_FILTER on " + uri(), errno);
}

void SocketCanBus::setReceiveOwn(bool enable) {
  const int on = enable ? 1 : 0;
  if (::setsockopt(fd(), SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof on) < 0)
    throwSystemError(CanStatus::kIoError, "CAN_RAW_RECV_OWN_MSGS on " + uri(), errno);
}

void SocketCanBus::applyErrorMask(can_err_mask_t mask) {
  const can_err_mask_t m = mask | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;
  if (::setsockopt(fd(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &m, sizeof m) < 0)
    throwSystemError(CanStatus::kIoError, "CAN_RAW_ERR_FILTER on " + uri(), errno);
}

SimCanBus::SimCanBus(const std::string& path) : FrameSocketBus(connectSimSocket(path), "sim://" + path, true) {}

void SimCanBus::setFilters(const std::vector<struct can_filter>& filters) {
  std::lock_guard<std::mutex> lock(option_mutex_);
  filter_.set(filters);
}

void SimCanBus::setReceiveOwn(bool enable) {
  SimControl control;
  control.flags = enable ? kSimFlagRecvOwn : 0;
  if (::send(fd(), &control, sizeof control, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof control))
    throwSystemError(CanStatus::kIoError, "sending options to " + uri(), errno);
}

}  // namespace snake_can
