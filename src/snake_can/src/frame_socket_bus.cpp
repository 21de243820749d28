#include <snake_can/frame_socket_bus.h>

#include <snake_can/sim_protocol.h>

#include "bus_common.h"

#include <fcntl.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <thread>
#include <vector>

namespace snake_can {
namespace {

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

FrameSocketBus::FrameSocketBus(int fd, std::string uri, bool user_space_filter, bool batch_records)
    : fd_(fd), uri_(std::move(uri)), user_space_filter_(user_space_filter), batch_records_(batch_records) {}

FrameSocketBus::~FrameSocketBus() { ::close(fd_); }

void FrameSocketBus::refuseWhileBusOff(const Frame& frame) const {
  // Error frames are the simulator's fault injection (e.g. the restart): they must pass a bus-off.
  if (bus_off_ && !isErrorFrame(frame))
    throw CanError(CanStatus::kBusOff, "cannot send " + toString(frame) + " on " + uri_);
}

void FrameSocketBus::sendRecord(const void* data, std::size_t size, const std::string& what) {
  const auto deadline = Clock::now() + write_timeout_;
  for (;;) {
    const ssize_t n = ::send(fd_, data, size, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(size)) return;
    if (n >= 0) throw CanError(CanStatus::kIoError, "short write on " + uri_);
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EAGAIN) {
      if (!detail::waitFd(fd_, POLLOUT, deadline))
        throw CanError(CanStatus::kTimeout, "no transmit queue space for " + what + " on " + uri_ + " in time");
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

void FrameSocketBus::write(const Frame& frame) {
  if (frame.can_dlc > CAN_MAX_DLEN) throw CanError(CanStatus::kInvalidArgument, "DLC above 8 on " + uri_);
  refuseWhileBusOff(frame);
  sendRecord(&frame, sizeof frame, toString(frame));
}

bool FrameSocketBus::receive() {
  // Large enough for the biggest batch record; a single frame or a control record is smaller.
  alignas(8) char buf[simBatchRecordSize(kSimMaxBatch)];
  for (;;) {
    const ssize_t n = ::recv(fd_, buf, batch_records_ ? sizeof buf : sizeof(Frame), MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(sizeof(Frame))) {
      Received r;
      std::memcpy(&r.frame, buf, sizeof r.frame);
      r.time = Clock::now();
      rx_.push_back(r);
      return true;
    }
    if (n == 0) throw CanError(CanStatus::kClosed, "peer closed " + uri_);
    if (n > 0) {
      SimBatchHeader h;
      if (batch_records_ && static_cast<size_t>(n) >= sizeof h) {
        std::memcpy(&h, buf, sizeof h);
        if (h.magic == kSimBatchMagic && h.count >= 1 && h.count <= kSimMaxBatch &&
            static_cast<size_t>(n) == simBatchRecordSize(h.count)) {
          for (uint32_t i = 0; i < h.count; ++i) {
            SimTimedFrame t;
            std::memcpy(&t, buf + sizeof h + i * sizeof t, sizeof t);
            rx_.push_back(Received{t.frame, Clock::time_point(std::chrono::nanoseconds(t.time_ns))});
          }
          return true;
        }
      }
      throw CanError(CanStatus::kProtocolError, "record of " + std::to_string(n) + " bytes on " + uri_);
    }
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EAGAIN) return false;
    throwSystemError(statusOfErrno(err), "recv on " + uri_, err);
  }
}

CanStatus FrameSocketBus::read(Frame& frame, std::chrono::nanoseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (rx_.empty() && !receive()) {
      if (timeout <= std::chrono::nanoseconds::zero() || !detail::waitFd(fd_, POLLIN, deadline))
        return CanStatus::kTimeout;
      continue;
    }
    frame = rx_.front().frame;
    last_time_ = rx_.front().time;
    rx_.pop_front();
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

SimCanBus::SimCanBus(const std::string& path) : FrameSocketBus(connectSimSocket(path), "sim://" + path, true, true) {}

void SimCanBus::setFilters(const std::vector<struct can_filter>& filters) {
  std::lock_guard<std::mutex> lock(option_mutex_);
  filter_.set(filters);
}

void SimCanBus::sendControl() {
  SimControl control;
  control.flags = flags_;
  if (::send(fd(), &control, sizeof control, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof control))
    throwSystemError(CanStatus::kIoError, "sending options to " + uri(), errno);
}

void SimCanBus::setReceiveOwn(bool enable) {
  flags_ = enable ? (flags_ | kSimFlagRecvOwn) : (flags_ & ~kSimFlagRecvOwn);
  sendControl();
}

void SimCanBus::setBatchedDelivery(bool enable) {
  flags_ = enable ? (flags_ | kSimFlagBatched) : (flags_ & ~kSimFlagBatched);
  sendControl();
}

void SimCanBus::write(const Frame& frame) { writeBatch(&frame, 1); }

void SimCanBus::writeBatch(const Frame* frames, std::size_t count) {
  // Stamped now: a controller queues the frames when they are written and sends them whatever the CPU does next.
  // The server arbitrates them from this time on, so a server thread that wakes late (a loaded or stalled host) does
  // not shift the bus's schedule: it works the schedule out in the past and hands out what is due at once.
  const Clock::time_point now = Clock::now();
  std::vector<TimedFrame> timed(count);
  for (std::size_t i = 0; i < count; ++i) timed[i] = TimedFrame{frames[i], now};
  writeTimed(timed.data(), count);
}

void SimCanBus::writeTimed(const TimedFrame* frames, std::size_t count) {
  alignas(8) char buf[simBatchRecordSize(kSimMaxBatch)];
  for (std::size_t done = 0; done < count;) {
    const std::size_t n = std::min(kSimMaxBatch, count - done);
    SimBatchHeader h;
    h.count = static_cast<uint32_t>(n);
    std::memcpy(buf, &h, sizeof h);
    for (std::size_t i = 0; i < n; ++i) {
      const TimedFrame& f = frames[done + i];
      if (f.frame.can_dlc > CAN_MAX_DLEN) throw CanError(CanStatus::kInvalidArgument, "DLC above 8 on " + uri());
      refuseWhileBusOff(f.frame);
      SimTimedFrame t;
      std::memset(&t, 0, sizeof t);
      t.frame = f.frame;
      t.time_ns = f.time == Clock::time_point()
                      ? 0
                      : std::chrono::duration_cast<std::chrono::nanoseconds>(f.time.time_since_epoch()).count();
      std::memcpy(buf + sizeof h + i * sizeof t, &t, sizeof t);
    }
    sendRecord(buf, simBatchRecordSize(n), std::to_string(n) + " frames");
    done += n;
  }
}

}  // namespace snake_can
