#include <snake_sim/can/sim_bus_server.h>

#include <snake_can/bit_timing.h>
#include <snake_can/can_error.h>
#include <snake_can/frame_socket_bus.h>
#include <snake_can/sim_protocol.h>
#include <snake_can/socketcand.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <list>
#include <stdexcept>
#include <vector>

namespace snake_sim {
namespace can {

using snake_can::CanError;
using snake_can::CanStatus;
using snake_can::Frame;
using Clock = std::chrono::steady_clock;

void SimBusOptions::validate() const {
  if (socket_path.empty()) throw std::invalid_argument("socket: the bus socket path is empty");
  if (!(bitrate > 0.0) || bitrate > 1e7) throw std::invalid_argument("bitrate: must be in (0, 1e7] bit/s");
  if (!socketcand_address.empty()) {
    const size_t colon = socketcand_address.rfind(':');
    if (colon == std::string::npos || colon == 0) throw std::invalid_argument("socketcand: expected HOST:PORT");
  }
  if (socketcand_channel.empty()) throw std::invalid_argument("socketcand-channel: empty");
}

namespace {

constexpr size_t kTcpBufferLimit = 256 * 1024;

/** One connected endpoint: a sim socket or a socketcand TCP client. */
struct Endpoint {
  enum class Kind { kSim, kSocketcand } kind = Kind::kSim;
  enum class State { kHello, kOpened, kRaw } state = State::kHello;  // socketcand session state
  int fd = -1;
  bool recv_own = false;
  bool closed = false;
  std::string rx;  // socketcand: partial messages
  std::string tx;  // socketcand: unsent bytes
};

struct Pending {
  Frame frame;
  uint64_t key;
  uint64_t seq;
  Clock::time_point arrival;
  const Endpoint* source;
};

double realTimeNow() {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

Clock::duration seconds(double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); }

}  // namespace

struct SimBusServer::Impl {
  SimBusOptions options;
  int unix_fd = -1;
  int tcp_fd = -1;
  LoopRunner* runner = nullptr;
  std::list<Endpoint> endpoints;
  std::vector<Pending> pending;
  bool in_flight = false;
  Pending current{};
  Clock::time_point current_end{};   // end of the in-flight frame's EOF: its delivery time
  Clock::time_point current_free{};  // ... plus the interframe space
  Clock::time_point bus_free{};
  uint64_t seq = 0;
  mutable std::mutex stats_mutex;
  SimBusStats stats;

  ~Impl() {
    for (auto& e : endpoints) closeEndpoint(e);
    if (unix_fd >= 0) ::close(unix_fd);
    if (tcp_fd >= 0) ::close(tcp_fd);
  }

  void count(uint64_t SimBusStats::*field, uint64_t n = 1) {
    std::lock_guard<std::mutex> lock(stats_mutex);
    stats.*field += n;
  }

  void closeEndpoint(Endpoint& e) {
    if (!e.closed) {
      e.closed = true;
      ::close(e.fd);
    }
  }

  // ---- input ------------------------------------------------------------------------------------------

  void enqueue(const Frame& f, const Endpoint* source, Clock::time_point now) {
    if (snake_can::isErrorFrame(f)) {
      // Fault injection: relay at once as the controllers' own error report; bus-off stops all traffic.
      const auto info = snake_can::decodeErrorFrame(f);
      if (info.bus_off) {
        std::lock_guard<std::mutex> lock(stats_mutex);
        stats.bus_off = true;
        stats.dropped_bus_off += pending.size() + (in_flight ? 1 : 0);
        pending.clear();
        in_flight = false;
      }
      if (info.restarted) {
        std::lock_guard<std::mutex> lock(stats_mutex);
        stats.bus_off = false;
      }
      deliver(f, source, false);
      return;
    }
    if (f.can_dlc > CAN_MAX_DLEN) {
      count(&SimBusStats::rejected);
      return;
    }
    bool off;
    {
      std::lock_guard<std::mutex> lock(stats_mutex);
      off = stats.bus_off;
    }
    if (off) {
      count(&SimBusStats::dropped_bus_off);
      return;
    }
    pending.push_back(Pending{f, snake_can::arbitrationKey(f), seq++, now, source});
  }

  void readSim(Endpoint& e, Clock::time_point now) {
    for (int i = 0; i < 64; ++i) {  // bounded so one chatty endpoint cannot starve the others
      alignas(8) char rec[64];
      const ssize_t n = ::recv(e.fd, rec, sizeof rec, MSG_DONTWAIT);
      if (n < 0) {
        if (errno == EAGAIN || errno == EINTR) return;
        closeEndpoint(e);
        return;
      }
      if (n == 0) {
        closeEndpoint(e);
        return;
      }
      snake_can::SimControl control;
      if (n == sizeof(Frame)) {
        Frame f;
        std::memcpy(&f, rec, sizeof f);
        enqueue(f, &e, now);
      } else if (n == sizeof control && (std::memcpy(&control, rec, sizeof control), control.magic == snake_can::kSimControlMagic)) {
        e.recv_own = (control.flags & snake_can::kSimFlagRecvOwn) != 0;
      } else {
        count(&SimBusStats::rejected);
        closeEndpoint(e);
        return;
      }
    }
  }

  void reply(Endpoint& e, const std::string& text) {
    e.tx += text;
    flush(e);
  }

  void handleSocketcand(Endpoint& e, const snake_can::socketcand::Message& m, Clock::time_point now) {
    if (m.command == "echo") return reply(e, "< echo >");
    switch (e.state) {
      case Endpoint::State::kHello:
        if (m.command == "open" && m.args.size() == 1) {
          if (m.args[0] != options.socketcand_channel) return reply(e, "< error could not open bus >");
          e.state = Endpoint::State::kOpened;
          return reply(e, "< ok >");
        }
        break;
      case Endpoint::State::kOpened:
        if (m.command == "rawmode") {
          e.state = Endpoint::State::kRaw;
          return reply(e, "< ok >");
        }
        break;
      case Endpoint::State::kRaw:
        if (m.command == "send") {
          try {
            enqueue(snake_can::socketcand::parseFrame(m, true), &e, now);
          } catch (const CanError& err) {
            count(&SimBusStats::rejected);
            std::string why = err.what();
            std::replace_if(why.begin(), why.end(), [](char c) { return c == '<' || c == '>'; }, ' ');
            reply(e, "< error " + why + " >");
          }
          return;
        }
        break;
    }
    count(&SimBusStats::rejected);
    reply(e, "< error unknown command >");
  }

  void readTcp(Endpoint& e, Clock::time_point now) {
    char buf[4096];
    const ssize_t n = ::recv(e.fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
      closeEndpoint(e);
      return;
    }
    if (n < 0) return;
    e.rx.append(buf, static_cast<size_t>(n));
    try {
      while (auto m = snake_can::socketcand::takeMessage(e.rx)) {
        handleSocketcand(e, *m, now);
        if (e.closed) return;
      }
    } catch (const CanError&) {
      count(&SimBusStats::rejected);
      closeEndpoint(e);  // garbage on the stream: socketcand drops such a client too
    }
  }

  void flush(Endpoint& e) {
    while (!e.tx.empty() && !e.closed) {
      const ssize_t n = ::send(e.fd, e.tx.data(), e.tx.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      if (n > 0) {
        e.tx.erase(0, static_cast<size_t>(n));
      } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
        return;
      } else {
        closeEndpoint(e);
      }
    }
  }

  void accept(int listen_fd, Endpoint::Kind kind) {
    for (;;) {
      const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;
      Endpoint e;
      e.kind = kind;
      e.fd = fd;
      endpoints.push_back(std::move(e));
      if (kind == Endpoint::Kind::kSocketcand) {
        const int one = 1;
        ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        reply(endpoints.back(), "< hi >");
      }
    }
  }

  // ---- output -----------------------------------------------------------------------------------------

  void deliver(const Frame& f, const Endpoint* source, bool count_it) {
    std::string text;
    for (auto& e : endpoints) {
      if (e.closed || (&e == source && !e.recv_own)) continue;
      if (e.kind == Endpoint::Kind::kSim) {
        const ssize_t n = ::send(e.fd, &f, sizeof f, MSG_DONTWAIT | MSG_NOSIGNAL);
        if (n == sizeof f) {
          if (count_it) count(&SimBusStats::deliveries);
        } else if (n < 0 && (errno == EAGAIN || errno == ENOBUFS)) {
          count(&SimBusStats::dropped_overflow);
        } else {
          closeEndpoint(e);
        }
      } else if (e.state == Endpoint::State::kRaw) {
        if (e.tx.size() > kTcpBufferLimit) {
          count(&SimBusStats::dropped_overflow);
          continue;
        }
        if (text.empty()) text = snake_can::socketcand::formatFrame(f, realTimeNow());
        e.tx += text;
        flush(e);
        if (count_it) count(&SimBusStats::deliveries);
      }
    }
  }

  /** Runs the bus up to @p now: finishes due transmissions, starts the next winners of arbitration. */
  void schedule(Clock::time_point now) {
    for (;;) {
      if (in_flight) {
        if (current_end > now) return;
        deliver(current.frame, current.source, true);
        in_flight = false;
        bus_free = current_free;
      }
      if (pending.empty()) return;
      // Arbitration among the frames already waiting when the bus became free; if none was, the bus was
      // idle and the earliest arrival takes it.
      auto best = pending.end();
      for (auto it = pending.begin(); it != pending.end(); ++it) {
        if (it->arrival > bus_free) continue;
        if (best == pending.end() || it->key < best->key || (it->key == best->key && it->seq < best->seq)) best = it;
      }
      if (best == pending.end()) {
        for (auto it = pending.begin(); it != pending.end(); ++it) {
          if (best == pending.end() || it->arrival < best->arrival ||
              (it->arrival == best->arrival && it->key < best->key))
            best = it;
        }
      }
      current = *best;
      pending.erase(best);
      const Clock::time_point start = std::max(bus_free, current.arrival);
      const int bits = snake_can::frameBitLength(current.frame, snake_can::Stuffing::kActual);
      current_end = start + seconds((bits - snake_can::kInterframeBits) / options.bitrate);
      current_free = start + seconds(bits / options.bitrate);
      in_flight = true;
      std::lock_guard<std::mutex> lock(stats_mutex);
      stats.frames += 1;
      stats.bits += static_cast<uint64_t>(bits);
      stats.busy_s += bits / options.bitrate;
    }
  }

  void loop() {
    // Frames last ~100 us: the default 50 us timer slack of a normal thread would distort them.
    ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
    std::vector<struct pollfd> fds;
    std::vector<Endpoint*> owners;
    while (runner->running()) {
      fds.clear();
      owners.clear();
      fds.push_back({runner->wakeFd(), POLLIN, 0});
      fds.push_back({unix_fd, POLLIN, 0});
      if (tcp_fd >= 0) fds.push_back({tcp_fd, POLLIN, 0});
      const size_t first_endpoint = fds.size();
      for (auto& e : endpoints) {
        short ev = POLLIN;
        if (!e.tx.empty()) ev |= POLLOUT;
        fds.push_back({e.fd, ev, 0});
        owners.push_back(&e);
      }
      struct timespec ts;
      struct timespec* timeout = nullptr;
      if (in_flight) {
        const auto left = std::max<int64_t>(
            0, std::chrono::duration_cast<std::chrono::nanoseconds>(current_end - Clock::now()).count());
        ts.tv_sec = static_cast<time_t>(left / 1000000000);
        ts.tv_nsec = static_cast<long>(left % 1000000000);
        timeout = &ts;
      }
      const int r = ::ppoll(fds.data(), fds.size(), timeout, nullptr);
      if (r < 0 && errno != EINTR) throw CanError(CanStatus::kIoError, std::string("sim bus poll: ") + std::strerror(errno));
      const Clock::time_point now = Clock::now();
      if (r > 0) {
        if (fds[0].revents & POLLIN) runner->drain();
        if (fds[1].revents & POLLIN) accept(unix_fd, Endpoint::Kind::kSim);
        if (tcp_fd >= 0 && (fds[2].revents & POLLIN)) accept(tcp_fd, Endpoint::Kind::kSocketcand);
        for (size_t i = 0; i < owners.size(); ++i) {
          Endpoint& e = *owners[i];
          const short rev = fds[first_endpoint + i].revents;
          if (e.closed) continue;
          if (rev & POLLOUT) flush(e);
          if (rev & (POLLIN | POLLHUP | POLLERR)) {
            if (e.kind == Endpoint::Kind::kSim) readSim(e, now);
            else readTcp(e, now);
          }
        }
      }
      schedule(now);
      reap();
    }
  }

  void reap() {
    for (auto it = endpoints.begin(); it != endpoints.end();) {
      if (!it->closed) {
        ++it;
        continue;
      }
      const Endpoint* gone = &*it;
      for (auto& p : pending)
        if (p.source == gone) p.source = nullptr;
      if (in_flight && current.source == gone) current.source = nullptr;
      it = endpoints.erase(it);
    }
    std::lock_guard<std::mutex> lock(stats_mutex);
    stats.endpoints = endpoints.size();
  }
};

SimBusServer::SimBusServer(SimBusOptions options) : options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  options_.validate();
  impl_->options = options_;
  struct sockaddr_un addr;
  const socklen_t len = snake_can::makeUnixAddress(options_.socket_path, addr);
  impl_->unix_fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (impl_->unix_fd < 0) snake_can::throwSystemError(CanStatus::kIoError, "socket(AF_UNIX)", errno);
  if (options_.socket_path[0] != '@') ::unlink(options_.socket_path.c_str());
  if (::bind(impl_->unix_fd, reinterpret_cast<struct sockaddr*>(&addr), len) < 0 || ::listen(impl_->unix_fd, 64) < 0)
    snake_can::throwSystemError(CanStatus::kIoError, "cannot serve the sim bus at '" + options_.socket_path + "'",
                                errno);
  if (!options_.socketcand_address.empty()) {
    const size_t colon = options_.socketcand_address.rfind(':');
    const std::string host = options_.socketcand_address.substr(0, colon);
    const int port = std::stoi(options_.socketcand_address.substr(colon + 1));
    struct sockaddr_in in;
    std::memset(&in, 0, sizeof in);
    in.sin_family = AF_INET;
    in.sin_port = htons(static_cast<uint16_t>(port));
    if (port < 0 || port > 65535 || ::inet_pton(AF_INET, host.c_str(), &in.sin_addr) != 1)
      throw std::invalid_argument("socketcand: '" + options_.socketcand_address + "' is not IPv4-ADDRESS:PORT");
    impl_->tcp_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(impl_->tcp_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(impl_->tcp_fd, reinterpret_cast<struct sockaddr*>(&in), sizeof in) < 0 || ::listen(impl_->tcp_fd, 16) < 0)
      snake_can::throwSystemError(CanStatus::kIoError, "cannot serve socketcand at " + options_.socketcand_address,
                                  errno);
    socklen_t in_len = sizeof in;
    ::getsockname(impl_->tcp_fd, reinterpret_cast<struct sockaddr*>(&in), &in_len);
    socketcand_port_ = ntohs(in.sin_port);
  }
  impl_->runner = &runner_;
}

SimBusServer::~SimBusServer() {
  stop();
  if (options_.socket_path[0] != '@') ::unlink(options_.socket_path.c_str());
}

void SimBusServer::run() {
  runner_.run([this] { impl_->loop(); });
}

void SimBusServer::start() {
  runner_.start([this] { impl_->loop(); });
}

void SimBusServer::stop() { runner_.stop(); }

SimBusStats SimBusServer::stats() const {
  std::lock_guard<std::mutex> lock(impl_->stats_mutex);
  return impl_->stats;
}

}  // namespace can
}  // namespace snake_sim
