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

std::pair<std::string, uint16_t> parseSocketcandAddress(const std::string& address) {
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw std::invalid_argument("'" + address + "' is not IPV4-ADDRESS:PORT");
  const std::string host = address.substr(0, colon);
  const std::string port = address.substr(colon + 1);
  const bool digits = !port.empty() && port.size() <= 5 &&
                      std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!digits || std::stol(port) > 65535)
    throw std::invalid_argument("'" + address + "': port '" + port + "' is not an integer in [0, 65535]");
  struct in_addr a;
  if (::inet_pton(AF_INET, host.c_str(), &a) != 1)
    throw std::invalid_argument("'" + address + "': '" + host + "' is not a dotted IPv4 address");
  return {host, static_cast<uint16_t>(std::stol(port))};
}

void SimBusOptions::validate() const {
  if (socket_path.empty()) throw std::invalid_argument("socket: the bus socket path is empty");
  if (!(bitrate > 0.0) || bitrate > 1e7)
    throw std::invalid_argument("bitrate: " + std::to_string(bitrate) + " is not in (0, 1e7] bit/s");
  if (!socketcand_address.empty()) {
    try {
      parseSocketcandAddress(socketcand_address);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("socketcand: ") + e.what());
    }
  }
  if (socketcand_channel.empty()) throw std::invalid_argument("socketcand-channel: empty");
  if (!(batch_window >= 0.0 && batch_window <= 0.01))
    throw std::invalid_argument("batch-window: " + std::to_string(batch_window) + " is not in [0, 0.01] s");
  if (!(late_threshold > 0.0 && late_threshold <= 1.0))
    throw std::invalid_argument("late-threshold: " + std::to_string(late_threshold) + " is not in (0, 1] s");
}

namespace {

constexpr size_t kTcpBufferLimit = 256 * 1024;

/** One connected endpoint: a sim socket or a socketcand TCP client. */
struct Endpoint {
  enum class Kind { kSim, kSocketcand } kind = Kind::kSim;
  enum class State { kHello, kOpened, kRaw } state = State::kHello;  // socketcand session state
  int fd = -1;
  bool recv_own = false;
  bool batched = false;  // kSimFlagBatched: frames in batch records, held up to the batch window
  bool closed = false;
  std::vector<snake_can::SimTimedFrame> outbox;  // batched: frames ended on the bus, not yet handed out
  Clock::time_point flush_due{};                 // batched: the oldest outbox frame's end + the batch window
  std::string rx;                                // socketcand: partial messages
  std::string tx;                                // socketcand: unsent bytes
};

struct Pending {
  Frame frame;
  uint64_t key;
  uint64_t seq;
  Clock::time_point arrival;
  const Endpoint* source;
  int bits;  // on the wire, actual stuffing and interframe space included
};

/**
 * The frame that takes the bus when it falls free at @p free: the winner of arbitration among the frames waiting by
 * then, or, if none was, the earliest arrival (which starts when it arrives). pending.end() when there is none.
 */
std::vector<Pending>::const_iterator winner(const std::vector<Pending>& pending, Clock::time_point free) {
  auto best = pending.end();
  for (auto it = pending.begin(); it != pending.end(); ++it) {
    if (it->arrival > free) continue;
    if (best == pending.end() || it->key < best->key || (it->key == best->key && it->seq < best->seq)) best = it;
  }
  if (best != pending.end()) return best;
  for (auto it = pending.begin(); it != pending.end(); ++it) {
    if (best == pending.end() || it->arrival < best->arrival || (it->arrival == best->arrival && it->key < best->key))
      best = it;
  }
  return best;
}

double realTimeNow() {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

double secondsBetween(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

int64_t nanoseconds(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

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
  mutable PriorityInheritanceMutex stats_mutex;  // shared with normal-priority readers of the figures
  SimBusStats stats;
  RealtimeWindow window;  // since the last takeRealtimeWindow()
  Clock::time_point started = Clock::now();
  Clock::time_point window_start = started;

  ~Impl() {
    for (auto& e : endpoints) closeEndpoint(e);
    if (unix_fd >= 0) ::close(unix_fd);
    if (tcp_fd >= 0) ::close(tcp_fd);
  }

  void count(uint64_t SimBusStats::*field, uint64_t n = 1) {
    std::lock_guard<PriorityInheritanceMutex> lock(stats_mutex);
    stats.*field += n;
  }

  void closeEndpoint(Endpoint& e) {
    if (!e.closed) {
      e.closed = true;
      ::close(e.fd);
    }
  }

  // ---- input ------------------------------------------------------------------------------------------

  /** Counts a copy handed out @p lateness_s after it was due. */
  void timeDelivery(double lateness_s) {
    std::lock_guard<PriorityInheritanceMutex> lock(stats_mutex);
    stats.realtime.add(lateness_s, options.late_threshold);
    window.add(lateness_s, options.late_threshold);
    if (lateness_s > options.late_threshold) ++stats.late_deliveries;
  }

  /** Queues a frame that may take part in arbitration from @p arrival on. */
  void enqueue(const Frame& f, const Endpoint* source, Clock::time_point arrival, Clock::time_point now) {
    if (snake_can::isErrorFrame(f)) {
      // Fault injection: relay at once as the controllers' own error report; bus-off stops all traffic.
      const auto info = snake_can::decodeErrorFrame(f);
      if (info.bus_off) {
        std::lock_guard<PriorityInheritanceMutex> lock(stats_mutex);
        stats.bus_off = true;
        stats.dropped_bus_off += pending.size() + (in_flight ? 1 : 0);
        pending.clear();
        in_flight = false;
      }
      if (info.restarted) {
        std::lock_guard<PriorityInheritanceMutex> lock(stats_mutex);
        stats.bus_off = false;
      }
      deliver(f, source, now, false, now);
      return;
    }
    if (f.can_dlc > CAN_MAX_DLEN) {
      count(&SimBusStats::rejected);
      return;
    }
    bool off;
    {
      std::lock_guard<PriorityInheritanceMutex> lock(stats_mutex);
      off = stats.bus_off;
    }
    if (off) {
      count(&SimBusStats::dropped_bus_off);
      return;
    }
    pending.push_back(Pending{f, snake_can::arbitrationKey(f), seq++, arrival, source,
                              snake_can::frameBitLength(f, snake_can::Stuffing::kActual)});
  }

  void readSim(Endpoint& e, Clock::time_point now) {
    for (int i = 0; i < 64; ++i) {  // bounded so one chatty endpoint cannot starve the others
      alignas(8) char rec[snake_can::simBatchRecordSize(snake_can::kSimMaxBatch)];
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
      count(&SimBusStats::records_received);
      snake_can::SimControl control;
      snake_can::SimBatchHeader batch;
      if (n == sizeof(Frame)) {
        Frame f;
        std::memcpy(&f, rec, sizeof f);
        enqueue(f, &e, now, now);
      } else if (n == sizeof control &&
                 (std::memcpy(&control, rec, sizeof control), control.magic == snake_can::kSimControlMagic)) {
        e.recv_own = (control.flags & snake_can::kSimFlagRecvOwn) != 0;
        const bool batched = (control.flags & snake_can::kSimFlagBatched) != 0;
        if (e.batched && !batched) flushEndpoint(e, now);
        e.batched = batched;
      } else if (static_cast<size_t>(n) >= sizeof batch &&
                 (std::memcpy(&batch, rec, sizeof batch), batch.magic == snake_can::kSimBatchMagic) &&
                 batch.count >= 1 && batch.count <= snake_can::kSimMaxBatch &&
                 static_cast<size_t>(n) == snake_can::simBatchRecordSize(batch.count)) {
        for (uint32_t k = 0; k < batch.count; ++k) {
          snake_can::SimTimedFrame t;
          std::memcpy(&t, rec + sizeof batch + k * sizeof t, sizeof t);
          const Clock::time_point arrival =
              t.time_ns == 0
                  ? now
                  : Clock::time_point(std::chrono::duration_cast<Clock::duration>(std::chrono::nanoseconds(t.time_ns)));
          enqueue(t.frame, &e, arrival, now);
        }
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
            enqueue(snake_can::socketcand::parseFrame(m, true), &e, now, now);
          } catch (const CanError& err) {
            count(&SimBusStats::rejected);
            std::string why = err.what();
            std::replace_if(
                why.begin(), why.end(), [](char c) { return c == '<' || c == '>'; }, ' ');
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

  /** Hands a batched endpoint its held frames in one record (several when more than kSimMaxBatch are held). */
  void flushEndpoint(Endpoint& e, Clock::time_point now) {
    using snake_can::kSimMaxBatch;
    using snake_can::SimBatchHeader;
    using snake_can::SimTimedFrame;
    const Clock::duration window = seconds(options.batch_window);
    size_t done = 0;
    while (done < e.outbox.size() && !e.closed) {
      const size_t n = std::min(kSimMaxBatch, e.outbox.size() - done);
      alignas(8) char rec[snake_can::simBatchRecordSize(kSimMaxBatch)];
      SimBatchHeader h;
      h.count = static_cast<uint32_t>(n);
      std::memcpy(rec, &h, sizeof h);
      std::memcpy(rec + sizeof h, e.outbox.data() + done, n * sizeof(SimTimedFrame));
      const size_t size = snake_can::simBatchRecordSize(n);
      const ssize_t sent = ::send(e.fd, rec, size, MSG_DONTWAIT | MSG_NOSIGNAL);
      if (sent == static_cast<ssize_t>(size)) {
        count(&SimBusStats::records_sent);
        for (size_t k = done; k < done + n; ++k) {
          if (snake_can::isErrorFrame(e.outbox[k].frame)) continue;  // relayed at once, not a transmission
          const Clock::time_point end{
              std::chrono::duration_cast<Clock::duration>(std::chrono::nanoseconds(e.outbox[k].time_ns))};
          count(&SimBusStats::deliveries);
          timeDelivery(secondsBetween(end + window, now));
        }
      } else if (sent < 0 && (errno == EAGAIN || errno == ENOBUFS)) {
        count(&SimBusStats::dropped_overflow, n);
      } else {
        closeEndpoint(e);
      }
      done += n;
    }
    e.outbox.clear();
  }

  /**
   * Hands @p f (ended on the bus at @p end) to every endpoint but its source: at once to a plain endpoint, into the
   * outbox of a batched one (sent at once for an error frame or a full outbox).
   */
  void deliver(const Frame& f, const Endpoint* source, Clock::time_point end, bool count_it, Clock::time_point now) {
    std::string text;
    for (auto& e : endpoints) {
      if (e.closed || (&e == source && !e.recv_own)) continue;
      if (e.kind == Endpoint::Kind::kSim && e.batched) {
        if (e.outbox.empty()) e.flush_due = end + seconds(options.batch_window);
        snake_can::SimTimedFrame t;
        std::memset(&t, 0, sizeof t);
        t.frame = f;
        t.time_ns = nanoseconds(end);
        e.outbox.push_back(t);
        if (!count_it || e.outbox.size() >= snake_can::kSimMaxBatch) flushEndpoint(e, now);
      } else if (e.kind == Endpoint::Kind::kSim) {
        const ssize_t n = ::send(e.fd, &f, sizeof f, MSG_DONTWAIT | MSG_NOSIGNAL);
        if (n == sizeof f) {
          count(&SimBusStats::records_sent);
          if (count_it) {
            count(&SimBusStats::deliveries);
            timeDelivery(secondsBetween(end, now));
          }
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
        if (count_it) {
          count(&SimBusStats::deliveries);
          timeDelivery(secondsBetween(end, now));
        }
      }
    }
  }

  /** Whether an endpoint that is not batched gets @p p (its end on the bus is a wake-up). */
  bool hasPlainReceiver(const Pending& p) const {
    for (const auto& e : endpoints) {
      if (e.closed || (&e == p.source && !e.recv_own)) continue;
      if (e.kind == Endpoint::Kind::kSim ? !e.batched : e.state == Endpoint::State::kRaw) return true;
    }
    return false;
  }

  /** Whether a batched endpoint with nothing held gets @p p (its end starts a hold). */
  bool startsHold(const Pending& p) const {
    for (const auto& e : endpoints)
      if (!e.closed && e.batched && e.outbox.empty() && (&e != p.source || e.recv_own)) return true;
    return false;
  }

  /**
   * When the loop must next wake for the bus, no later than @p limit: the end of the first frame, in flight or
   * queued behind it (the schedule as it stands, by the same arbitration), that a plain endpoint receives, or the
   * end of a batched endpoint's hold that such a frame starts, or when the bus falls idle (batched endpoints are
   * flushed then). A frame written meanwhile wakes the loop anyway, and the schedule is worked out again.
   */
  Clock::time_point nextDeliveryWake(Clock::time_point limit) const {
    const Clock::duration window = seconds(options.batch_window);
    Pending frame = current;
    Clock::time_point end = current_end, free = current_free;
    std::vector<Pending> queue;
    for (int k = 0; k < 64 && end < limit; ++k) {
      if (hasPlainReceiver(frame)) return end;
      if (startsHold(frame)) limit = std::min(limit, end + window);
      if (k == 0) queue = pending;
      if (queue.empty()) return std::min(limit, end);
      const auto next = winner(queue, free);
      frame = *next;
      queue.erase(next);
      const Clock::time_point start = std::max(free, frame.arrival);
      end = start + seconds((frame.bits - snake_can::kInterframeBits) / options.bitrate);
      free = start + seconds(frame.bits / options.bitrate);
    }
    return std::min(limit, end);
  }

  /** Flushes the batched endpoints whose hold is over, or all of them when the bus has nothing more to carry. */
  void flushDue(Clock::time_point now) {
    const bool idle = !in_flight && pending.empty();
    for (auto& e : endpoints)
      if (e.batched && !e.closed && !e.outbox.empty() && (idle || e.flush_due <= now)) flushEndpoint(e, now);
  }

  /**
   * Runs the bus up to @p now: finishes due transmissions, starts the next winners of arbitration.
   * @return when the next frame may start if none can yet (a frame that may compete only later), else max()
   */
  Clock::time_point schedule(Clock::time_point now) {
    for (;;) {
      if (in_flight) {
        if (current_end > now) return Clock::time_point::max();
        deliver(current.frame, current.source, current_end, true, now);
        in_flight = false;
        bus_free = current_free;
      }
      if (pending.empty()) return Clock::time_point::max();
      const auto best = winner(pending, bus_free);
      // Not there yet (a reply a device will have ready later): a frame written meanwhile may still win.
      if (best->arrival > bus_free && best->arrival > now) return best->arrival;
      current = *best;
      pending.erase(best);
      const Clock::time_point start = std::max(bus_free, current.arrival);
      const int bits = current.bits;
      current_end = start + seconds((bits - snake_can::kInterframeBits) / options.bitrate);
      current_free = start + seconds(bits / options.bitrate);
      in_flight = true;
      std::lock_guard<PriorityInheritanceMutex> lock(stats_mutex);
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
    Clock::time_point wake_at = Clock::time_point::max();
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
      if (wake_at != Clock::time_point::max()) {
        const auto left =
            std::max<int64_t>(0, std::chrono::duration_cast<std::chrono::nanoseconds>(wake_at - Clock::now()).count());
        ts.tv_sec = static_cast<time_t>(left / 1000000000);
        ts.tv_nsec = static_cast<long>(left % 1000000000);
        timeout = &ts;
      }
      const int r = ::ppoll(fds.data(), fds.size(), timeout, nullptr);
      if (r < 0 && errno != EINTR)
        throw CanError(CanStatus::kIoError, std::string("sim bus poll: ") + std::strerror(errno));
      Clock::time_point now = Clock::now();
      if (wake_at != Clock::time_point::max() && now >= wake_at) {
        std::lock_guard<PriorityInheritanceMutex> lock(stats_mutex);
        stats.realtime.wake_lateness.add(secondsBetween(wake_at, now));
        window.wake_lateness.add(secondsBetween(wake_at, now));
      }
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
        now = Clock::now();
      }
      wake_at = schedule(now);
      flushDue(now);
      reap();
      // Wake for a frame that may start later, the hold of a batched endpoint, and the next frame on the bus that a
      // plain endpoint must get at its end (frames only batched endpoints receive need no wake-up of their own).
      for (const auto& e : endpoints)
        if (e.batched && !e.closed && !e.outbox.empty()) wake_at = std::min(wake_at, e.flush_due);
      if (in_flight) wake_at = std::min(wake_at, nextDeliveryWake(wake_at));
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
    std::lock_guard<PriorityInheritanceMutex> lock(stats_mutex);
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
    const auto [host, port] = parseSocketcandAddress(options_.socketcand_address);
    struct sockaddr_in in;
    std::memset(&in, 0, sizeof in);
    in.sin_family = AF_INET;
    in.sin_port = htons(port);
    ::inet_pton(AF_INET, host.c_str(), &in.sin_addr);
    impl_->tcp_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(impl_->tcp_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(impl_->tcp_fd, reinterpret_cast<struct sockaddr*>(&in), sizeof in) < 0 ||
        ::listen(impl_->tcp_fd, 16) < 0)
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
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->stats_mutex);
  SimBusStats s = impl_->stats;
  s.realtime.seconds = secondsBetween(impl_->started, Clock::now());
  return s;
}

RealtimeWindow SimBusServer::takeRealtimeWindow() {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->stats_mutex);
  RealtimeWindow w = impl_->window;
  const Clock::time_point now = Clock::now();
  w.seconds = secondsBetween(impl_->window_start, now);
  impl_->window = RealtimeWindow();
  impl_->window_start = now;
  return w;
}

}  // namespace can
}  // namespace snake_sim
