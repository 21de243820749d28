#include <snake_sim/instrument/instrument_server.h>
#include <snake_ut/errors.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

namespace snake_sim {
namespace instrument {

using Clock = std::chrono::steady_clock;
using snake_ut::InstrumentError;
using snake_ut::Message;
using snake_ut::MessageType;
using snake_ut::ProtocolErrorCode;

namespace {

double secondsSince(Clock::time_point t0, Clock::time_point t) { return std::chrono::duration<double>(t - t0).count(); }

Clock::duration toDuration(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

struct InstrumentServer::Impl {
  ServerOptions options;
  FrameSource source;
  int listen_fd = -1;
  int wake_fd = -1;
  std::uint16_t port = 0;
  std::thread thread;
  std::atomic<bool> stopping{false}, drop{false}, stop_answering{false};
  std::atomic<int> corrupt{0};
  mutable std::mutex stats_mutex;
  ServerStats stats;
  Clock::time_point started = Clock::now();

  // Session state, touched by the server thread only (last_activity also read by stats(), under stats_mutex).
  int client_fd = -1;
  snake_ut::StreamParser parser{snake_ut::StreamDirection::kToInstrument};
  bool hello = false, configured = false, mid_message = false;
  Clock::time_point message_started, last_activity;
  // Connections that arrived while a session is open: each may take the session over with its hello.
  struct Pending {
    int fd;
    snake_ut::StreamParser parser{snake_ut::StreamDirection::kToInstrument};
    Clock::time_point until;  // it must say hello before this
  };
  std::vector<std::unique_ptr<Pending>> pending;
  snake_ut::AcquisitionConfig config;
  std::uint32_t frame_index = 0, session_frames = 0, session_errors = 0;
  struct Refused {
    int fd;
    Clock::time_point until;
  };
  std::vector<Refused> refused;

  void wake() {
    const std::uint64_t one = 1;
    if (wake_fd >= 0 && ::write(wake_fd, &one, sizeof one) < 0) {
      // The counter is saturated: the thread is woken anyway.
    }
  }

  template <typename F>
  void updateStats(F f) {
    std::lock_guard<std::mutex> lock(stats_mutex);
    f(stats);
  }

  void run() {
    while (!stopping) {
      std::vector<pollfd> fds = {{wake_fd, POLLIN, 0}, {listen_fd, POLLIN, 0}};
      if (client_fd >= 0) fds.push_back({client_fd, POLLIN, 0});
      const std::size_t first_pending = fds.size();
      for (const auto& p : pending) fds.push_back({p->fd, POLLIN, 0});
      const std::size_t first_refused = fds.size();
      for (const Refused& r : refused) fds.push_back({r.fd, POLLIN, 0});
      if (::poll(fds.data(), fds.size(), 50) < 0 && errno != EINTR) break;
      if (fds[0].revents & POLLIN) {
        std::uint64_t count;
        if (::read(wake_fd, &count, sizeof count) < 0) {
          // Nothing to drain.
        }
      }
      if (drop.exchange(false) && client_fd >= 0) closeClient("dropped by fault injection");
      const bool client_ready = client_fd >= 0 && fds.size() > 2 && fds[2].fd == client_fd &&
                                (fds[2].revents & (POLLIN | POLLHUP | POLLERR));
      if (client_ready) readClient();
      servicePending(fds, first_pending);
      serviceRefused(fds, first_refused);
      if (fds[1].revents & POLLIN) acceptOne();
      checkMessageTimeout();
      checkIdleTimeout();
    }
    if (client_fd >= 0) closeClient("server stopped");
    for (const auto& p : pending) ::close(p->fd);
    pending.clear();
    for (const Refused& r : refused) ::close(r.fd);
    refused.clear();
  }

  void noteActivity() {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(stats_mutex);
    last_activity = now;
  }

  double idleSeconds() const {
    std::lock_guard<std::mutex> lock(stats_mutex);
    return secondsSince(last_activity, Clock::now());
  }

  void acceptOne() {
    const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    if (client_fd >= 0) {
      // One client at a time: its hello decides (takeover of an idle session, or busy).
      auto p = std::make_unique<Pending>();
      p->fd = fd;
      p->until = Clock::now() + toDuration(options.message_timeout);
      pending.push_back(std::move(p));
      return;
    }
    openSession(fd, snake_ut::StreamParser(snake_ut::StreamDirection::kToInstrument));
  }

  void openSession(int fd, snake_ut::StreamParser&& bytes_so_far) {
    client_fd = fd;
    parser = std::move(bytes_so_far);
    hello = configured = mid_message = false;
    frame_index = session_frames = session_errors = 0;
    noteActivity();
    updateStats([](ServerStats& s) {
      ++s.sessions;
      s.client_connected = true;
      s.client_name.clear();
    });
  }

  /** @brief Says why, stops sending, and drains what the refused client sends until it hangs up (or lingers out). */
  void refuse(int fd, std::uint32_t request_id, const std::string& why) {
    std::string holder;
    updateStats([&](ServerStats& s) {
      holder = s.client_name;
      ++s.refused;
      ++s.errors_sent;
    });
    const double idle = idleSeconds();
    char detail[160];
    std::snprintf(detail, sizeof detail, " holds the instrument (idle %.1f s; a hello takes over after %.1f s idle)",
                  idle, options.takeover_idle);
    const std::string text = "busy: another client" + (holder.empty() ? std::string() : " (" + holder + ")") + detail +
                             (why.empty() ? "" : "; " + why);
    const auto bytes = snake_ut::encodeMessage(MessageType::kError, request_id,
                                               snake_ut::encodeError({ProtocolErrorCode::kBusy, text}));
    if (::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL) < 0) {
      // The refused client is gone already.
    }
    ::shutdown(fd, SHUT_WR);
    refused.push_back({fd, Clock::now() + toDuration(options.refused_linger)});
  }

  /** @brief Ends the open session by the lifetime rules: error @p code (request id 0) naming why, then close. */
  void endSession(ProtocolErrorCode code, const std::string& text) {
    updateStats([&](ServerStats& s) {
      ++s.errors_sent;
      ++(code == ProtocolErrorCode::kTakenOver ? s.taken_over : s.idle_closed);
    });
    sendAll(snake_ut::encodeMessage(MessageType::kError, 0, snake_ut::encodeError({code, text})));
    if (client_fd >= 0) closeClient(std::string(toString(code)) + ": " + text);
  }

  // A new connection's first message: a hello takes over an idle session (or a free instrument); anything else,
  // a hello while the holder is active, or nothing within the message timeout is refused as busy.
  void servicePending(const std::vector<pollfd>& fds, std::size_t first) {
    const auto now = Clock::now();
    std::vector<std::unique_ptr<Pending>> kept;
    for (std::size_t i = 0; i < pending.size(); ++i) {
      std::unique_ptr<Pending>& p = pending[i];
      std::optional<snake_ut::ParseEvent> event;
      bool gone = false;
      if (first + i < fds.size() && (fds[first + i].revents & (POLLIN | POLLHUP | POLLERR))) {
        std::uint8_t buf[4096];
        const ssize_t n = ::recv(p->fd, buf, sizeof buf, 0);
        if (n > 0) {
          p->parser.feed(buf, static_cast<std::size_t>(n));
          event = p->parser.next();
        } else {
          gone = n == 0 || (errno != EAGAIN && errno != EINTR);
        }
      }
      if (gone) {
        ::close(p->fd);
        continue;
      }
      // Only a hello this instrument would accept takes over: a peer of another version must not end a session.
      std::optional<snake_ut::HelloRequest> hello_request;
      if (event && event->message && event->message->header.type == MessageType::kHello) {
        try {
          hello_request = snake_ut::decodeHello(event->message->payload);
        } catch (const InstrumentError&) {
        }
        if (hello_request && hello_request->protocol_version != snake_ut::kInstrumentProtocolVersion)
          hello_request.reset();
      }
      if (hello_request && client_fd >= 0 && idleSeconds() > options.takeover_idle) {
        char text[160];
        std::snprintf(text, sizeof text, "taken over by %s after %.1f s idle", hello_request->client_name.c_str(),
                      idleSeconds());
        endSession(ProtocolErrorCode::kTakenOver, text);
      }
      if ((event || now >= p->until) && client_fd >= 0) {
        std::string why;
        if (!event) why = "no hello within " + std::to_string(options.message_timeout) + " s";
        else if (!hello_request)
          why = "the first request must be a valid version-" + std::to_string(snake_ut::kInstrumentProtocolVersion) +
                " hello";
        refuse(p->fd, event && event->message ? event->message->header.request_id : event ? event->request_id : 0, why);
        continue;
      }
      if (client_fd < 0) {  // free (the holder left, or was taken over): this one gets the session
        openSession(p->fd, std::move(p->parser));
        if (event && event->message) {
          updateStats([](ServerStats& s) { ++s.messages_received; });
          handle(*event->message);
        } else if (event) {
          sendError(event->request_id, event->error, event->detail);
        }
        processParsed();
        continue;
      }
      kept.push_back(std::move(p));
    }
    pending.swap(kept);
  }

  void serviceRefused(const std::vector<pollfd>& fds, std::size_t first) {
    const auto now = Clock::now();
    std::vector<Refused> kept;
    for (std::size_t i = 0; i < refused.size(); ++i) {
      bool done = now >= refused[i].until;
      if (!done && first + i < fds.size() && (fds[first + i].revents & (POLLIN | POLLHUP | POLLERR))) {
        std::uint8_t buf[4096];
        const ssize_t n = ::recv(refused[i].fd, buf, sizeof buf, 0);
        done = n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR);
      }
      if (done) {
        ::close(refused[i].fd);
      } else {
        kept.push_back(refused[i]);
      }
    }
    refused.swap(kept);
  }

  void closeClient(const std::string& why) {
    ::close(client_fd);
    client_fd = -1;
    parser.clear();
    updateStats([&](ServerStats& s) {
      s.client_connected = false;
      s.last_error = why;
    });
  }

  void checkMessageTimeout() {
    if (client_fd < 0 || !mid_message) return;
    if (secondsSince(message_started, Clock::now()) <= options.message_timeout) return;
    parser.clear();
    mid_message = false;
    sendError(0, ProtocolErrorCode::kTimeout, "message incomplete after " + std::to_string(options.message_timeout) +
                                                  " s: its bytes were dropped");
  }

  void checkIdleTimeout() {
    if (client_fd < 0 || mid_message) return;
    const double idle = idleSeconds();
    if (idle <= options.idle_timeout) return;
    char text[96];
    std::snprintf(text, sizeof text, "no request for %.1f s (idle timeout %.1f s): the session is closed", idle,
                  options.idle_timeout);
    endSession(ProtocolErrorCode::kIdleTimeout, text);
  }

  void readClient() {
    std::uint8_t buf[65536];
    const ssize_t n = ::recv(client_fd, buf, sizeof buf, 0);
    if (n == 0) {
      closeClient("client closed the connection");
      return;
    }
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        closeClient(std::string("recv: ") + std::strerror(errno));
      }
      return;
    }
    noteActivity();
    if (stop_answering) return;  // fault: the bytes vanish
    parser.feed(buf, static_cast<std::size_t>(n));
    const bool consumed = processParsed();
    // A message still incomplete is timed from the read that started it (after the last one completed).
    if (!parser.midMessage()) {
      mid_message = false;
    } else if (!mid_message || consumed) {
      mid_message = true;
      message_started = Clock::now();
    }
  }

  /** @brief Handles every complete message in the parser; whether there was one. */
  bool processParsed() {
    bool consumed = false;
    while (client_fd >= 0) {
      auto event = parser.next();
      if (!event) break;
      consumed = true;
      if (event->error != ProtocolErrorCode::kNone) {
        sendError(event->request_id, event->error, event->detail);
      } else {
        updateStats([](ServerStats& s) { ++s.messages_received; });
        handle(*event->message);
      }
    }
    return consumed;
  }

  void handle(const Message& m) {
    const std::uint32_t id = m.header.request_id;
    try {
      if (!hello && m.header.type != MessageType::kHello) {
        sendError(id, ProtocolErrorCode::kHelloRequired, std::string(toString(m.header.type)) + " before hello");
        return;
      }
      switch (m.header.type) {
        case MessageType::kHello: onHello(m); break;
        case MessageType::kConfigure: onConfigure(m); break;
        case MessageType::kTrigger: onTrigger(m); break;
        case MessageType::kStatusRequest: onStatus(m); break;
        default: sendError(id, ProtocolErrorCode::kUnknownType, "not a request"); break;
      }
    } catch (const InstrumentError& e) {  // a payload that does not decode
      sendError(id, ProtocolErrorCode::kMalformed, e.what());
    }
  }

  void onHello(const Message& m) {
    const snake_ut::HelloRequest h = snake_ut::decodeHello(m.payload);
    if (h.protocol_version != snake_ut::kInstrumentProtocolVersion) {
      sendError(m.header.request_id, ProtocolErrorCode::kUnsupportedVersion,
                "client speaks version " + std::to_string(h.protocol_version) + ", the instrument " +
                    std::to_string(snake_ut::kInstrumentProtocolVersion));
      return;
    }
    hello = true;
    updateStats([&](ServerStats& s) { s.client_name = h.client_name; });
    send(MessageType::kInfo, m.header.request_id, snake_ut::encodeInfo(options.info));
  }

  void onConfigure(const Message& m) {
    const snake_ut::AcquisitionConfig c = snake_ut::decodeConfigure(m.payload);
    try {
      c.validate();
      c.checkAgainst(options.info);
    } catch (const std::exception& e) {  // OptionsError or InstrumentError(kConfig), both naming the field
      sendError(m.header.request_id, ProtocolErrorCode::kInvalidConfig, e.what());
      return;
    }
    config = c;
    configured = true;
    frame_index = 0;
    const snake_ut::ConfigureAck ack{frameTime(c), static_cast<std::uint32_t>(c.frameMessageBytes())};
    send(MessageType::kAck, m.header.request_id, snake_ut::encodeAck(ack));
  }

  double frameTime(const snake_ut::AcquisitionConfig& c) const {
    return c.acquisitionTime() + 8.0 * static_cast<double>(c.frameMessageBytes()) / options.link_rate;
  }

  void onTrigger(const Message& m) {
    snake_ut::expectEmptyPayload(m.payload, m.header.type);
    const std::uint32_t id = m.header.request_id;
    if (!configured) {
      sendError(id, ProtocolErrorCode::kNotConfigured, "trigger before a successful configure");
      return;
    }
    const auto triggered = Clock::now();
    snake_ut::FmcFrameMessage frame;
    frame.frame_index = frame_index;
    frame.instrument_time = secondsSince(started, triggered) + config.acquisitionTime();
    std::vector<std::uint8_t> bytes;
    try {
      frame.fmc = source(config, frame_index);
      const snake_ut::FmcData& f = frame.fmc;
      if (f.txCount() != config.elements || f.rxCount() != config.elements ||
          f.sampleCount() != static_cast<int>(config.samples) || f.format() != snake_ut::SampleFormat::kInt16) {
        throw std::runtime_error("frame source returned " + std::to_string(f.txCount()) + " x " +
                                 std::to_string(f.rxCount()) + " x " + std::to_string(f.sampleCount()) +
                                 (f.format() == snake_ut::SampleFormat::kInt16 ? " int16" : " float") +
                                 ", configured " + std::to_string(config.elements) + " x " +
                                 std::to_string(config.elements) + " x " + std::to_string(config.samples) + " int16");
      }
      bytes = snake_ut::encodeMessage(MessageType::kFmcFrame, id, snake_ut::encodeFmcFrame(frame));
    } catch (const std::exception& e) {
      sendError(id, ProtocolErrorCode::kInternal, std::string("frame synthesis failed: ") + e.what());
      return;
    }
    if (corrupt.load() > 0) {
      --corrupt;
      bytes[snake_ut::kInstrumentHeaderSize + snake_ut::kFmcFrameFixedSize / 2] ^= 0xFF;  // after the CRC was taken
    }
    const double frame_time = frameTime(config);
    if (options.emulate_timing) {
      const auto due = triggered + toDuration(frame_time);
      while (!stopping && !drop && Clock::now() < due) {
        std::this_thread::sleep_for(std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(10)));
      }
      if (stopping || drop) return;
    }
    if (!sendAll(bytes)) return;
    ++frame_index;
    ++session_frames;
    updateStats([&](ServerStats& s) {
      ++s.frames_sent;
      s.last_frame_time = frame_time;
    });
  }

  void onStatus(const Message& m) {
    snake_ut::expectEmptyPayload(m.payload, m.header.type);
    snake_ut::InstrumentStatus s;
    s.frames_sent = session_frames;
    s.errors = session_errors;
    s.temperature = options.temperature;
    s.configured = configured;
    s.state = configured ? "configured" : "idle";
    send(MessageType::kStatus, m.header.request_id, snake_ut::encodeStatus(s));
  }

  void sendError(std::uint32_t id, ProtocolErrorCode code, const std::string& text) {
    ++session_errors;
    updateStats([&](ServerStats& s) {
      ++s.errors_sent;
      s.last_error = std::string(toString(code)) + ": " + text;
    });
    send(MessageType::kError, id, snake_ut::encodeError({code, text}));
  }

  void send(MessageType type, std::uint32_t id, const std::vector<std::uint8_t>& payload) {
    sendAll(snake_ut::encodeMessage(type, id, payload));
  }

  /** @brief Sends everything or drops the session (client gone, or taking nothing for send_timeout). */
  bool sendAll(const std::vector<std::uint8_t>& bytes) {
    const auto deadline = Clock::now() + toDuration(options.send_timeout);
    std::size_t sent = 0;
    while (client_fd >= 0 && sent < bytes.size()) {
      const ssize_t n = ::send(client_fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n > 0) {
        sent += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        closeClient(std::string("send: ") + std::strerror(errno));
        return false;
      }
      if (stopping || drop || Clock::now() >= deadline) {
        closeClient(stopping || drop ? "dropped while sending" : "client takes no data: dropped");
        return false;
      }
      pollfd p{client_fd, POLLOUT, 0};
      ::poll(&p, 1, 10);
    }
    if (client_fd >= 0) noteActivity();  // idle is counted from the last reply
    return client_fd >= 0;
  }
};

InstrumentServer::InstrumentServer(const ServerOptions& options, FrameSource source) : impl_(new Impl) {
  options.validate();
  if (!source) throw std::invalid_argument("InstrumentServer: no frame source");
  impl_->options = options;
  impl_->source = std::move(source);
}

InstrumentServer::~InstrumentServer() { stop(); }

void InstrumentServer::start() {
  Impl& s = *impl_;
  if (s.thread.joinable()) return;
  const std::string where = s.options.bind_address + ":" + std::to_string(s.options.port);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(s.options.port));
  if (::inet_pton(AF_INET, s.options.bind_address.c_str(), &addr.sin_addr) != 1) {
    throw std::runtime_error("sim_instrument: " + s.options.bind_address + " is not a numeric IPv4 address");
  }
  s.listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (s.listen_fd < 0) throw std::runtime_error("sim_instrument: socket: " + std::string(std::strerror(errno)));
  const int one = 1;
  ::setsockopt(s.listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(s.listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(s.listen_fd, 8) != 0) {
    const std::string err = std::strerror(errno);
    ::close(s.listen_fd);
    s.listen_fd = -1;
    throw std::runtime_error("sim_instrument: cannot listen on " + where + ": " + err);
  }
  socklen_t len = sizeof addr;
  ::getsockname(s.listen_fd, reinterpret_cast<sockaddr*>(&addr), &len);
  s.port = ntohs(addr.sin_port);
  s.wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  s.stopping = false;
  s.started = Clock::now();
  s.thread = std::thread([&s] { s.run(); });
}

void InstrumentServer::stop() {
  Impl& s = *impl_;
  if (!s.thread.joinable()) return;
  s.stopping = true;
  s.wake();
  s.thread.join();
  ::close(s.listen_fd);
  ::close(s.wake_fd);
  s.listen_fd = s.wake_fd = -1;
}

std::uint16_t InstrumentServer::port() const { return impl_->port; }

void InstrumentServer::dropConnection() {
  impl_->drop = true;
  impl_->wake();
}

void InstrumentServer::setStopAnswering(bool enable) { impl_->stop_answering = enable; }

void InstrumentServer::corruptNextFrames(int count) { impl_->corrupt += count; }

ServerStats InstrumentServer::stats() const {
  std::lock_guard<std::mutex> lock(impl_->stats_mutex);
  ServerStats s = impl_->stats;
  s.client_idle = s.client_connected ? secondsSince(impl_->last_activity, Clock::now()) : 0.0;
  return s;
}

}  // namespace instrument
}  // namespace snake_sim
