// Frame helpers, filters, URIs and the factory.
#include <snake_can/can_bus.h>
#include <snake_can/frame_socket_bus.h>

#include <gtest/gtest.h>

using namespace snake_can;

TEST(Frame, MakeAndPrint) {
  const Frame f = makeFrame(0x141, {0xA4, 0x00, 0x32});
  EXPECT_EQ(frameId(f), 0x141u);
  EXPECT_EQ(f.can_dlc, 3);
  EXPECT_EQ(toString(f), "141#A40032");
  EXPECT_EQ(toString(makeFrame(0x1ABCDEF, {}, true)), "01ABCDEF#");
  EXPECT_THROW(makeFrame(0x800, {}), CanError);
  EXPECT_THROW(makeFrame(0x20000000, {}, true), CanError);
  EXPECT_THROW(makeFrame(0x1, {1, 2, 3, 4, 5, 6, 7, 8, 9}), CanError);
  EXPECT_TRUE(sameFrame(f, makeFrame(0x141, {0xA4, 0x00, 0x32})));
  EXPECT_FALSE(sameFrame(f, makeFrame(0x141, {0xA4, 0x00, 0x33})));
}

TEST(Frame, ErrorFrames) {
  const auto off = decodeErrorFrame(makeBusOffFrame());
  EXPECT_TRUE(off.bus_off);
  EXPECT_FALSE(off.restarted);
  EXPECT_EQ(off.describe(), "bus-off");
  const auto again = decodeErrorFrame(makeBusOffFrame(true));
  EXPECT_TRUE(again.restarted);
  EXPECT_FALSE(again.bus_off);
  EXPECT_FALSE(decodeErrorFrame(makeFrame(0x141, {})).bus_off);
}

TEST(Frame, FilterSemanticsMatchCanRaw) {
  FrameFilter filter;
  EXPECT_TRUE(filter.accepts(makeFrame(0x123, {})));  // default: everything
  filter.set({{0x140, 0x7E0}});                       // 0x140..0x15F
  EXPECT_TRUE(filter.accepts(makeFrame(0x141, {})));
  EXPECT_TRUE(filter.accepts(makeFrame(0x15F, {})));
  EXPECT_FALSE(filter.accepts(makeFrame(0x160, {})));
  filter.set({{0x141 | CAN_INV_FILTER, CAN_SFF_MASK}});  // everything but 0x141
  EXPECT_FALSE(filter.accepts(makeFrame(0x141, {})));
  EXPECT_TRUE(filter.accepts(makeFrame(0x142, {})));
  filter.set({});
  EXPECT_FALSE(filter.accepts(makeFrame(0x142, {})));
  // The EFF flag is part of can_id: a 29-bit frame does not match an 11-bit filter with the flag in the mask.
  filter.set({{0x141, CAN_SFF_MASK | CAN_EFF_FLAG}});
  EXPECT_FALSE(filter.accepts(makeFrame(0x141, {}, true)));
}

TEST(Uri, ParsesEveryScheme) {
  auto u = parseCanUri("socketcan://can0");
  EXPECT_EQ(u.scheme, CanUri::Scheme::kSocketCan);
  EXPECT_EQ(u.interface, "can0");
  u = parseCanUri("sim:///tmp/snake_can.sock");
  EXPECT_EQ(u.scheme, CanUri::Scheme::kSim);
  EXPECT_EQ(u.path, "/tmp/snake_can.sock");
  u = parseCanUri("sim://@bus");
  EXPECT_EQ(u.path, "@bus");
  u = parseCanUri("socketcand://127.0.0.1:29536/can0");
  EXPECT_EQ(u.scheme, CanUri::Scheme::kSocketcand);
  EXPECT_EQ(u.host, "127.0.0.1");
  EXPECT_EQ(u.port, 29536);
  EXPECT_EQ(u.channel, "can0");
}

TEST(Uri, RejectsMalformed) {
  for (const char* bad : {"can0", "tcp://x", "socketcan://", "socketcan://a/b", "sim://", "socketcand://host/can0",
                          "socketcand://host:0/can0", "socketcand://host:99999/can0", "socketcand://host:12x/can0",
                          "socketcand://host:123/"}) {
    try {
      parseCanUri(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const CanError& e) {
      EXPECT_EQ(e.status(), CanStatus::kInvalidArgument) << bad;
    }
  }
}

TEST(Uri, OpeningAnAbsentSimBusFails) {
  try {
    openCanBus("sim://@snake_can_test_nobody_listens_here");
    FAIL() << "connected to nothing";
  } catch (const CanError& e) {
    EXPECT_EQ(e.status(), CanStatus::kIoError);
    EXPECT_NE(std::string(e.what()).find("no simulated CAN bus"), std::string::npos) << e.what();
  }
}

TEST(Uri, OpeningAnAbsentSocketcandFails) {
  try {
    openCanBus("socketcand://127.0.0.1:1/can0");  // port 1: nothing listens
    FAIL() << "connected to nothing";
  } catch (const CanError& e) {
    EXPECT_EQ(e.status(), CanStatus::kIoError) << e.what();
  }
}
