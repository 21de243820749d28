/**
 * @file test_instrument_client.cpp
 * @brief InstrumentClient against a scripted TCP peer in the test: hello/info and the version check, configure,
 *        trigger, status, and every error kind (connect, timeout, closed, protocol, refused, remote, config).
 */
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <thread>

#include "fake_instrument.h"
#include "snake_ut/errors.h"
#include "snake_ut/instrument_client.h"

using namespace snake_ut;

namespace {

/** @brief Reply of the scripted peer to one request: bytes to send (empty: stay silent), and whether to hang up. */
struct Reply {
  std::vector<std::uint8_t> bytes;
  bool hang_up = false;
};

/** @brief TCP peer on an ephemeral loopback port (one connection at a time) answering requests with script(). */
class ScriptedPeer {
 public:
  explicit ScriptedPeer(std::function<Reply(const Message&)> script) : script_(std::move(script)) {
    int port = 0;
    listen_fd_ = test::listenOnLoopback(&port);
    port_ = static_cast<std::uint16_t>(port);
    thread_ = std::thread([this] { serve(); });
  }
  ~ScriptedPeer() {
    stop_ = true;
    thread_.join();
    ::close(listen_fd_);
  }
  std::uint16_t port() const { return port_; }
  int requests() const { return requests_.load(); }

 private:
  void serve() {
    while (!stop_) {
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const int fd = ::accept(listen_fd_, nullptr, nullptr);
      if (fd >= 0) session(fd);
    }
  }
  void session(int fd) {
    StreamParser parser(StreamDirection::kToInstrument);
    std::uint8_t buf[65536];
    bool open = true;
    while (!stop_ && open) {
      pollfd q{fd, POLLIN, 0};
      if (::poll(&q, 1, 20) <= 0) continue;
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      parser.feed(buf, static_cast<std::size_t>(n));
      while (auto e = parser.next()) {
        if (!e->message) continue;
        ++requests_;
        const Reply r = script_(*e->message);
        if (!r.bytes.empty()) ::send(fd, r.bytes.data(), r.bytes.size(), MSG_NOSIGNAL);
        if (r.hang_up) open = false;
      }
    }
    ::close(fd);
  }

  std::function<Reply(const Message&)> script_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> requests_{0};
  std::thread thread_;
};

InstrumentInfo testInfo(std::uint16_t version = kInstrumentProtocolVersion) {
  return {"scripted", "T-1", "0.1", version, 64, 4096, 100e6, 25e3};
}

Reply reply(MessageType type, const Message& req, const std::vector<std::uint8_t>& payload) {
  return {encodeMessage(type, req.header.request_id, payload)};
}

Reply errorReply(const Message& req, ProtocolErrorCode code, const std::string& text, bool hang_up = false) {
  Reply r = reply(MessageType::kError, req, encodeError({code, text}));
  r.hang_up = hang_up;
  return r;
}

/** @brief A well-behaved instrument: info, ack, frames of the configured shape, status. */
Reply goodInstrument(const Message& m, AcquisitionConfig* config) {
  switch (m.header.type) {
    case MessageType::kHello: return reply(MessageType::kInfo, m, encodeInfo(testInfo()));
    case MessageType::kConfigure:
      *config = decodeConfigure(m.payload);
      return reply(MessageType::kAck, m, encodeAck({0.003, 1234}));
    case MessageType::kTrigger: {
      FmcFrameMessage f;
      f.frame_index = 5;
      f.instrument_time = 1.25;
      f.fmc = FmcData(config->elements, config->elements, static_cast<int>(config->samples), config->sampling_rate,
                      config->start_time, SampleFormat::kInt16, 1.0 / 2047);
      f.fmc.int16Data()[3] = -77;
      return reply(MessageType::kFmcFrame, m, encodeFmcFrame(f));
    }
    case MessageType::kStatusRequest: {
      InstrumentStatus s;
      s.frames_sent = 1;
      s.configured = true;
      s.state = "configured";
      return reply(MessageType::kStatus, m, encodeStatus(s));
    }
    default: return {};
  }
}

InstrumentClient::Options optionsFor(std::uint16_t port, double io_timeout = 1.0) {
  InstrumentClient::Options o;
  o.port = port;
  o.connect_timeout = 1.0;
  o.io_timeout = io_timeout;
  return o;
}

template <typename F>
InstrumentError expectError(F f) {
  try {
    f();
  } catch (const InstrumentError& e) {
    return e;
  }
  ADD_FAILURE() << "no InstrumentError";
  return InstrumentError(InstrumentErrorKind::kConnect, "none");
}

AcquisitionConfig smallConfig() {
  AcquisitionConfig c;
  c.elements = 8;
  c.samples = 256;
  return c;
}

}  // namespace

TEST(InstrumentClient, OptionsValidated) {
  InstrumentClient::Options o;
  EXPECT_NO_THROW(o.validate());
  auto key = [](InstrumentClient::Options o) {
    try {
      InstrumentClient c(o);
    } catch (const snake_common::OptionsError& e) {
      return e.keyPath();
    }
    return std::string("none");
  };
  o.host = "";
  EXPECT_EQ(key(o), "instrument.host");
  o = {};
  o.port = 0;
  EXPECT_EQ(key(o), "instrument.port");
  o = {};
  o.io_timeout = 0;
  EXPECT_EQ(key(o), "instrument.io_timeout");
  o = {};
  o.connect_timeout = std::nan("");
  EXPECT_EQ(key(o), "instrument.connect_timeout");
  o = {};
  o.client_name = std::string(kMaxNameLength + 1, 'c');
  EXPECT_EQ(key(o), "instrument.client_name");
}

TEST(InstrumentClient, SessionConfigureTriggerStatus) {
  AcquisitionConfig seen;
  ScriptedPeer peer([&](const Message& m) { return goodInstrument(m, &seen); });
  InstrumentClient client(optionsFor(peer.port()));
  EXPECT_FALSE(client.connected());
  EXPECT_EQ(expectError([&] { client.info(); }).kind(), InstrumentErrorKind::kClosed);
  EXPECT_EQ(expectError([&] { client.trigger(); }).kind(), InstrumentErrorKind::kClosed);
  client.connect();
  EXPECT_TRUE(client.connected());
  EXPECT_EQ(client.info().model, "scripted");
  EXPECT_EQ(client.info().max_elements, 64);
  client.configure(smallConfig());
  EXPECT_EQ(seen.elements, 8);
  EXPECT_EQ(seen.samples, 256u);
  EXPECT_EQ(client.lastAck().frame_bytes, 1234u);
  const FmcFrameMessage f = client.trigger();
  EXPECT_EQ(f.frame_index, 5u);
  EXPECT_EQ(f.fmc.txCount(), 8);
  EXPECT_EQ(f.fmc.sampleCount(), 256);
  EXPECT_EQ(f.fmc.int16Data()[3], -77);
  const InstrumentStatus s = client.status();
  EXPECT_TRUE(s.configured);
  EXPECT_EQ(s.state, "configured");
  client.close();
  EXPECT_FALSE(client.connected());
}

TEST(InstrumentClient, ConnectRefusedWhenNothingListens) {
  int port;
  {
    ScriptedPeer peer([](const Message&) { return Reply{}; });
    port = peer.port();
  }
  InstrumentClient client(optionsFor(static_cast<std::uint16_t>(port)));
  EXPECT_EQ(expectError([&] { client.connect(); }).kind(), InstrumentErrorKind::kConnect);
  EXPECT_FALSE(client.connected());
}

TEST(InstrumentClient, BusyIsRefused) {
  ScriptedPeer peer([](const Message& m) {
    return errorReply(m, ProtocolErrorCode::kBusy, "busy: another client holds the instrument", true);
  });
  InstrumentClient client(optionsFor(peer.port()));
  const InstrumentError e = expectError([&] { client.connect(); });
  EXPECT_EQ(e.kind(), InstrumentErrorKind::kRefused);
  EXPECT_EQ(e.remoteCode(), ProtocolErrorCode::kBusy);
  EXPECT_FALSE(client.connected());
}

TEST(InstrumentClient, VersionMismatchIsProtocolError) {
  // A version-1 instrument: no session lifetime rules.
  ScriptedPeer peer([](const Message& m) { return reply(MessageType::kInfo, m, encodeInfo(testInfo(1))); });
  InstrumentClient client(optionsFor(peer.port()));
  const InstrumentError e = expectError([&] { client.connect(); });
  EXPECT_EQ(e.kind(), InstrumentErrorKind::kProtocol);
  EXPECT_NE(std::string(e.what()).find("version 1"), std::string::npos) << e.what();
  EXPECT_FALSE(client.connected());
}

TEST(InstrumentClient, HelloRefusedClosesTheConnection) {
  ScriptedPeer peer([](const Message& m) {
    return errorReply(m, ProtocolErrorCode::kUnsupportedVersion, "client speaks version 1, the instrument 2");
  });
  InstrumentClient client(optionsFor(peer.port()));
  const InstrumentError e = expectError([&] { client.connect(); });
  EXPECT_EQ(e.kind(), InstrumentErrorKind::kRemote);
  EXPECT_EQ(e.remoteCode(), ProtocolErrorCode::kUnsupportedVersion);
  EXPECT_FALSE(client.connected());
  EXPECT_EQ(expectError([&] { client.info(); }).kind(), InstrumentErrorKind::kClosed);
}

TEST(InstrumentClient, SilentInstrumentTimesOutAndCloses) {
  AcquisitionConfig seen;
  ScriptedPeer peer([&](const Message& m) {
    if (m.header.type == MessageType::kTrigger) return Reply{};  // never answers a trigger
    return goodInstrument(m, &seen);
  });
  InstrumentClient client(optionsFor(peer.port(), 0.3));
  client.connect();
  client.configure(smallConfig());
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(expectError([&] { client.trigger(); }).kind(), InstrumentErrorKind::kTimeout);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(waited, 0.28);
  EXPECT_LT(waited, 1.0);
  EXPECT_FALSE(client.connected());
}

TEST(InstrumentClient, HangUpIsClosed) {
  AcquisitionConfig seen;
  ScriptedPeer peer([&](const Message& m) {
    if (m.header.type == MessageType::kStatusRequest) return Reply{{}, true};
    return goodInstrument(m, &seen);
  });
  InstrumentClient client(optionsFor(peer.port()));
  client.connect();
  EXPECT_EQ(expectError([&] { client.status(); }).kind(), InstrumentErrorKind::kClosed);
  EXPECT_FALSE(client.connected());
}

TEST(InstrumentClient, RemoteErrorsKeepTheSession) {
  AcquisitionConfig seen;
  ScriptedPeer peer([&](const Message& m) {
    if (m.header.type == MessageType::kTrigger) {
      return errorReply(m, ProtocolErrorCode::kNotConfigured, "configure first");
    }
    if (m.header.type == MessageType::kConfigure) {
      return errorReply(m, ProtocolErrorCode::kInvalidConfig, "acquisition.samples: too many");
    }
    return goodInstrument(m, &seen);
  });
  InstrumentClient client(optionsFor(peer.port()));
  client.connect();
  InstrumentError e = expectError([&] { client.trigger(); });
  EXPECT_EQ(e.kind(), InstrumentErrorKind::kRemote);
  EXPECT_EQ(e.remoteCode(), ProtocolErrorCode::kNotConfigured);
  EXPECT_TRUE(client.connected());
  e = expectError([&] { client.configure(smallConfig()); });
  EXPECT_EQ(e.kind(), InstrumentErrorKind::kConfig);
  EXPECT_EQ(e.remoteCode(), ProtocolErrorCode::kInvalidConfig);
  EXPECT_TRUE(client.connected());
  EXPECT_NO_THROW(client.status());
}

TEST(InstrumentClient, ConfigBeyondLimitsIsNotSent) {
  AcquisitionConfig seen;
  ScriptedPeer peer([&](const Message& m) { return goodInstrument(m, &seen); });
  InstrumentClient client(optionsFor(peer.port()));
  client.connect();
  const int before = peer.requests();
  AcquisitionConfig c = smallConfig();
  c.elements = 65;  // the instrument has 64 channels
  EXPECT_EQ(expectError([&] { client.configure(c); }).kind(), InstrumentErrorKind::kConfig);
  c = smallConfig();
  c.bits = 4;
  EXPECT_THROW(client.configure(c), snake_common::OptionsError);
  EXPECT_EQ(peer.requests(), before);
  EXPECT_TRUE(client.connected());
}

TEST(InstrumentClient, BadRepliesAreProtocolErrors) {
  AcquisitionConfig seen;
  int mode = 0;
  ScriptedPeer peer([&](const Message& m) {
    if (m.header.type != MessageType::kStatusRequest) return goodInstrument(m, &seen);
    switch (mode) {
      case 0: return Reply{{'g', 'a', 'r', 'b', 'a', 'g', 'e'}};
      case 1: return reply(MessageType::kAck, m, encodeAck({0, 0}));             // wrong type
      case 2: return reply(MessageType::kStatus, m, {1, 2, 3});                  // truncated payload
      default: {
        Message other = m;
        other.header.request_id += 100;  // reply to a request never made
        return reply(MessageType::kStatus, other, encodeStatus({}));
      }
    }
  });
  InstrumentClient client(optionsFor(peer.port()));
  for (mode = 0; mode < 4; ++mode) {
    client.connect();
    EXPECT_EQ(expectError([&] { client.status(); }).kind(), InstrumentErrorKind::kProtocol) << "mode " << mode;
    EXPECT_FALSE(client.connected()) << "mode " << mode;
  }
}

TEST(InstrumentClient, FrameOfTheWrongShapeIsProtocolError) {
  ScriptedPeer peer([&](const Message& m) {
    AcquisitionConfig wrong = smallConfig();
    wrong.samples = 128;  // not what was configured
    return goodInstrument(m, &wrong);
  });
  InstrumentClient client(optionsFor(peer.port()));
  client.connect();
  client.configure(smallConfig());
  EXPECT_EQ(expectError([&] { client.trigger(); }).kind(), InstrumentErrorKind::kProtocol);
}

TEST(InstrumentClient, SessionEndedWhileIdleIsFoundByCheckSession) {
  AcquisitionConfig seen;
  // Info, then at once the unsolicited end of the session and the hang-up (as after the idle timeout).
  ScriptedPeer peer([&](const Message& m) {
    Reply r = goodInstrument(m, &seen);
    if (m.header.type == MessageType::kHello) {
      const auto end =
          encodeMessage(MessageType::kError, 0, encodeError({ProtocolErrorCode::kIdleTimeout, "no request for 60 s"}));
      r.bytes.insert(r.bytes.end(), end.begin(), end.end());
      r.hang_up = true;
    }
    return r;
  });
  InstrumentClient client(optionsFor(peer.port()));
  client.connect();
  std::optional<InstrumentError> e;
  for (int i = 0; i < 200 && !e; ++i) {  // the bytes may arrive after connect() returned
    e = client.checkSession();
    if (!e) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind(), InstrumentErrorKind::kClosed);
  EXPECT_EQ(e->remoteCode(), ProtocolErrorCode::kIdleTimeout);
  EXPECT_TRUE(endsSession(e->remoteCode()));
  EXPECT_NE(std::string(e->what()).find("no request for 60 s"), std::string::npos) << e->what();
  EXPECT_FALSE(client.connected());
}

TEST(InstrumentClient, OpenSessionShowsNothingToCheckSession) {
  AcquisitionConfig seen;
  ScriptedPeer peer([&](const Message& m) { return goodInstrument(m, &seen); });
  InstrumentClient client(optionsFor(peer.port()));
  EXPECT_EQ(client.checkSession()->kind(), InstrumentErrorKind::kClosed);  // not connected yet
  client.connect();
  EXPECT_FALSE(client.checkSession());
  EXPECT_TRUE(client.connected());
  client.configure(smallConfig());
  EXPECT_NO_THROW(client.trigger());
}

TEST(InstrumentClient, TakenOverAnswersTheNextRequestAsClosed) {
  AcquisitionConfig seen;
  ScriptedPeer peer([&](const Message& m) {
    if (m.header.type != MessageType::kStatusRequest) return goodInstrument(m, &seen);
    Reply r{encodeMessage(MessageType::kError, 0,
                          encodeError({ProtocolErrorCode::kTakenOver, "taken over by calibration"}))};
    r.hang_up = true;
    return r;
  });
  InstrumentClient client(optionsFor(peer.port()));
  client.connect();
  const InstrumentError e = expectError([&] { client.status(); });
  EXPECT_EQ(e.kind(), InstrumentErrorKind::kClosed);
  EXPECT_EQ(e.remoteCode(), ProtocolErrorCode::kTakenOver);
  EXPECT_NE(std::string(e.what()).find("calibration"), std::string::npos) << e.what();
  EXPECT_FALSE(client.connected());
}
