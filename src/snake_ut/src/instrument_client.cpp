/**
 * @file instrument_client.cpp
 * @brief InstrumentClient: non-blocking POSIX TCP with poll() deadlines, hello/info, configure, trigger, status.
 */
#include "snake_ut/instrument_client.h"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "options_util.h"
#include "snake_ut/errors.h"

namespace snake_ut {

namespace {

using Clock = std::chrono::steady_clock;

Clock::time_point deadlineAfter(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

/** @brief Milliseconds left until @p deadline for poll(), at least 0. */
int msLeft(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return left <= 0 ? 0 : static_cast<int>(left < 1000000 ? left : 1000000);
}

void checkTimeout(double value, const std::string& key) {
  if (!std::isfinite(value) || value <= 0.0 || value > 60.0) {
    detail::invalid(key, std::to_string(value) + " s is outside (0, 60]");
  }
}

}  // namespace

void InstrumentClient::Options::validate(const std::string& prefix) const {
  if (host.empty()) detail::invalid(prefix + ".host", "empty");
  if (port == 0) detail::invalid(prefix + ".port", "0 is not a port");
  checkTimeout(connect_timeout, prefix + ".connect_timeout");
  checkTimeout(io_timeout, prefix + ".io_timeout");
  if (client_name.empty() || client_name.size() > kMaxNameLength) {
    detail::invalid(prefix + ".client_name", "length " + std::to_string(client_name.size()) + " is outside [1, " +
                                                 std::to_string(kMaxNameLength) + "]");
  }
}

InstrumentClient::InstrumentClient(const Options& options) : options_(options) { options_.validate(); }

InstrumentClient::~InstrumentClient() { close(); }

void InstrumentClient::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  have_info_ = false;
  configured_ = false;
  parser_.clear();
}

void InstrumentClient::fail(InstrumentErrorKind kind, const std::string& what, ProtocolErrorCode code) {
  close();
  throw InstrumentError(kind, what, code);
}

const InstrumentInfo& InstrumentClient::info() const {
  if (!have_info_) throw InstrumentError(InstrumentErrorKind::kClosed, "instrument: not connected");
  return info_;
}

void InstrumentClient::connect() {
  close();
  const std::string where = options_.host + ":" + std::to_string(options_.port);
  const auto deadline = deadlineAfter(options_.connect_timeout);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(options_.host.c_str(), std::to_string(options_.port).c_str(), &hints, &found);
  if (rc != 0) throw InstrumentError(InstrumentErrorKind::kConnect, where + ": " + ::gai_strerror(rc));
  std::string last_error = "no address";
  bool timed_out = false;
  for (addrinfo* a = found; a != nullptr && fd_ < 0; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      last_error = std::strerror(errno);
      continue;
    }
    int err = 0;
    if (::connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
      err = errno;
      if (err == EINPROGRESS) {
        pollfd p{fd, POLLOUT, 0};
        int n;
        do {
          n = ::poll(&p, 1, msLeft(deadline));
        } while (n < 0 && errno == EINTR);
        if (n == 0) {
          err = ETIMEDOUT;
          timed_out = true;
        } else {
          socklen_t len = sizeof err;
          if (n < 0 || ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0) err = errno;
        }
      }
    }
    if (err != 0) {
      last_error = std::strerror(err);
      ::close(fd);
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    fd_ = fd;
  }
  ::freeaddrinfo(found);
  if (fd_ < 0) {
    throw InstrumentError(timed_out ? InstrumentErrorKind::kTimeout : InstrumentErrorKind::kConnect,
                          where + ": cannot connect: " + last_error);
  }
  HelloRequest hello;
  hello.client_name = options_.client_name;
  const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
  InstrumentInfo info;
  try {
    const Message reply = request(MessageType::kHello, encodeHello(hello), MessageType::kInfo, left > 0 ? left : 0.0);
    info = decodeInfo(reply.payload);
  } catch (const InstrumentError& e) {
    // No session without info: every failure of the exchange closes the connection.
    fail(e.kind(), where + ": " + e.what(), e.remoteCode());
  }
  if (info.protocol_version != kInstrumentProtocolVersion) {
    fail(InstrumentErrorKind::kProtocol, where + ": instrument speaks protocol version " +
                                             std::to_string(info.protocol_version) + ", this client " +
                                             std::to_string(kInstrumentProtocolVersion));
  }
  info_ = info;
  have_info_ = true;
}

void InstrumentClient::configure(const AcquisitionConfig& config) {
  config.validate();
  config.checkAgainst(info());
  const Message reply = request(MessageType::kConfigure, encodeConfigure(config), MessageType::kAck,
                                options_.io_timeout);
  try {
    ack_ = decodeAck(reply.payload);
  } catch (const InstrumentError& e) {
    fail(InstrumentErrorKind::kProtocol, e.what(), e.remoteCode());
  }
  config_ = config;
  configured_ = true;
}

FmcFrameMessage InstrumentClient::trigger() {
  const Message reply = request(MessageType::kTrigger, {}, MessageType::kFmcFrame, options_.io_timeout);
  FmcFrameMessage frame;
  try {
    frame = decodeFmcFrame(reply.payload);
  } catch (const InstrumentError& e) {
    fail(InstrumentErrorKind::kProtocol, e.what(), e.remoteCode());
  }
  if (configured_ && (frame.fmc.txCount() != config_.elements || frame.fmc.rxCount() != config_.elements ||
                      static_cast<std::uint32_t>(frame.fmc.sampleCount()) != config_.samples)) {
    fail(InstrumentErrorKind::kProtocol,
         "fmc_frame: " + std::to_string(frame.fmc.txCount()) + " x " + std::to_string(frame.fmc.rxCount()) + " x " +
             std::to_string(frame.fmc.sampleCount()) + " samples, configured " + std::to_string(config_.elements) +
             " x " + std::to_string(config_.elements) + " x " + std::to_string(config_.samples));
  }
  return frame;
}

InstrumentStatus InstrumentClient::status() {
  const Message reply = request(MessageType::kStatusRequest, {}, MessageType::kStatus, options_.io_timeout);
  try {
    return decodeStatus(reply.payload);
  } catch (const InstrumentError& e) {
    fail(InstrumentErrorKind::kProtocol, e.what(), e.remoteCode());
  }
}

std::optional<InstrumentError> InstrumentClient::checkSession() {
  if (fd_ < 0) return InstrumentError(InstrumentErrorKind::kClosed, "instrument: not connected");
  try {
    std::uint8_t chunk[4096];
    for (;;) {
      while (auto event = parser_.next()) {
        if (event->error != ProtocolErrorCode::kNone) {
          fail(InstrumentErrorKind::kProtocol,
               std::string("instrument stream while idle: ") + toString(event->error) + ": " + event->detail);
        }
        const Message& m = *event->message;
        if (m.header.type != MessageType::kError || m.header.request_id != 0) {
          fail(InstrumentErrorKind::kProtocol, std::string("instrument sent ") + toString(m.header.type) +
                                                   " (request " + std::to_string(m.header.request_id) +
                                                   ") while no request was open");
        }
        ErrorMessage e;
        try {
          e = decodeError(m.payload);
        } catch (const InstrumentError& bad) {
          fail(InstrumentErrorKind::kProtocol, bad.what(), bad.remoteCode());
        }
        const std::string what = std::string("instrument error ") + toString(e.code) + ": " + e.text;
        fail(endsSession(e.code) ? InstrumentErrorKind::kClosed : InstrumentErrorKind::kProtocol, what, e.code);
      }
      const ssize_t got = ::recv(fd_, chunk, sizeof chunk, MSG_DONTWAIT);
      if (got == 0) fail(InstrumentErrorKind::kClosed, "the instrument closed the connection");
      if (got < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) return std::nullopt;
        fail(InstrumentErrorKind::kClosed, std::string("recv: ") + std::strerror(errno));
      }
      parser_.feed(chunk, static_cast<std::size_t>(got));
    }
  } catch (const InstrumentError& e) {
    return e;
  }
}

Message InstrumentClient::request(MessageType type, const std::vector<std::uint8_t>& payload, MessageType expected,
                                  double timeout) {
  if (fd_ < 0) throw InstrumentError(InstrumentErrorKind::kClosed, std::string(toString(type)) + ": not connected");
  const std::uint32_t id = next_request_id_++;
  if (next_request_id_ == 0) next_request_id_ = 1;
  sendAll(encodeMessage(type, id, payload), timeout);
  Message reply = receive(id, timeout);
  if (reply.header.type == MessageType::kError) {
    ErrorMessage e;
    try {
      e = decodeError(reply.payload);
    } catch (const InstrumentError& bad) {
      fail(InstrumentErrorKind::kProtocol, bad.what(), bad.remoteCode());
    }
    const std::string what = std::string(toString(type)) + ": instrument error " + toString(e.code) + ": " + e.text;
    if (e.code == ProtocolErrorCode::kBusy) fail(InstrumentErrorKind::kRefused, what, e.code);  // it hangs up
    if (endsSession(e.code)) fail(InstrumentErrorKind::kClosed, what, e.code);  // idle timeout, takeover
    if (e.code == ProtocolErrorCode::kInvalidConfig) throw InstrumentError(InstrumentErrorKind::kConfig, what, e.code);
    throw InstrumentError(InstrumentErrorKind::kRemote, what, e.code);
  }
  if (reply.header.type != expected) {
    fail(InstrumentErrorKind::kProtocol, std::string(toString(type)) + ": expected " + toString(expected) + ", got " +
                                             toString(reply.header.type));
  }
  return reply;
}

Message InstrumentClient::receive(std::uint32_t request_id, double timeout) {
  const auto deadline = deadlineAfter(timeout);
  std::vector<std::uint8_t> chunk(1 << 18);
  for (;;) {
    while (auto event = parser_.next()) {
      if (event->error != ProtocolErrorCode::kNone) {
        fail(InstrumentErrorKind::kProtocol, std::string("instrument stream: ") + toString(event->error) + ": " +
                                                 event->detail);
      }
      const std::uint32_t id = event->message->header.request_id;
      if (id != request_id && !(id == 0 && event->message->header.type == MessageType::kError)) {
        fail(InstrumentErrorKind::kProtocol, "reply to request " + std::to_string(id) + " while waiting for " +
                                                 std::to_string(request_id));
      }
      return std::move(*event->message);
    }
    pollfd p{fd_, POLLIN, 0};
    const int n = ::poll(&p, 1, msLeft(deadline));
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(InstrumentErrorKind::kClosed, std::string("poll: ") + std::strerror(errno));
    }
    if (n == 0) {
      fail(InstrumentErrorKind::kTimeout, "no complete reply to request " + std::to_string(request_id) + " within " +
                                              std::to_string(timeout) + " s");
    }
    const ssize_t got = ::recv(fd_, chunk.data(), chunk.size(), 0);
    if (got == 0) fail(InstrumentErrorKind::kClosed, "the instrument closed the connection");
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
      fail(InstrumentErrorKind::kClosed, std::string("recv: ") + std::strerror(errno));
    }
    parser_.feed(chunk.data(), static_cast<std::size_t>(got));
  }
}

void InstrumentClient::sendAll(const std::vector<std::uint8_t>& bytes, double timeout) {
  const auto deadline = deadlineAfter(timeout);
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      fail(InstrumentErrorKind::kClosed, std::string("send: ") + std::strerror(errno));
    }
    pollfd p{fd_, POLLOUT, 0};
    const int r = ::poll(&p, 1, msLeft(deadline));
    if (r == 0) fail(InstrumentErrorKind::kTimeout, "send: the instrument takes no data");
    if (r < 0 && errno != EINTR) fail(InstrumentErrorKind::kClosed, std::string("poll: ") + std::strerror(errno));
  }
}

}  // namespace snake_ut
