// The emulator's TCP server against snake_ut's InstrumentClient and raw sockets: session, timing, one client at a
// time, error replies to garbage / truncated / oversized / bad-CRC / invalid input (and the server keeps serving),
// injected faults.
#include <snake_common/options.h>
#include <snake_sim/instrument/instrument_server.h>
#include <snake_ut/instrument_client.h>

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <snake_ut/errors.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <random>
#include <thread>

namespace si = snake_sim::instrument;
using snake_ut::InstrumentErrorKind;
using snake_ut::MessageType;
using snake_ut::ProtocolErrorCode;

namespace {

using Clock = std::chrono::steady_clock;

/** @brief Frames whose sample i of A-scan (tx, rx) is tx * 100 + rx + i % 7 (checkable end to end). */
snake_ut::FmcData patternFrame(const snake_ut::AcquisitionConfig& c, std::uint32_t frame) {
  snake_ut::FmcData f(c.elements, c.elements, static_cast<int>(c.samples), c.sampling_rate, c.start_time,
                      snake_ut::SampleFormat::kInt16, 1.0 / 2047);
  std::int16_t* s = f.int16Data();
  for (int tx = 0; tx < c.elements; ++tx)
    for (int rx = 0; rx < c.elements; ++rx)
      for (std::uint32_t i = 0; i < c.samples; ++i)
        s[f.index(tx, rx, static_cast<int>(i))] = static_cast<std::int16_t>(tx * 100 + rx + i % 7 + frame);
  return f;
}

struct Rig {
  explicit Rig(bool timing = false, si::FrameSource source = patternFrame, double idle_timeout = 60.0,
               double takeover_idle = 10.0) {
    si::ServerOptions o;
    o.port = 0;
    o.emulate_timing = timing;
    o.message_timeout = 0.3;
    o.idle_timeout = idle_timeout;
    o.takeover_idle = takeover_idle;
    server = std::make_unique<si::InstrumentServer>(o, source);
    server->start();
  }
  snake_ut::InstrumentClient::Options clientOptions(const std::string& name = "test", double io_timeout = 2.0) const {
    snake_ut::InstrumentClient::Options c;
    c.port = server->port();
    c.client_name = name;
    c.io_timeout = io_timeout;
    return c;
  }
  std::unique_ptr<si::InstrumentServer> server;
};

snake_ut::AcquisitionConfig config(int elements, int samples) {
  snake_ut::AcquisitionConfig c;
  c.elements = static_cast<std::uint16_t>(elements);
  c.samples = static_cast<std::uint32_t>(samples);
  return c;
}

template <typename F>
snake_ut::InstrumentError expectError(F f) {
  try {
    f();
  } catch (const snake_ut::InstrumentError& e) {
    return e;
  }
  ADD_FAILURE() << "no InstrumentError";
  return snake_ut::InstrumentError(InstrumentErrorKind::kConnect, "none");
}

/** @brief A raw TCP connection speaking bytes, reading whole messages. */
class Raw {
 public:
  explicit Raw(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~Raw() { ::close(fd_); }
  void send(const std::vector<std::uint8_t>& b) {
    ASSERT_EQ(::send(fd_, b.data(), b.size(), MSG_NOSIGNAL), static_cast<ssize_t>(b.size()));
  }
  void send(const std::string& s) { send(std::vector<std::uint8_t>(s.begin(), s.end())); }
  void request(MessageType type, std::uint32_t id, const std::vector<std::uint8_t>& payload = {}) {
    send(snake_ut::encodeMessage(type, id, payload));
  }
  /** @brief The next message, or nothing within @p timeout s (or when the server closed). */
  std::optional<snake_ut::Message> next(double timeout = 2.0) {
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
    for (;;) {
      if (auto e = parser_.next()) {
        EXPECT_EQ(e->error, ProtocolErrorCode::kNone) << e->detail;
        if (e->message) return e->message;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      const int ms = static_cast<int>(left.count());
      if (ms <= 0) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, ms) <= 0) return std::nullopt;
      std::uint8_t buf[65536];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) return std::nullopt;
      parser_.feed(buf, static_cast<std::size_t>(n));
    }
  }
  /** @brief The next message must be an error with @p code; returns its text. */
  std::string expectErrorCode(ProtocolErrorCode code, std::uint32_t id) {
    const auto m = next();
    if (!m) {
      ADD_FAILURE() << "no reply, expected error " << toString(code);
      return "";
    }
    EXPECT_EQ(m->header.type, MessageType::kError);
    EXPECT_EQ(m->header.request_id, id);
    const snake_ut::ErrorMessage e = snake_ut::decodeError(m->payload);
    EXPECT_EQ(e.code, code) << toString(e.code) << ": " << e.text;
    return e.text;
  }
  void hello(std::uint32_t id = 1) {
    request(MessageType::kHello, id, snake_ut::encodeHello({snake_ut::kInstrumentProtocolVersion, "raw"}));
    const auto m = next();
    ASSERT_TRUE(m);
    ASSERT_EQ(m->header.type, MessageType::kInfo);
    EXPECT_EQ(m->header.request_id, id);
  }

 private:
  int fd_;
  snake_ut::StreamParser parser_{snake_ut::StreamDirection::kToHost};
};

}  // namespace

TEST(SimInstrumentServer, SessionConfigureTriggerStatus) {
  Rig rig;
  snake_ut::InstrumentClient client(rig.clientOptions("ut_imaging"));
  client.connect();
  EXPECT_EQ(client.info().model, "snake_sim FMC emulator");
  EXPECT_EQ(client.info().max_elements, 64);
  client.configure(config(8, 300));
  for (std::uint32_t k = 0; k < 3; ++k) {
    const snake_ut::FmcFrameMessage f = client.trigger();
    EXPECT_EQ(f.frame_index, k);
    ASSERT_EQ(f.fmc.txCount(), 8);
    ASSERT_EQ(f.fmc.sampleCount(), 300);
    EXPECT_EQ(f.fmc.int16Data()[f.fmc.index(3, 5, 9)], 3 * 100 + 5 + 9 % 7 + static_cast<int>(k));
  }
  const snake_ut::InstrumentStatus s = client.status();
  EXPECT_EQ(s.frames_sent, 3u);
  EXPECT_EQ(s.errors, 0u);
  EXPECT_TRUE(s.configured);
  EXPECT_EQ(s.state, "configured");
  const si::ServerStats st = rig.server->stats();
  EXPECT_TRUE(st.client_connected);
  EXPECT_EQ(st.client_name, "ut_imaging");
  EXPECT_EQ(st.frames_sent, 3u);
}

TEST(SimInstrumentServer, TimingOfTheRealModule) {
  Rig rig(true);
  snake_ut::InstrumentClient client(rig.clientOptions());
  client.connect();
  auto timeTrigger = [&](int elements, int samples, double* expected) {
    const snake_ut::AcquisitionConfig c = config(elements, samples);
    client.configure(c);
    // elements transmissions at 25 kHz, then the frame's bytes at 1 Gbit/s.
    *expected = elements / 25e3 + 8.0 * (20 + 48 + 2.0 * elements * elements * samples) / 1e9;
    EXPECT_NEAR(client.lastAck().frame_time, *expected, 1e-9);
    EXPECT_EQ(client.lastAck().frame_bytes, 20u + 48u + 2u * elements * elements * samples);
    client.trigger();  // warm up
    const auto t0 = Clock::now();
    const snake_ut::FmcFrameMessage f = client.trigger();
    EXPECT_GT(f.instrument_time, 0.0);
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  double expected;
  // 64 x 64 x 256: 2.56 ms + 2 MiB at 1 Gbit/s = 19.3 ms; the emulator's own work is small beside it.
  double took = timeTrigger(64, 256, &expected);
  EXPECT_NEAR(expected, 0.0193, 0.0001);
  EXPECT_GE(took, expected);
  EXPECT_LT(took, expected + 0.3);  // generous: CI cores are shared
  std::printf("frame 64 x 64 x 256: module time %.1f ms, trigger took %.1f ms\n", expected * 1e3, took * 1e3);
  // 64 x 64 x 2048: 2.56 ms + 16 MiB = 136.8 ms at least (synthesis, CRC and copies of 16 MiB come on top).
  took = timeTrigger(64, 2048, &expected);
  EXPECT_NEAR(expected, 0.1368, 0.0001);
  EXPECT_GE(took, expected);
  std::printf("frame 64 x 64 x 2048: module time %.1f ms, trigger took %.1f ms\n", expected * 1e3, took * 1e3);
}

TEST(SimInstrumentServer, SecondClientRefusedFirstKeepsServing) {
  Rig rig;
  snake_ut::InstrumentClient first(rig.clientOptions("first"));
  first.connect();
  snake_ut::InstrumentClient second(rig.clientOptions("second"));
  const snake_ut::InstrumentError e = expectError([&] { second.connect(); });
  EXPECT_EQ(e.kind(), InstrumentErrorKind::kRefused) << e.what();
  EXPECT_EQ(e.remoteCode(), ProtocolErrorCode::kBusy);
  EXPECT_NE(std::string(e.what()).find("busy"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("first"), std::string::npos) << e.what();
  EXPECT_FALSE(second.connected());
  first.configure(config(4, 64));
  EXPECT_NO_THROW(first.trigger());
  EXPECT_EQ(rig.server->stats().refused, 1u);
  // Once the first leaves, the second gets in.
  first.close();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_NO_THROW(second.connect());
}

// Waits (bounded) until @p done() holds; for the server's state, which its own thread changes.
template <typename F>
bool waitUntil(double timeout, F done) {
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
  while (!done()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// issue 12, defect 10: a client that says hello and stays idle must not hold the instrument for ever.
TEST(SimInstrumentServer, AnIdleClientLosesTheSessionToTheIdleTimeout) {
  Rig rig(false, patternFrame, 1.5, 1.5);  // idle timeout 1.5 s; no takeover before it
  snake_ut::InstrumentClient idle(rig.clientOptions("idle_tool"));
  idle.connect();
  // Refused while the holder is not idle long enough; the refusal says who holds it, and when a hello may take over.
  snake_ut::InstrumentClient second(rig.clientOptions("ut_imaging"));
  const snake_ut::InstrumentError busy = expectError([&] { second.connect(); });
  EXPECT_EQ(busy.kind(), InstrumentErrorKind::kRefused) << busy.what();
  EXPECT_NE(std::string(busy.what()).find("idle_tool"), std::string::npos) << busy.what();
  EXPECT_NE(std::string(busy.what()).find("takes over after 1.5 s idle"), std::string::npos) << busy.what();
  // The server closes the idle session by itself, saying why: the holder finds it closed, not failed.
  ASSERT_TRUE(waitUntil(10.0, [&] { return !rig.server->stats().client_connected; }));
  si::ServerStats st = rig.server->stats();
  EXPECT_EQ(st.idle_closed, 1u);
  EXPECT_NE(st.last_error.find("idle_timeout"), std::string::npos) << st.last_error;
  std::optional<snake_ut::InstrumentError> end;
  ASSERT_TRUE(waitUntil(5.0, [&] { return (end = idle.checkSession()).has_value(); }));
  EXPECT_EQ(end->kind(), InstrumentErrorKind::kClosed) << end->what();
  EXPECT_EQ(end->remoteCode(), ProtocolErrorCode::kIdleTimeout) << end->what();
  // Now the second client gets in and works.
  second.connect();
  second.configure(config(4, 64));
  EXPECT_NO_THROW(second.trigger());
  EXPECT_EQ(rig.server->stats().client_name, "ut_imaging");
}

TEST(SimInstrumentServer, AHelloTakesOverAnIdleSessionButNotAnActiveOne) {
  Rig rig(false, patternFrame, 60.0, 1.0);  // no idle timeout in this test; takeover after 1 s idle
  snake_ut::InstrumentClient holder(rig.clientOptions("holder"));
  holder.connect();
  holder.configure(config(4, 64));
  snake_ut::InstrumentClient newcomer(rig.clientOptions("newcomer"));
  // Active (its configure was just answered): refused.
  EXPECT_EQ(expectError([&] { newcomer.connect(); }).kind(), InstrumentErrorKind::kRefused);
  EXPECT_NO_THROW(holder.trigger());
  EXPECT_EQ(rig.server->stats().taken_over, 0u);
  // Idle for longer than the takeover time (the server's own measure): the newcomer's hello takes the instrument.
  ASSERT_TRUE(waitUntil(10.0, [&] { return rig.server->stats().client_idle > 1.05; }));
  newcomer.connect();
  newcomer.configure(config(2, 32));
  EXPECT_EQ(newcomer.trigger().fmc.sampleCount(), 32);
  si::ServerStats st = rig.server->stats();
  EXPECT_EQ(st.taken_over, 1u);
  EXPECT_EQ(st.client_name, "newcomer");
  EXPECT_EQ(st.refused, 1u);
  // The previous holder was told, with the newcomer's name, and is closed.
  const snake_ut::InstrumentError e = expectError([&] { holder.trigger(); });
  EXPECT_EQ(e.kind(), InstrumentErrorKind::kClosed) << e.what();
  EXPECT_EQ(e.remoteCode(), ProtocolErrorCode::kTakenOver) << e.what();
  EXPECT_NE(std::string(e.what()).find("taken over by newcomer"), std::string::npos) << e.what();
  EXPECT_FALSE(holder.connected());
}

TEST(SimInstrumentServer, ANewConnectionMustSayHelloToTakeOver) {
  Rig rig(false, patternFrame, 60.0, 0.0);  // any idle holder can be taken over at once
  snake_ut::InstrumentClient holder(rig.clientOptions("holder"));
  holder.connect();
  {
    Raw silent(rig.server->port());  // says nothing: refused after message_timeout (0.3 s)
    silent.expectErrorCode(ProtocolErrorCode::kBusy, 0);
  }
  {
    Raw rude(rig.server->port());  // starts with another request
    rude.request(MessageType::kStatusRequest, 4);
    EXPECT_NE(rude.expectErrorCode(ProtocolErrorCode::kBusy, 4).find("must be a valid version-"), std::string::npos);
  }
  {
    Raw old(rig.server->port());  // a hello of another version does not end the session
    old.request(MessageType::kHello, 5, snake_ut::encodeHello({snake_ut::kInstrumentProtocolVersion - 1, "old"}));
    old.expectErrorCode(ProtocolErrorCode::kBusy, 5);
  }
  EXPECT_EQ(rig.server->stats().taken_over, 0u);
  EXPECT_EQ(rig.server->stats().refused, 3u);
  EXPECT_NO_THROW(holder.status());
  EXPECT_TRUE(holder.connected());
}

TEST(SimInstrumentServer, GarbageGetsAnErrorAndTheServerKeepsServing) {
  Rig rig;
  Raw raw(rig.server->port());
  raw.send("GET / HTTP/1.1\r\nHost: instrument\r\n\r\n");
  raw.expectErrorCode(ProtocolErrorCode::kBadMagic, 0);
  raw.hello(7);
  raw.request(MessageType::kStatusRequest, 8);
  const auto m = raw.next();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->header.type, MessageType::kStatus);
  EXPECT_EQ(snake_ut::decodeStatus(m->payload).errors, 1u);
}

TEST(SimInstrumentServer, EveryBadMessageGetsItsError) {
  Rig rig;
  Raw raw(rig.server->port());
  raw.request(MessageType::kStatusRequest, 1);
  raw.expectErrorCode(ProtocolErrorCode::kHelloRequired, 1);
  raw.request(MessageType::kHello, 2, snake_ut::encodeHello({snake_ut::kInstrumentProtocolVersion + 1, "future"}));
  raw.expectErrorCode(ProtocolErrorCode::kUnsupportedVersion, 2);
  raw.hello(3);
  // Oversized: the length alone is refused.
  auto oversized = snake_ut::encodeMessage(MessageType::kConfigure, 4, {});
  oversized[12] = oversized[13] = oversized[14] = oversized[15] = 0xFF;
  raw.send(oversized);
  raw.expectErrorCode(ProtocolErrorCode::kOversized, 4);
  // Bad CRC.
  auto bad_crc = snake_ut::encodeMessage(MessageType::kConfigure, 5, snake_ut::encodeConfigure(config(4, 64)));
  bad_crc.back() ^= 0x40;
  raw.send(bad_crc);
  raw.expectErrorCode(ProtocolErrorCode::kBadCrc, 5);
  // Wrong header version, unknown type, a reply type sent to the instrument.
  auto v2 = snake_ut::encodeMessage(MessageType::kTrigger, 6, {});
  v2[4] = snake_ut::kInstrumentProtocolVersion + 1;
  raw.send(v2);
  raw.expectErrorCode(ProtocolErrorCode::kUnsupportedVersion, 6);
  raw.request(MessageType::kStatus, 7, snake_ut::encodeStatus({}));
  raw.expectErrorCode(ProtocolErrorCode::kUnknownType, 7);
  // Malformed payloads.
  raw.request(MessageType::kConfigure, 8, {1, 2, 3});
  EXPECT_NE(raw.expectErrorCode(ProtocolErrorCode::kMalformed, 8).find("configure."), std::string::npos);
  raw.request(MessageType::kTrigger, 9, {0});
  raw.expectErrorCode(ProtocolErrorCode::kMalformed, 9);
  // Not configured, then configurations out of range (named) or beyond the instrument's limits.
  raw.request(MessageType::kTrigger, 10);
  raw.expectErrorCode(ProtocolErrorCode::kNotConfigured, 10);
  auto c = config(4, 64);
  c.bits = 3;
  raw.request(MessageType::kConfigure, 11, snake_ut::encodeConfigure(c));
  EXPECT_NE(raw.expectErrorCode(ProtocolErrorCode::kInvalidConfig, 11).find("acquisition.bits"), std::string::npos);
  raw.request(MessageType::kConfigure, 12, snake_ut::encodeConfigure(config(65, 64)));  // 64 channels
  EXPECT_NE(raw.expectErrorCode(ProtocolErrorCode::kInvalidConfig, 12).find("acquisition.elements"),
            std::string::npos);
  // Truncated: half a header, then silence: dropped with a timeout error after message_timeout (0.3 s).
  const auto status = snake_ut::encodeMessage(MessageType::kStatusRequest, 13, {});
  raw.send(std::vector<std::uint8_t>(status.begin(), status.begin() + 10));
  const auto t0 = Clock::now();
  raw.expectErrorCode(ProtocolErrorCode::kTimeout, 0);
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - t0).count(), 0.25);
  // Still serving the same connection.
  raw.request(MessageType::kConfigure, 14, snake_ut::encodeConfigure(config(4, 64)));
  auto m = raw.next();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->header.type, MessageType::kAck);
  raw.request(MessageType::kTrigger, 15);
  m = raw.next();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->header.type, MessageType::kFmcFrame);
  EXPECT_EQ(m->header.request_id, 15u);
}

TEST(SimInstrumentServer, RandomBytesNeverStopTheServer) {
  Rig rig;
  std::mt19937 rng(3);
  for (int round = 0; round < 5; ++round) {
    Raw raw(rig.server->port());
    std::vector<std::uint8_t> junk(20000);
    for (auto& b : junk) b = static_cast<std::uint8_t>(rng());
    // Some valid magics in between, with random headers after them.
    for (int i = 0; i < 50; ++i) {
      const std::size_t at = rng() % (junk.size() - 4);
      junk[at] = 'S', junk[at + 1] = 'N', junk[at + 2] = 'U', junk[at + 3] = 'T';
    }
    raw.send(junk);
    while (raw.next(0.2)) {
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  snake_ut::InstrumentClient client(rig.clientOptions());
  client.connect();
  client.configure(config(2, 32));
  EXPECT_EQ(client.trigger().fmc.sampleCount(), 32);
  EXPECT_GT(rig.server->stats().errors_sent, 5u);
}

TEST(SimInstrumentServer, InjectedFaults) {
  Rig rig;
  snake_ut::InstrumentClient client(rig.clientOptions("faulty", 0.3));
  client.connect();
  client.configure(config(4, 64));
  // Drop the connection: the client sees it closed and reconnects.
  rig.server->dropConnection();
  EXPECT_EQ(expectError([&] { client.status(); }).kind(), InstrumentErrorKind::kClosed);
  EXPECT_FALSE(client.connected());
  client.connect();
  client.configure(config(4, 64));
  // Stop answering: the trigger times out.
  rig.server->setStopAnswering(true);
  EXPECT_EQ(expectError([&] { client.trigger(); }).kind(), InstrumentErrorKind::kTimeout);
  rig.server->setStopAnswering(false);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  client.connect();
  client.configure(config(4, 64));
  // A corrupted frame fails its CRC; the next one is fine.
  rig.server->corruptNextFrames(1);
  const snake_ut::InstrumentError e = expectError([&] { client.trigger(); });
  EXPECT_EQ(e.kind(), InstrumentErrorKind::kProtocol);
  EXPECT_NE(std::string(e.what()).find("bad_crc"), std::string::npos) << e.what();
  client.connect();
  client.configure(config(4, 64));
  EXPECT_NO_THROW(client.trigger());
}

TEST(SimInstrumentServer, FrameSourceFailureIsAnInternalError) {
  std::atomic<bool> fail{true};
  Rig rig(false, [&](const snake_ut::AcquisitionConfig& c, std::uint32_t frame) {
    if (fail) throw std::runtime_error("no probe pose");
    return patternFrame(c, frame);
  });
  snake_ut::InstrumentClient client(rig.clientOptions());
  client.connect();
  client.configure(config(4, 64));
  const snake_ut::InstrumentError e = expectError([&] { client.trigger(); });
  EXPECT_EQ(e.kind(), InstrumentErrorKind::kRemote);
  EXPECT_EQ(e.remoteCode(), ProtocolErrorCode::kInternal);
  EXPECT_NE(std::string(e.what()).find("no probe pose"), std::string::npos) << e.what();
  EXPECT_TRUE(client.connected());
  fail = false;
  EXPECT_NO_THROW(client.trigger());
}

TEST(SimInstrumentServer, OptionsValidated) {
  si::ServerOptions o;
  o.port = 70000;
  EXPECT_THROW(si::InstrumentServer(o, patternFrame), snake_common::OptionsError);
  o = si::ServerOptions();
  o.takeover_idle = o.idle_timeout + 1.0;
  EXPECT_THROW(si::InstrumentServer(o, patternFrame), snake_common::OptionsError);
  o = si::ServerOptions();
  o.idle_timeout = 0.0;
  EXPECT_THROW(si::InstrumentServer(o, patternFrame), snake_common::OptionsError);
  o = si::ServerOptions();
  o.bind_address = "not-an-address";
  o.port = 0;
  si::InstrumentServer server(o, patternFrame);
  EXPECT_THROW(server.start(), std::runtime_error);
}
