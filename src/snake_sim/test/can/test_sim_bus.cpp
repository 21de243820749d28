// The simulated bus: relaying between endpoints, the timing model, arbitration, socketcand, bus-off.
#include <snake_can/bit_timing.h>
#include <snake_can/can_bus.h>
#include <snake_can/frame_socket_bus.h>
#include <snake_can/sim_protocol.h>
#include <snake_can/socketcand.h>
#include <snake_sim/can/sim_bus_server.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/socket.h>

#include <atomic>
#include <cstring>
#include <thread>
#include <vector>

using namespace snake_can;
using snake_sim::can::SimBusOptions;
using snake_sim::can::SimBusServer;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

namespace {

std::string uniqueSocket() {
  static std::atomic<int> n{0};
  return "@snake_sim_test_bus_" + std::to_string(::getpid()) + "_" + std::to_string(n++);
}

struct Bus {
  explicit Bus(double bitrate = 1e6, std::string socketcand = "", double batch_window = 1e-3) {
    SimBusOptions o;
    o.socket_path = uniqueSocket();
    o.bitrate = bitrate;
    o.batch_window = batch_window;
    o.socketcand_address = std::move(socketcand);
    server = std::make_unique<SimBusServer>(o);
    server->start();
  }
  std::unique_ptr<CanBus> connect() { return openCanBus(server->uri()); }
  std::unique_ptr<SimCanBus> connectSim() {
    return std::make_unique<SimCanBus>(server->uri().substr(std::string("sim://").size()));
  }
  /** Waits until the server has seen @p n endpoints (connect() returns before the server accepts). */
  void waitEndpoints(size_t n) {
    const auto until = Clock::now() + std::chrono::seconds(2);
    while (server->stats().endpoints < n && Clock::now() < until) std::this_thread::sleep_for(milliseconds(1));
    ASSERT_EQ(server->stats().endpoints, n);
  }
  std::unique_ptr<SimBusServer> server;
};

Frame rmdRequest() { return makeFrame(0x141, {0xA4, 0x00, 0x32, 0x00, 0x10, 0x27, 0x00, 0x00}); }  // 120 bits

double since(Clock::time_point t0, Clock::time_point t) { return std::chrono::duration<double>(t - t0).count(); }

}  // namespace

TEST(SimBus, RelaysBetweenThreeEndpointsLikeVcan) {
  Bus bus;
  auto a = bus.connect();
  auto b = bus.connect();
  auto c = bus.connect();
  bus.waitEndpoints(3);
  Frame f;
  a->write(makeFrame(0x100, {1, 2, 3}));
  ASSERT_EQ(b->read(f, milliseconds(500)), CanStatus::kOk);
  EXPECT_TRUE(sameFrame(f, makeFrame(0x100, {1, 2, 3})));
  ASSERT_EQ(c->read(f, milliseconds(500)), CanStatus::kOk);
  EXPECT_TRUE(sameFrame(f, makeFrame(0x100, {1, 2, 3})));
  EXPECT_EQ(a->read(f, milliseconds(20)), CanStatus::kTimeout);  // no own frames by default

  c->write(makeFrame(0x200, {9}));
  ASSERT_EQ(a->read(f, milliseconds(500)), CanStatus::kOk);
  EXPECT_EQ(frameId(f), 0x200u);
  ASSERT_EQ(b->read(f, milliseconds(500)), CanStatus::kOk);
  EXPECT_EQ(frameId(f), 0x200u);
  EXPECT_EQ(c->read(f, milliseconds(20)), CanStatus::kTimeout);

  a->setReceiveOwn(true);
  a->write(makeFrame(0x300, {}));
  ASSERT_EQ(a->read(f, milliseconds(500)), CanStatus::kOk);
  EXPECT_EQ(frameId(f), 0x300u);

  b->setFilters({{0x141, CAN_SFF_MASK}});
  c->write(makeFrame(0x142, {}));
  c->write(makeFrame(0x141, {7}));
  ASSERT_EQ(b->read(f, milliseconds(500)), CanStatus::kOk);
  EXPECT_EQ(frameId(f), 0x141u);
  // 0x141 wins arbitration when both wait; 0x142 (filtered out at b) then starts after 0x141 was handed out.
  const auto until = Clock::now() + std::chrono::seconds(1);
  while (bus.server->stats().frames < 5u && Clock::now() < until) std::this_thread::sleep_for(milliseconds(1));
  EXPECT_EQ(bus.server->stats().frames, 5u);
}

// One frame alone: delivered no earlier than its 117 bits (120 minus the interframe space) have been sent.
TEST(SimBus, SingleFrameLatencyIsItsTransmissionTime) {
  Bus bus(125000.0);  // 125 kbit/s: 8 us per bit, so scheduling jitter is small against the frame time
  auto a = bus.connect();
  auto b = bus.connect();
  bus.waitEndpoints(2);
  const Frame f = rmdRequest();
  const double expected = (120 - kInterframeBits) / 125000.0;  // 0.936 ms
  Frame got;
  const auto t0 = Clock::now();
  a->write(f);
  ASSERT_EQ(b->read(got, milliseconds(500)), CanStatus::kOk);
  const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GE(dt, expected);
  EXPECT_LT(dt, expected + 0.010);  // generous: the machine is shared
}

// 40 back-to-back 120-bit frames take 40 * 120 = 4800 bits = 38.4 ms at 125 kbit/s (the last frame's
// interframe space excluded: 4797 bits = 38.376 ms until its delivery); the bus model must not deliver faster.
TEST(SimBus, BackToBackFramesMatchTheBitLengthFormula) {
  Bus bus(125000.0);
  auto a = bus.connect();
  auto b = bus.connect();
  bus.waitEndpoints(2);
  const Frame f = rmdRequest();
  ASSERT_EQ(frameBitLength(f), 120);
  const auto t0 = Clock::now();
  for (int i = 0; i < 40; ++i) a->write(f);
  Frame got;
  std::vector<double> at;
  for (int i = 0; i < 40; ++i) {
    ASSERT_EQ(b->read(got, milliseconds(1000)), CanStatus::kOk) << i;
    at.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  const double expected = (40 * 120 - kInterframeBits) / 125000.0;
  EXPECT_GE(at.back(), expected);
  EXPECT_LT(at.back(), expected * 1.25 + 0.005);
  for (int i = 0; i < 40; ++i) EXPECT_GE(at[i], ((i + 1) * 120 - kInterframeBits) / 125000.0) << i;
  const auto s = bus.server->stats();
  EXPECT_EQ(s.bits, 4800u);
  EXPECT_NEAR(s.busy_s, 0.0384, 1e-9);
}

// While a long frame occupies the bus, frames queued behind it go out in arbitration order (lowest id first),
// whatever order they were written in, and from whichever endpoint.
TEST(SimBus, QueuedFramesGoOutInArbitrationOrder) {
  Bus bus(50000.0);  // 50 kbit/s: the first frame lasts ~2.5 ms, plenty of time to queue the rest
  auto a = bus.connect();
  auto b = bus.connect();
  auto rx = bus.connect();
  bus.waitEndpoints(3);
  a->write(makeFrame(0x7F0, {1, 2, 3, 4, 5, 6, 7, 8}));
  std::this_thread::sleep_for(std::chrono::microseconds(500));  // it has taken the idle bus
  a->write(makeFrame(0x300, {}));
  b->write(makeFrame(0x100, {}));
  a->write(makeFrame(0x200, {}));
  b->write(makeFrame(0x150, {}, false));
  std::vector<uint32_t> order;
  Frame f;
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(rx->read(f, milliseconds(1000)), CanStatus::kOk);
    order.push_back(frameId(f));
  }
  EXPECT_EQ(order, (std::vector<uint32_t>{0x7F0, 0x100, 0x150, 0x200, 0x300}));
}

TEST(SimBus, SocketcandEndpointRoundTrip) {
  Bus bus(1e6, "127.0.0.1:0");  // port 0: a free port picked by the kernel
  const uint16_t port = bus.server->socketcandPort();
  ASSERT_NE(port, 0);
  auto sim = bus.connect();
  auto tcp = openCanBus("socketcand://127.0.0.1:" + std::to_string(port) + "/can0");
  bus.waitEndpoints(2);
  Frame f;
  sim->write(makeFrame(0x141, {0xA4, 0, 0x32, 0, 0x10, 0x27, 0, 0}));
  ASSERT_EQ(tcp->read(f, milliseconds(1000)), CanStatus::kOk);
  EXPECT_TRUE(sameFrame(f, makeFrame(0x141, {0xA4, 0, 0x32, 0, 0x10, 0x27, 0, 0}))) << toString(f);
  tcp->write(makeFrame(0x1ABCDEF, {0xAB, 0xCD}, true));
  ASSERT_EQ(sim->read(f, milliseconds(1000)), CanStatus::kOk);
  EXPECT_TRUE(sameFrame(f, makeFrame(0x1ABCDEF, {0xAB, 0xCD}, true))) << toString(f);
  EXPECT_EQ(tcp->read(f, milliseconds(20)), CanStatus::kTimeout);  // not its own frame back
  EXPECT_THROW(tcp->setReceiveOwn(true), CanError);
  try {
    openCanBus("socketcand://127.0.0.1:" + std::to_string(port) + "/can7");
    FAIL() << "opened a bus the server does not have";
  } catch (const CanError& e) {
    EXPECT_EQ(e.status(), CanStatus::kProtocolError) << e.what();
  }
}

TEST(SimBus, BusOffStopsTrafficUntilRestart) {
  Bus bus;
  auto injector = bus.connect();
  auto host = bus.connect();
  auto other = bus.connect();
  bus.waitEndpoints(3);
  injector->write(makeBusOffFrame());
  Frame f;
  ASSERT_EQ(host->read(f, milliseconds(500)), CanStatus::kBusOff);
  EXPECT_TRUE(host->busOff());
  try {
    host->write(makeFrame(0x141, {}));
    FAIL() << "wrote while bus-off";
  } catch (const CanError& e) {
    EXPECT_EQ(e.status(), CanStatus::kBusOff);
  }
  ASSERT_EQ(other->read(f, milliseconds(500)), CanStatus::kBusOff);
  other->write(makeBusOffFrame(true));  // any endpoint may restart the simulated bus
  host->setErrorMask(CAN_ERR_RESTARTED);
  ASSERT_EQ(host->read(f, milliseconds(500)), CanStatus::kErrorFrame);
  EXPECT_TRUE(decodeErrorFrame(f).restarted);
  EXPECT_FALSE(host->busOff());
  host->write(makeFrame(0x141, {1}));
  ASSERT_EQ(other->read(f, milliseconds(500)), CanStatus::kOk);
  EXPECT_EQ(frameId(f), 0x141u);
}

TEST(SimBus, DataWrittenDuringBusOffIsDropped) {
  Bus bus;
  auto injector = bus.connect();
  auto rx = bus.connect();
  bus.waitEndpoints(2);
  injector->write(makeBusOffFrame());
  Frame f;
  ASSERT_EQ(rx->read(f, milliseconds(500)), CanStatus::kBusOff);
  injector->write(makeFrame(0x123, {}));  // the injector never saw its own bus-off: the server drops it
  EXPECT_EQ(rx->read(f, milliseconds(30)), CanStatus::kTimeout);
  EXPECT_GE(bus.server->stats().dropped_bus_off, 1u);
}

TEST(SimBus, ClientSeesServerGoing) {
  auto b = std::make_unique<Bus>();
  auto a = b->connect();
  b->waitEndpoints(1);
  b.reset();
  Frame f;
  try {
    a->read(f, milliseconds(500));
    FAIL() << "no error after the server went";
  } catch (const CanError& e) {
    EXPECT_EQ(e.status(), CanStatus::kClosed) << e.what();
  }
}

// A batch record of 40 frames is one system call for the writer and one record for the server; on the bus the
// frames keep their order and the bit-length timing of 40 single writes.
TEST(SimBus, ABatchRecordKeepsTheOrderAndTheTimingOfSingleFrames) {
  Bus bus(125000.0);
  auto a = bus.connect();
  auto b = bus.connect();
  bus.waitEndpoints(2);
  std::vector<Frame> burst;
  for (int i = 0; i < 40; ++i)
    burst.push_back(makeFrame(0x141, {0xA4, 0x00, 0x32, 0x00, 0x10, 0x27, 0x00, static_cast<uint8_t>(i)}));
  const uint64_t records_before = bus.server->stats().records_received;
  const auto t0 = Clock::now();
  a->writeBatch(burst.data(), burst.size());
  Frame got;
  std::vector<double> at;
  for (int i = 0; i < 40; ++i) {
    ASSERT_EQ(b->read(got, milliseconds(1000)), CanStatus::kOk) << i;
    at.push_back(since(t0, Clock::now()));
    EXPECT_EQ(got.data[7], i) << "frame order";
  }
  // The stuffing of the last data byte varies with i: every frame is 119..121 bits.
  for (int i = 0; i < 40; ++i) EXPECT_GE(at[i], ((i + 1) * 119 - kInterframeBits) / 125000.0) << i;
  EXPECT_LT(at.back(), (40 * 121) / 125000.0 * 1.25 + 0.005);
  const auto until = Clock::now() + std::chrono::seconds(1);  // the server counts a copy after handing it out
  while (bus.server->stats().deliveries < 40 && Clock::now() < until) std::this_thread::sleep_for(milliseconds(1));
  const auto s = bus.server->stats();
  EXPECT_EQ(s.frames, 40u);
  EXPECT_EQ(s.records_received - records_before, 1u);  // one record for 40 frames
  EXPECT_EQ(s.deliveries, 40u);
  EXPECT_EQ(s.realtime.events, 40u);  // every copy handed out was timed
}

// A timed frame takes part in arbitration only from its time on: a frame written later but due earlier goes first
// on an idle bus; once both wait for a busy bus, the lower id wins as always.
TEST(SimBus, TimedFramesCompeteFromTheirTimeOn) {
  Bus bus(125000.0);
  auto a = bus.connectSim();
  auto rx = bus.connect();
  bus.waitEndpoints(2);
  Frame f;
  const auto t0 = Clock::now();
  // Idle bus: 0x100 may start only at t0 + 20 ms, 0x200 at t0 + 5 ms: 0x200 first although its id is higher.
  const SimCanBus::TimedFrame idle[] = {{makeFrame(0x100, {1}), t0 + milliseconds(20)},
                                        {makeFrame(0x200, {2}), t0 + milliseconds(5)}};
  a->writeTimed(idle, 2);
  ASSERT_EQ(rx->read(f, milliseconds(1000)), CanStatus::kOk);
  EXPECT_EQ(frameId(f), 0x200u);
  EXPECT_GE(since(t0, Clock::now()), 0.005 + (frameBitLength(f) - kInterframeBits) / 125000.0);
  ASSERT_EQ(rx->read(f, milliseconds(1000)), CanStatus::kOk);
  EXPECT_EQ(frameId(f), 0x100u);
  EXPECT_GE(since(t0, Clock::now()), 0.020);

  // Busy bus: an 8-byte frame (~1 ms) from t1 + 1 ms, the two others due while it is on the bus: by the time the bus
  // is free both wait, and the lower id wins. (All times are the frames' own, so a late server changes nothing.)
  using std::chrono::microseconds;
  const auto t1 = Clock::now();
  const SimCanBus::TimedFrame busy[] = {{makeFrame(0x7F0, {1, 2, 3, 4, 5, 6, 7, 8}), t1 + microseconds(1000)},
                                        {makeFrame(0x300, {3}), t1 + microseconds(1200)},
                                        {makeFrame(0x150, {4}), t1 + microseconds(1500)}};
  a->writeTimed(busy, 3);
  std::vector<uint32_t> order;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(rx->read(f, milliseconds(1000)), CanStatus::kOk);
    order.push_back(frameId(f));
  }
  EXPECT_EQ(order, (std::vector<uint32_t>{0x7F0, 0x150, 0x300}));
}

// An endpoint that asks for batched delivery gets back-to-back frames several per record, each with the time it
// ended on the bus: exactly the bit-length schedule, never handed out before that time.
TEST(SimBus, BatchedDeliveryCarriesTheBusTimeOfEveryFrame) {
  Bus bus(1e6);
  auto a = bus.connect();
  auto b = bus.connectSim();
  b->setBatchedDelivery(true);
  bus.waitEndpoints(2);
  const Frame f = rmdRequest();
  const int bits = frameBitLength(f, Stuffing::kActual);
  std::vector<Frame> burst(16, f);
  a->writeBatch(burst.data(), burst.size());
  Frame got;
  std::vector<Clock::time_point> ended, received;
  for (int i = 0; i < 16; ++i) {
    ASSERT_EQ(b->read(got, milliseconds(1000)), CanStatus::kOk) << i;
    received.push_back(Clock::now());
    ended.push_back(b->frameTime());
  }
  for (int i = 1; i < 16; ++i)
    EXPECT_NEAR(since(ended[i - 1], ended[i]), bits / 1e6, 1e-6) << i;  // back to back on the bus
  for (int i = 0; i < 16; ++i) EXPECT_GE(received[i], ended[i]) << "handed out before its end on the bus: " << i;
  // 16 frames of 120 us in 1 ms holds: a handful of records, not 16.
  const auto until = Clock::now() + std::chrono::seconds(1);  // the server counts a copy after handing it out
  while (bus.server->stats().deliveries < 16 && Clock::now() < until) std::this_thread::sleep_for(milliseconds(1));
  const auto s = bus.server->stats();
  EXPECT_LE(s.records_sent, 6u);
  EXPECT_EQ(s.deliveries, 16u);
}

// A batched endpoint is not kept waiting when there is nothing to batch: the bus falls idle after each of two
// frames written far apart, and each comes in its own record (well before the 10 ms window would end).
TEST(SimBus, BatchedDeliveryDoesNotHoldFramesOnAnIdleBus) {
  Bus bus(1e6, "", 0.01);
  auto a = bus.connect();
  auto b = bus.connectSim();
  b->setBatchedDelivery(true);
  bus.waitEndpoints(2);
  Frame got;
  for (int i = 0; i < 2; ++i) {
    a->write(rmdRequest());
    ASSERT_EQ(b->read(got, milliseconds(1000)), CanStatus::kOk);
    std::this_thread::sleep_for(milliseconds(30));
  }
  EXPECT_EQ(bus.server->stats().records_sent, 2u);
}

// The real-time figures: each window holds what happened since the previous one.
TEST(SimBus, RealtimeWindowsCountTheDeliveries) {
  Bus bus(1e6);
  auto a = bus.connect();
  auto b = bus.connect();
  bus.waitEndpoints(2);
  bus.server->takeRealtimeWindow();
  Frame got;
  for (int i = 0; i < 5; ++i) {
    a->write(rmdRequest());
    ASSERT_EQ(b->read(got, milliseconds(1000)), CanStatus::kOk);
  }
  const auto until = Clock::now() + std::chrono::seconds(1);
  while (bus.server->stats().deliveries < 5 && Clock::now() < until) std::this_thread::sleep_for(milliseconds(1));
  const auto w = bus.server->takeRealtimeWindow();
  EXPECT_EQ(w.events, 5u);
  EXPECT_EQ(w.lateness.count(), 5u);
  EXPECT_GT(w.seconds, 0.0);
  EXPECT_EQ(bus.server->takeRealtimeWindow().events, 0u);
  EXPECT_EQ(bus.server->stats().realtime.events, 5u);
}

// A record the protocol does not know (a batch whose size does not match its count) drops the endpoint.
TEST(SimBus, AMalformedBatchRecordDropsTheEndpoint) {
  Bus bus;
  const std::string path = bus.server->uri().substr(std::string("sim://").size());
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET, 0);
  struct sockaddr_un addr;
  const socklen_t len = makeUnixAddress(path, addr);
  ASSERT_EQ(::connect(fd, reinterpret_cast<struct sockaddr*>(&addr), len), 0);
  bus.waitEndpoints(1);
  char rec[simBatchRecordSize(2)] = {};
  SimBatchHeader h;
  h.count = 3;  // but only two frames follow
  std::memcpy(rec, &h, sizeof h);
  ASSERT_EQ(::send(fd, rec, sizeof rec, 0), static_cast<ssize_t>(sizeof rec));
  char buf[16];
  EXPECT_EQ(::recv(fd, buf, sizeof buf, 0), 0);  // closed by the server
  ::close(fd);
  EXPECT_GE(bus.server->stats().rejected, 1u);
}

TEST(SimBus, RejectsBadOptions) {
  SimBusOptions o;
  o.socket_path = uniqueSocket();
  o.bitrate = 0;
  EXPECT_THROW(SimBusServer{o}, std::invalid_argument);
  o.bitrate = 1e6;
  o.socketcand_address = "localhost";
  EXPECT_THROW(SimBusServer{o}, std::invalid_argument);
  o.socketcand_address = "not-an-ip:1234";
  EXPECT_THROW(SimBusServer{o}, std::invalid_argument);
  o.socketcand_address = "";
  o.batch_window = 0.5;
  EXPECT_THROW(SimBusServer{o}, std::invalid_argument);
}

TEST(SimBus, SocketcandAddressErrorsSayWhatIsWrong) {
  using snake_sim::can::parseSocketcandAddress;
  EXPECT_EQ(parseSocketcandAddress("127.0.0.1:29536"), (std::pair<std::string, uint16_t>{"127.0.0.1", 29536}));
  EXPECT_EQ(parseSocketcandAddress("0.0.0.0:0").second, 0);
  auto why = [](const std::string& a) {
    try {
      parseSocketcandAddress(a);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(why("127.0.0.1:abc"), "'127.0.0.1:abc': port 'abc' is not an integer in [0, 65535]");
  EXPECT_EQ(why("127.0.0.1:70000"), "'127.0.0.1:70000': port '70000' is not an integer in [0, 65535]");
  EXPECT_EQ(why("127.0.0.1:"), "'127.0.0.1:': port '' is not an integer in [0, 65535]");
  EXPECT_EQ(why("localhost"), "'localhost' is not IPV4-ADDRESS:PORT");
  EXPECT_EQ(why("host:80"), "'host:80': 'host' is not a dotted IPv4 address");
}
