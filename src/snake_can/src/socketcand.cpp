#include <snake_can/socketcand.h>

#include "bus_common.h"

#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace snake_can {
namespace socketcand {
namespace {

constexpr size_t kMaxMessage = 1024;

std::string formatId(const Frame& f) {
  char buf[16];
  if (isErrorFrame(f)) {
    std::snprintf(buf, sizeof buf, "%08X", f.can_id & (CAN_ERR_FLAG | CAN_ERR_MASK));
  } else if (isExtended(f)) {
    std::snprintf(buf, sizeof buf, "%08X", frameId(f));
  } else {
    std::snprintf(buf, sizeof buf, "%03X", frameId(f));
  }
  return buf;
}

uint32_t parseHex(const std::string& s, uint32_t max, const char* what) {
  if (s.empty() || s.size() > 8) throw CanError(CanStatus::kProtocolError, std::string("bad ") + what + " '" + s + "'");
  uint32_t v = 0;
  for (char c : s) {
    int d;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
    else throw CanError(CanStatus::kProtocolError, std::string("bad ") + what + " '" + s + "'");
    v = v * 16 + static_cast<uint32_t>(d);
  }
  if (v > max) throw CanError(CanStatus::kProtocolError, std::string(what) + " '" + s + "' out of range");
  return v;
}

/** The id field: 8 digits mean a 29-bit id (or, received only, an error frame id), fewer an 11-bit one. */
canid_t parseId(const std::string& s, bool allow_error) {
  if (s.size() == 8) {
    const uint32_t v = parseHex(s, 0xFFFFFFFFu, "CAN id");
    if (allow_error && (v & CAN_ERR_FLAG) && !(v & ~(CAN_ERR_FLAG | CAN_ERR_MASK))) return v;
    if (v > CAN_EFF_MASK) throw CanError(CanStatus::kProtocolError, "CAN id '" + s + "' out of range");
    return v | CAN_EFF_FLAG;
  }
  return parseHex(s, CAN_SFF_MASK, "CAN id");
}

}  // namespace

std::string formatSend(const Frame& f) {
  if (isErrorFrame(f)) throw CanError(CanStatus::kInvalidArgument, "socketcand cannot send an error frame");
  if (isRemote(f)) throw CanError(CanStatus::kInvalidArgument, "socketcand raw mode cannot send a remote frame");
  std::string s = "< send " + formatId(f) + " " + std::to_string(f.can_dlc);
  char buf[8];
  for (int i = 0; i < f.can_dlc && i < CAN_MAX_DLEN; ++i) {
    std::snprintf(buf, sizeof buf, " %02X", f.data[i]);
    s += buf;
  }
  return s + " >";
}

std::string formatFrame(const Frame& f, double time_s) {
  char ts[48];
  const long long sec = static_cast<long long>(time_s);
  long long usec = static_cast<long long>((time_s - static_cast<double>(sec)) * 1e6 + 0.5);
  if (usec > 999999) usec = 999999;
  std::snprintf(ts, sizeof ts, "%lld.%06lld", sec, usec);
  std::string s = "< frame " + formatId(f) + " " + ts + " ";
  char buf[4];
  for (int i = 0; i < f.can_dlc && i < CAN_MAX_DLEN; ++i) {
    std::snprintf(buf, sizeof buf, "%02X", f.data[i]);
    s += buf;
  }
  return s + " >";
}

std::optional<Message> takeMessage(std::string& buffer) {
  size_t start = 0;
  while (start < buffer.size() && std::isspace(static_cast<unsigned char>(buffer[start]))) ++start;
  if (start == buffer.size()) {
    buffer.clear();
    return std::nullopt;
  }
  if (buffer[start] != '<')
    throw CanError(CanStatus::kProtocolError, "socketcand: expected '<', got '" + buffer.substr(start, 32) + "'");
  const size_t end = buffer.find('>', start);
  if (end == std::string::npos) {
    if (buffer.size() - start > kMaxMessage) throw CanError(CanStatus::kProtocolError, "socketcand: message too long");
    if (start > 0) buffer.erase(0, start);
    return std::nullopt;
  }
  std::istringstream words(buffer.substr(start + 1, end - start - 1));
  buffer.erase(0, end + 1);
  Message m;
  words >> m.command;
  for (std::string w; words >> w;) m.args.push_back(w);
  if (m.command.empty()) throw CanError(CanStatus::kProtocolError, "socketcand: empty message");
  return m;
}

Frame parseFrame(const Message& m, bool is_send) {
  Frame f;
  std::memset(&f, 0, sizeof f);
  if (is_send) {
    // < send ID DLC B0 .. Bn >
    if (m.args.size() < 2) throw CanError(CanStatus::kProtocolError, "socketcand send: missing id or dlc");
    f.can_id = parseId(m.args[0], false);
    const uint32_t dlc = parseHex(m.args[1], CAN_MAX_DLEN, "dlc");
    if (m.args.size() != 2 + dlc)
      throw CanError(CanStatus::kProtocolError, "socketcand send: dlc " + std::to_string(dlc) + " but " +
                                                    std::to_string(m.args.size() - 2) + " data bytes");
    f.can_dlc = static_cast<uint8_t>(dlc);
    for (uint32_t i = 0; i < dlc; ++i) f.data[i] = static_cast<uint8_t>(parseHex(m.args[2 + i], 0xFF, "data byte"));
    return f;
  }
  // < frame ID SEC.USEC DATA >   (DATA absent for an empty frame)
  if (m.args.size() < 2 || m.args.size() > 3)
    throw CanError(CanStatus::kProtocolError, "socketcand frame: expected id, time and data");
  f.can_id = parseId(m.args[0], true);
  const std::string data = m.args.size() == 3 ? m.args[2] : "";
  if (data.size() % 2 != 0 || data.size() > 2 * CAN_MAX_DLEN)
    throw CanError(CanStatus::kProtocolError, "socketcand frame: bad data '" + data + "'");
  f.can_dlc = static_cast<uint8_t>(data.size() / 2);
  for (size_t i = 0; i < f.can_dlc; ++i)
    f.data[i] = static_cast<uint8_t>(parseHex(data.substr(2 * i, 2), 0xFF, "data"));
  return f;
}

}  // namespace socketcand

// ---------------------------------------------------------------------------------------------------------------

namespace {
using Clock = std::chrono::steady_clock;

int connectTcp(const std::string& host, uint16_t port, const std::string& uri, Clock::time_point deadline) {
  struct addrinfo hints;
  std::memset(&hints, 0, sizeof hints);
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  struct addrinfo* res = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &res);
  if (rc != 0) throw CanError(CanStatus::kIoError, "cannot resolve " + uri + ": " + ::gai_strerror(rc));
  int fd = -1;
  int err = ETIMEDOUT;
  for (auto* ai = res; ai != nullptr && fd < 0; ai = ai->ai_next) {
    fd = ::socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, ai->ai_protocol);
    if (fd < 0) {
      err = errno;
      continue;
    }
    // Non-blocking connect, so an unreachable host costs the handshake timeout, not the kernel's minutes.
    if (::connect(fd, ai->ai_addr, ai->ai_addrlen) != 0) {
      err = errno;
      if (err == EINPROGRESS && detail::waitFd(fd, POLLOUT, deadline)) {
        socklen_t len = sizeof err;
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
      } else if (err == EINPROGRESS) {
        err = ETIMEDOUT;
      }
      if (err != 0) {
        ::close(fd);
        fd = -1;
      }
    }
  }
  ::freeaddrinfo(res);
  if (fd < 0) throwSystemError(CanStatus::kIoError, "cannot connect to " + uri, err);
  const int one = 1;
  // Frames are small and latency matters more than packing them.
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return fd;
}

}  // namespace

SocketcandBus::SocketcandBus(const std::string& host, uint16_t port, const std::string& channel, std::string uri,
                             std::chrono::nanoseconds handshake_timeout)
    : fd_(connectTcp(host, port, uri, Clock::now() + handshake_timeout)), uri_(std::move(uri)) {
  try {
    expect("hi", handshake_timeout);
    sendAll("< open " + channel + " >");
    expect("ok", handshake_timeout);
    sendAll("< rawmode >");
    expect("ok", handshake_timeout);
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

SocketcandBus::~SocketcandBus() { ::close(fd_); }

socketcand::Message SocketcandBus::expect(const std::string& command, std::chrono::nanoseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (auto m = socketcand::takeMessage(rx_buffer_)) {
      if (m->command == command) return *m;
      std::string text = m->command;
      for (const auto& a : m->args) text += " " + a;
      throw CanError(CanStatus::kProtocolError, uri_ + ": expected < " + command + " >, got < " + text + " >");
    }
    if (!fill(deadline)) throw CanError(CanStatus::kTimeout, uri_ + ": no < " + command + " > from the server");
  }
}

bool SocketcandBus::fill(Clock::time_point deadline) {
  for (;;) {
    char buf[4096];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      rx_buffer_.append(buf, static_cast<size_t>(n));
      return true;
    }
    if (n == 0) throw CanError(CanStatus::kClosed, "socketcand server closed " + uri_);
    if (errno == EINTR) continue;
    if (errno != EAGAIN)
      throwSystemError(errno == ECONNRESET ? CanStatus::kClosed : CanStatus::kIoError, "recv " + uri_, errno);
    if (!detail::waitFd(fd_, POLLIN, deadline)) return false;
  }
}

void SocketcandBus::sendAll(const std::string& text) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const auto deadline = Clock::now() + write_timeout_;
  size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::send(fd_, text.data() + off, text.size() - off, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      off += static_cast<size_t>(n);
      continue;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN) {
      if (!detail::waitFd(fd_, POLLOUT, deadline))
        throw CanError(CanStatus::kTimeout, "socketcand connection " + uri_ + " does not drain");
      continue;
    }
    throwSystemError(errno == EPIPE || errno == ECONNRESET ? CanStatus::kClosed : CanStatus::kIoError, "send " + uri_,
                     errno);
  }
}

void SocketcandBus::write(const Frame& frame) {
  if (frame.can_dlc > CAN_MAX_DLEN) throw CanError(CanStatus::kInvalidArgument, "DLC above 8 on " + uri_);
  if (bus_off_) throw CanError(CanStatus::kBusOff, "cannot send " + toString(frame) + " on " + uri_);
  sendAll(socketcand::formatSend(frame));
}

CanStatus SocketcandBus::read(Frame& frame, std::chrono::nanoseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    while (auto m = socketcand::takeMessage(rx_buffer_)) {
      if (m->command == "error") {
        std::string text;
        for (const auto& a : m->args) text += " " + a;
        throw CanError(CanStatus::kProtocolError, uri_ + ": server reported an error:" + text);
      }
      if (m->command != "frame") continue;  // e.g. an < echo > answer: nothing for the reader
      frame = socketcand::parseFrame(*m, false);
      if (isErrorFrame(frame)) {
        const CanStatus s = detail::classifyErrorFrame(frame, bus_off_, error_mask_.load());
        if (s != CanStatus::kOk) return s;
        continue;
      }
      std::lock_guard<std::mutex> lock(filter_mutex_);
      if (filter_.accepts(frame)) return CanStatus::kOk;
    }
    // Drain what the socket already holds even for a zero timeout, then wait for the rest.
    if (!fill(timeout <= std::chrono::nanoseconds::zero() ? Clock::now() : deadline)) return CanStatus::kTimeout;
  }
}

void SocketcandBus::setFilters(const std::vector<struct can_filter>& filters) {
  std::lock_guard<std::mutex> lock(filter_mutex_);
  filter_.set(filters);
}

void SocketcandBus::setReceiveOwn(bool enable) {
  if (enable) throw CanError(CanStatus::kUnsupported, "socketcand does not echo a client's own frames (" + uri_ + ")");
}

}  // namespace snake_can
