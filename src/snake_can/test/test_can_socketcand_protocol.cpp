// socketcand raw-mode message codec.
#include <snake_can/socketcand.h>

#include <gtest/gtest.h>

using namespace snake_can;
using namespace snake_can::socketcand;

TEST(Socketcand, FormatsSendAndFrame) {
  EXPECT_EQ(formatSend(makeFrame(0x141, {0xA4, 0x00, 0x32})), "< send 141 3 A4 00 32 >");
  EXPECT_EQ(formatSend(makeFrame(0x1ABCDEF, {}, true)), "< send 01ABCDEF 0 >");
  EXPECT_EQ(formatFrame(makeFrame(0x7, {0x11, 0x22}), 1700000000.000123), "< frame 007 1700000000.000123 1122 >");
  EXPECT_THROW(formatSend(makeBusOffFrame()), CanError);
}

TEST(Socketcand, TakesMessagesFromAStream) {
  std::string buf = "< hi >< ok >  < frame 141 1.5 A4003200 ><  send 12";
  auto m = takeMessage(buf);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->command, "hi");
  m = takeMessage(buf);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->command, "ok");
  m = takeMessage(buf);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->command, "frame");
  ASSERT_EQ(m->args.size(), 3u);
  const Frame f = parseFrame(*m, false);
  EXPECT_TRUE(sameFrame(f, makeFrame(0x141, {0xA4, 0x00, 0x32, 0x00})));
  EXPECT_FALSE(takeMessage(buf));  // "<  send 12" is incomplete and kept
  buf += "3 2 1 ff >";
  m = takeMessage(buf);
  ASSERT_TRUE(m);
  EXPECT_TRUE(sameFrame(parseFrame(*m, true), makeFrame(0x123, {0x01, 0xFF})));
  EXPECT_TRUE(buf.empty());
}

TEST(Socketcand, RoundTripsFramesBothWays) {
  for (const Frame& f : {makeFrame(0x000, {}), makeFrame(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8}),
                         makeFrame(0x1FFFFFFF, {0xAB}, true), makeFrame(0x120, {1, 0, 0, 0, 0, 0, 0, 9})}) {
    std::string a = formatSend(f);
    EXPECT_TRUE(sameFrame(parseFrame(*takeMessage(a), true), f)) << toString(f);
    std::string b = formatFrame(f, 12.25);
    EXPECT_TRUE(sameFrame(parseFrame(*takeMessage(b), false), f)) << toString(f);
  }
  std::string err = formatFrame(makeBusOffFrame(), 1.0);
  EXPECT_TRUE(decodeErrorFrame(parseFrame(*takeMessage(err), false)).bus_off);
}

TEST(Socketcand, RejectsMalformed) {
  std::string garbage = "hello < hi >";
  EXPECT_THROW(takeMessage(garbage), CanError);
  std::string endless = "<" + std::string(2000, 'x');
  EXPECT_THROW(takeMessage(endless), CanError);
  auto parse = [](const std::string& text, bool send) {
    std::string b = text;
    return parseFrame(*takeMessage(b), send);
  };
  EXPECT_THROW(parse("< send 141 2 01 >", true), CanError);  // DLC 2, one byte
  EXPECT_THROW(parse("< send 141 9 1 2 3 4 5 6 7 8 9 >", true), CanError);
  EXPECT_THROW(parse("< send 800 0 >", true), CanError);       // 11-bit id out of range
  EXPECT_THROW(parse("< send 3FFFFFFF 0 >", true), CanError);  // 29-bit id out of range
  EXPECT_THROW(parse("< send 1G1 0 >", true), CanError);
  EXPECT_THROW(parse("< send 141 1 100 >", true), CanError);      // byte > 0xFF
  EXPECT_THROW(parse("< frame 141 1.0 ABC >", false), CanError);  // odd hex digits
  EXPECT_THROW(parse("< frame 141 >", false), CanError);
}
