// A fake phased-array instrument for snake_ut's tests (ROS-free): a TCP server on a loopback port speaking
// snake_ut's instrument protocol (instrument_protocol.h), one client at a time, that synthesises FMC frames of a
// side-drilled hole with the forward model of ut_imaging_test_tfm.yaml. It can drop the connection, end an idle
// session (idle_timeout) or hand the session to someone else (taken_over), as the lifetime rules say.
#pragma once

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "snake_ut/forward_model.h"
#include "snake_ut/instrument_protocol.h"
#include "snake_ut/tfm.h"

namespace snake_ut {
namespace test {

/** @brief A TCP socket listening on a free loopback port (never a fixed one: parallel runs cannot collide).
 *  @param port receives the port @throws std::runtime_error */
inline int listenOnLoopback(int* port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 || ::listen(fd, 4) != 0) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot listen on a loopback port");
  }
  socklen_t len = sizeof(a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  *port = ntohs(a.sin_port);
  return fd;
}

/** @brief SDH centre of the fake's frames (1 mm diameter: its echo comes from z = 17.5 mm). */
constexpr Point2 kFakeHole{0.002, 0.018};

class FakeInstrument {
 public:
  /**
   * @param test_dir folder of ut_imaging_test_tfm.yaml and ut_imaging_test_probe.yaml
   * @param idle_timeout s after which an idle session is ended with error idle_timeout (0: never)
   */
  explicit FakeInstrument(const std::string& test_dir, double idle_timeout = 0.0) : idle_timeout_(idle_timeout) {
    config_ = loadTfmConfigFiles(test_dir + "/ut_imaging_test_tfm.yaml", test_dir + "/ut_imaging_test_probe.yaml");
    forward_ = loadForwardModelFile(test_dir + "/ut_imaging_test_tfm.yaml");
    listen_fd_ = listenOnLoopback(&port_);
    thread_ = std::thread([this] { run(); });
  }
  ~FakeInstrument() {
    running_ = false;
    thread_.join();
    ::close(listen_fd_);
  }
  FakeInstrument(const FakeInstrument&) = delete;
  FakeInstrument& operator=(const FakeInstrument&) = delete;

  /** @brief Closes the current session without a word, as a crashing or rebooting instrument would. */
  void drop() { drop_ = true; }
  /** @brief Ends the current session with error taken_over, as when another client's hello takes it over. */
  void takeOver() { take_over_ = true; }
  /** @brief Sessions accepted so far. */
  int sessions() const { return sessions_; }
  /** @brief Sessions ended with idle_timeout or taken_over. */
  int ended() const { return ended_; }
  /** @brief Whether a session is open now. */
  bool holding() const { return holding_; }
  /** @brief Frames sent so far. */
  int frames() const { return frames_; }
  int port() const { return port_; }

 private:
  using Clock = std::chrono::steady_clock;

  void run() {
    while (running_) {
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const int fd = ::accept(listen_fd_, nullptr, nullptr);
      if (fd < 0) continue;
      ++sessions_;
      holding_ = true;
      serve(fd);
      ::close(fd);
      holding_ = false;
    }
  }

  void reply(int fd, MessageType type, std::uint32_t id, const std::vector<std::uint8_t>& payload) {
    const std::vector<std::uint8_t> bytes = encodeMessage(type, id, payload);
    for (std::size_t sent = 0; sent < bytes.size();) {
      const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return;
      sent += static_cast<std::size_t>(n);
    }
  }

  void end(int fd, ProtocolErrorCode code, const std::string& text) {
    reply(fd, MessageType::kError, 0, encodeError({code, text}));
    ++ended_;
  }

  void serve(int fd) {
    StreamParser parser(StreamDirection::kToInstrument);
    std::vector<std::uint8_t> buf(65536);
    std::uint32_t frame_index = 0;
    std::unique_ptr<FmcSimulator> sim;
    drop_ = take_over_ = false;
    Clock::time_point last = Clock::now();
    while (running_ && !drop_) {
      if (take_over_) return end(fd, ProtocolErrorCode::kTakenOver, "taken over by another client");
      if (idle_timeout_ > 0 && std::chrono::duration<double>(Clock::now() - last).count() > idle_timeout_)
        return end(fd, ProtocolErrorCode::kIdleTimeout, "no request for " + std::to_string(idle_timeout_) + " s");
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 10) <= 0) continue;
      const ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
      if (n <= 0) return;
      parser.feed(buf.data(), static_cast<std::size_t>(n));
      while (auto event = parser.next()) {
        if (!event->message) return;
        const Message& m = *event->message;
        const std::uint32_t id = m.header.request_id;
        if (m.header.type == MessageType::kHello) {
          InstrumentInfo info;
          info.model = "test instrument";
          info.serial = "T-0001";
          info.firmware = "1.0";
          info.protocol_version = kInstrumentProtocolVersion;
          info.max_elements = 128;
          info.max_samples = 16384;
          info.max_sampling_rate = 100e6;
          info.max_prf = 100e3;
          reply(fd, MessageType::kInfo, id, encodeInfo(info));
        } else if (m.header.type == MessageType::kConfigure) {
          const AcquisitionConfig c = decodeConfigure(m.payload);
          ForwardModelOptions fm = forward_;
          fm.samples = static_cast<int>(c.samples);
          fm.sampling_rate = c.sampling_rate;
          fm.start_time = c.start_time;
          fm.gain_db = c.gain_db;
          fm.bits = c.bits;
          AcousticSetup setup = config_.setup;
          setup.probe.elements = c.elements;
          sim = std::make_unique<FmcSimulator>(setup, fm);
          ConfigureAck ack;
          ack.frame_time = c.acquisitionTime();
          ack.frame_bytes = static_cast<std::uint32_t>(c.frameMessageBytes());
          reply(fd, MessageType::kAck, id, encodeAck(ack));
        } else if (m.header.type == MessageType::kTrigger && sim) {
          Defect hole;
          hole.position = kFakeHole;
          FmcFrameMessage frame;
          frame.frame_index = frame_index;
          frame.instrument_time = frame_index * 0.1;
          frame.fmc = sim->simulate({hole}, frame_index++);
          reply(fd, MessageType::kFmcFrame, id, encodeFmcFrame(frame));
          ++frames_;
        } else if (m.header.type == MessageType::kStatusRequest) {
          InstrumentStatus s;
          s.frames_sent = frame_index;
          s.configured = sim != nullptr;
          s.state = sim ? "configured" : "idle";
          reply(fd, MessageType::kStatus, id, encodeStatus(s));
        } else {
          reply(fd, MessageType::kError, id, encodeError({ProtocolErrorCode::kNotConfigured, "configure first"}));
        }
        last = Clock::now();  // idle from the last reply
      }
    }
  }

  TfmConfig config_;
  ForwardModelOptions forward_;
  double idle_timeout_;
  int listen_fd_ = -1, port_ = 0;
  std::atomic<bool> running_{true}, drop_{false}, take_over_{false}, holding_{false};
  std::atomic<int> sessions_{0}, ended_{0}, frames_{0};
  std::thread thread_;
};

}  // namespace test
}  // namespace snake_ut
