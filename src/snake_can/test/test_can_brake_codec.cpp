// Brake controller codec (0x120 command / 0x121 status).
#include <snake_can/brake.h>

#include <gtest/gtest.h>

using namespace snake_can;
using namespace snake_can::brake;

TEST(BrakeCodec, Layout) {
  // Engage the brakes of motors 1, 2 and 25, release the rest; sequence 7.
  const Request r{Command::kSet, bit(1) | bit(2) | bit(25), 7};
  EXPECT_EQ(toString(encodeRequest(r)), "120#0103000001000007");
  const Status s{Command::kSet, kAllBrakes, kFlagInTransition, 7};
  EXPECT_EQ(toString(encodeStatus(s)), "121#01FFFFFF01010007");
}

TEST(BrakeCodec, RoundTrips) {
  for (uint32_t mask : {0u, kAllBrakes, bit(13), bit(1) | bit(24)}) {
    const Request r{Command::kSet, mask, static_cast<uint8_t>(mask & 0xFF)};
    const auto d = decodeRequest(encodeRequest(r));
    ASSERT_TRUE(d.ok()) << d.reason();
    EXPECT_EQ(d.value().engage_mask, mask);
    EXPECT_EQ(d.value().sequence, r.sequence);
    const Status s{Command::kRead, mask, kFlagSupplyFault, 200};
    const auto e = decodeStatus(encodeStatus(s));
    ASSERT_TRUE(e.ok()) << e.reason();
    EXPECT_EQ(e.value().holding_mask, mask);
    EXPECT_TRUE(e.value().supplyFault());
    EXPECT_FALSE(e.value().inTransition());
  }
  const auto read = decodeRequest(encodeRequest(Request{Command::kRead, 0, 1}));
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(read.value().command, Command::kRead);
}

TEST(BrakeCodec, RejectsMalformed) {
  EXPECT_THROW(bit(0), std::out_of_range);
  EXPECT_THROW(bit(26), std::out_of_range);
  EXPECT_THROW(encodeRequest(Request{Command::kSet, 1u << 25, 0}), std::out_of_range);
  EXPECT_THROW(encodeRequest(Request{Command::kRead, 1, 0}), std::out_of_range);
  EXPECT_EQ(decodeRequest(makeFrame(0x120, {1, 0, 0, 0, 0, 0, 0})).error(), DecodeError::kWrongLength);
  EXPECT_EQ(decodeRequest(makeFrame(0x120, {9, 0, 0, 0, 0, 0, 0, 0})).error(), DecodeError::kUnknownCommand);
  EXPECT_EQ(decodeRequest(makeFrame(0x121, {1, 0, 0, 0, 0, 0, 0, 0})).error(), DecodeError::kNotOurs);
  EXPECT_EQ(decodeRequest(makeFrame(0x120, {1, 0, 0, 0, 2, 0, 0, 0})).error(), DecodeError::kBadValue);  // bit 25
  EXPECT_EQ(decodeRequest(makeFrame(0x120, {2, 1, 0, 0, 0, 0, 0, 0})).error(), DecodeError::kBadValue);
  EXPECT_EQ(decodeStatus(makeFrame(0x121, {1, 0, 0, 0, 0, 0x80, 0, 0})).error(), DecodeError::kBadValue);
  EXPECT_EQ(decodeStatus(makeFrame(0x120u << 18, {1, 0, 0, 0, 0, 0, 0, 0}, true)).error(), DecodeError::kWrongFormat);
  const Request sent{Command::kSet, 0, 4};
  EXPECT_TRUE(decodeStatusTo(encodeStatus(Status{Command::kSet, 0, 0, 4}), sent).ok());
  EXPECT_EQ(decodeStatusTo(encodeStatus(Status{Command::kSet, 0, 0, 5}), sent).error(), DecodeError::kUnexpectedReply);
  EXPECT_EQ(decodeStatusTo(encodeStatus(Status{Command::kRead, 0, 0, 4}), sent).error(), DecodeError::kUnexpectedReply);
}
