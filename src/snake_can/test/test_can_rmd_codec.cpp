// RMD-L V1.61 codec: byte layouts, round trips of every command, and rejection of malformed frames.
#include <snake_can/rmd.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace snake_can;
using namespace snake_can::rmd;

namespace {

constexpr double kDeg = M_PI / 180.0;

Frame frame(uint32_t id, std::initializer_list<uint8_t> bytes) { return makeFrame(id, bytes); }

const Command kSimpleCommands[] = {Command::kWriteZeroToRom, Command::kMotorOff,           Command::kMotorStop,
                                   Command::kMotorRun,       Command::kReadMultiTurnAngle, Command::kReadStatus1,
                                   Command::kClearErrors,    Command::kReadStatus2};

}  // namespace

TEST(RmdCodec, PositionAbsoluteLayout) {
  // 100.00 deg = 10000 = 0x2710 at 0.01 deg/LSB; 50 dps = 0x0032.
  const Frame f = encodeRequest(positionAbsolute(1, 100.0 * kDeg, 50.0 * kDeg));
  EXPECT_EQ(toString(f), "141#A400320010270000");
  const Frame g = encodeRequest(positionAbsolute(32, -1.0 * kDeg, 720.0 * kDeg));
  EXPECT_EQ(toString(g), "160#A400D0029CFFFFFF");  // -100 = 0xFFFFFF9C, 720 = 0x02D0
}

TEST(RmdCodec, OtherRequestLayouts) {
  EXPECT_EQ(toString(encodeRequest(positionIncrement(3, -0.5 * kDeg, 10.0 * kDeg))), "143#A8000A00CEFFFFFF");
  EXPECT_EQ(toString(encodeRequest(speedControl(2, 360.0 * kDeg))), "142#A2000000A08C0000");  // 36000 = 0x8CA0
}

TEST(RmdCodec, SimpleRequestsAreCommandByteOnly) {
  for (Command c : kSimpleCommands) {
    const Frame f = encodeRequest(simpleRequest(5, c));
    EXPECT_EQ(f.can_id, 0x145u);
    EXPECT_EQ(f.can_dlc, 8);
    EXPECT_EQ(f.data[0], static_cast<uint8_t>(c));
    for (int i = 1; i < 8; ++i) EXPECT_EQ(f.data[i], 0) << toString(c);
  }
  EXPECT_THROW(encodeRequest(simpleRequest(1, Command::kPositionAbsolute)), std::invalid_argument);
}

TEST(RmdCodec, EveryRequestRoundTrips) {
  std::vector<Request> requests;
  for (Command c : kSimpleCommands) requests.push_back(simpleRequest(7, c));
  requests.push_back(positionAbsolute(1, 1234.56 * kDeg, 50.0 * kDeg));
  requests.push_back(positionAbsolute(24, -20000.0 * kDeg, 0.0));
  requests.push_back(positionIncrement(25, 12.34 * kDeg, 65535.0 * kDeg));
  requests.push_back(speedControl(32, -123.45 * kDeg));
  for (const Request& r : requests) {
    const Frame f = encodeRequest(r);
    const auto d = decodeRequest(f);
    ASSERT_TRUE(d.ok()) << d.reason();
    EXPECT_EQ(d.value().motor_id, r.motor_id);
    EXPECT_EQ(d.value().command(), r.command());
    EXPECT_TRUE(sameFrame(encodeRequest(d.value()), f)) << toString(f);
  }
  const auto p = decodeRequest(encodeRequest(positionAbsolute(1, 1234.56 * kDeg, 50.0 * kDeg)));
  EXPECT_NEAR(std::get<PositionAbsolute>(p.value().body).angle_rad, 1234.56 * kDeg, 1e-9);
  EXPECT_NEAR(std::get<PositionAbsolute>(p.value().body).max_speed_rad_s, 50.0 * kDeg, 1e-9);
  const auto s = decodeRequest(encodeRequest(speedControl(32, -123.45 * kDeg)));
  EXPECT_NEAR(std::get<SpeedControl>(s.value().body).speed_rad_s, -123.45 * kDeg, 1e-9);
}

TEST(RmdCodec, EncodeRejectsValuesOutsideTheirField) {
  EXPECT_THROW(encodeRequest(simpleRequest(0, Command::kMotorRun)), std::out_of_range);
  EXPECT_THROW(encodeRequest(simpleRequest(33, Command::kMotorRun)), std::out_of_range);
  EXPECT_THROW(encodeRequest(positionAbsolute(1, 0.0, -1.0 * kDeg)), std::out_of_range);
  EXPECT_THROW(encodeRequest(positionAbsolute(1, 0.0, 65536.0 * kDeg)), std::out_of_range);
  EXPECT_THROW(encodeRequest(positionAbsolute(1, 3e7 * kDeg, 1.0)), std::out_of_range);
  EXPECT_THROW(encodeRequest(positionAbsolute(1, NAN, 1.0)), std::out_of_range);
  Reply r{1, Status2{Command::kReadStatus2, 20.0, 33.5, 0.0, 0}};
  EXPECT_THROW(encodeReply(r), std::out_of_range);
  r.body = Status2{Command::kReadStatus2, 200.0, 0.0, 0.0, 0};
  EXPECT_THROW(encodeReply(r), std::out_of_range);
  r.body = Status2{Command::kReadStatus1, 20.0, 0.0, 0.0, 0};  // status 2 cannot answer 0x9A
  EXPECT_THROW(encodeReply(r), std::invalid_argument);
  r.body = Echo{Command::kReadStatus2};
  EXPECT_THROW(encodeReply(r), std::invalid_argument);
}

TEST(RmdCodec, Status2Layout) {
  // 9C | temp 50 | iq 0x0400 = 1024 -> 16.5 A | speed 0xFFF6 = -10 dps | encoder 0x2000 = 8192
  const auto d = decodeReply(frame(0x141, {0x9C, 0x32, 0x00, 0x04, 0xF6, 0xFF, 0x00, 0x20}));
  ASSERT_TRUE(d.ok()) << d.reason();
  const auto& s = std::get<Status2>(d.value().body);
  EXPECT_EQ(s.command, Command::kReadStatus2);
  EXPECT_DOUBLE_EQ(s.temperature_c, 50.0);
  EXPECT_DOUBLE_EQ(s.current_a, 16.5);
  EXPECT_NEAR(s.speed_rad_s, -10.0 * kDeg, 1e-12);
  EXPECT_EQ(s.encoder, 8192);
  // Negative temperature and the full current range.
  const auto e = decodeReply(frame(0x141, {0xA4, 0xF6, 0x00, 0xF8, 0, 0, 0xFF, 0x3F}));
  ASSERT_TRUE(e.ok()) << e.reason();
  EXPECT_DOUBLE_EQ(std::get<Status2>(e.value().body).temperature_c, -10.0);
  EXPECT_DOUBLE_EQ(std::get<Status2>(e.value().body).current_a, -33.0);
  EXPECT_EQ(std::get<Status2>(e.value().body).encoder, 16383);
}

TEST(RmdCodec, Status1Layout) {
  // 9A | temp 45 | -- | voltage 0x00F0 = 240 -> 24.0 V | -- -- | error state 0x09 (low voltage + over temperature)
  const auto d = decodeReply(frame(0x142, {0x9A, 0x2D, 0x00, 0xF0, 0x00, 0x00, 0x00, 0x09}));
  ASSERT_TRUE(d.ok()) << d.reason();
  const auto& s = std::get<Status1>(d.value().body);
  EXPECT_EQ(d.value().motor_id, 2);
  EXPECT_DOUBLE_EQ(s.temperature_c, 45.0);
  EXPECT_NEAR(s.voltage_v, 24.0, 1e-12);
  EXPECT_TRUE(s.lowVoltage());
  EXPECT_TRUE(s.overTemperature());
  EXPECT_FALSE(s.encoderError());
}

TEST(RmdCodec, MultiTurnAngleIsSignExtendedSevenBytes) {
  // -360.00 deg = -36000 = 0x...FF7160 in 7 bytes.
  const auto d = decodeReply(frame(0x141, {0x92, 0x60, 0x73, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
  ASSERT_TRUE(d.ok()) << d.reason();
  EXPECT_NEAR(std::get<MultiTurnAngle>(d.value().body).angle_rad, -36000 * 0.01 * kDeg, 1e-12);
  const Frame big = encodeReply(Reply{1, MultiTurnAngle{1e12 * kDeg}});  // 1e14 LSB needs more than 32 bits
  const auto back = decodeReply(big);
  ASSERT_TRUE(back.ok());
  EXPECT_NEAR(std::get<MultiTurnAngle>(back.value().body).angle_rad, 1e12 * kDeg, 1e-3);
  EXPECT_THROW(encodeReply(Reply{1, MultiTurnAngle{4e15 * kDeg}}), std::out_of_range);
}

TEST(RmdCodec, EveryReplyRoundTrips) {
  std::vector<Reply> replies = {
      {1, Echo{Command::kMotorOff}},
      {2, Echo{Command::kMotorStop}},
      {3, Echo{Command::kMotorRun}},
      {4, Status1{Command::kReadStatus1, 31.0, 24.3, kErrorOverTemperature}},
      {5, Status1{Command::kClearErrors, -5.0, 12.0, 0}},
      {6, Status2{Command::kReadStatus2, 40.0, 33.0 * 100 / 2048, 720.0 * kDeg, 100}},
      {7, Status2{Command::kSpeedControl, 41.0, -33.0, -1.0 * kDeg, 16383}},
      {8, Status2{Command::kPositionAbsolute, 42.0, 0.0, 50.0 * kDeg, 0}},
      {9, Status2{Command::kPositionIncrement, 43.0, 1.5, 0.0, 4096}},
      {10, MultiTurnAngle{-12345.67 * kDeg}},
      {32, ZeroWritten{12345}},
  };
  for (const Reply& r : replies) {
    const Frame f = encodeReply(r);
    const auto d = decodeReply(f);
    ASSERT_TRUE(d.ok()) << d.reason();
    EXPECT_EQ(d.value().motor_id, r.motor_id);
    EXPECT_EQ(d.value().command(), r.command());
    EXPECT_EQ(d.value().body.index(), r.body.index());
    EXPECT_TRUE(sameFrame(encodeReply(d.value()), f)) << toString(f);
  }
}

TEST(RmdCodec, MalformedFramesAreRejectedWithAReason) {
  struct Case {
    Frame f;
    DecodeError error;
  };
  Frame remote = frame(0x141, {0x9C, 0, 0, 0, 0, 0, 0, 0});
  remote.can_id |= CAN_RTR_FLAG;
  const std::vector<Case> cases = {
      {frame(0x141, {0x9C, 0, 0, 0, 0, 0, 0}), DecodeError::kWrongLength},        // DLC 7
      {frame(0x141, {}), DecodeError::kWrongLength},                              // DLC 0
      {frame(0x141, {0x55, 0, 0, 0, 0, 0, 0, 0}), DecodeError::kUnknownCommand},  // no such command
      {frame(0x141, {0x9D, 0, 0, 0, 0, 0, 0, 0}), DecodeError::kUnknownCommand},  // status 3: not implemented
      {frame(0x140, {0x9C, 0, 0, 0, 0, 0, 0, 0}), DecodeError::kNotOurs},         // motor id 0
      {frame(0x161, {0x9C, 0, 0, 0, 0, 0, 0, 0}), DecodeError::kNotOurs},         // motor id 33
      {frame(0x241, {0x9C, 0, 0, 0, 0, 0, 0, 0}), DecodeError::kNotOurs},         // V3 reply id
      {makeFrame(0x141, {0x9C, 0, 0, 0, 0, 0, 0, 0}, true), DecodeError::kWrongFormat},
      {remote, DecodeError::kWrongFormat},
      {makeBusOffFrame(), DecodeError::kWrongFormat},
  };
  for (const Case& c : cases) {
    const auto req = decodeRequest(c.f);
    const auto rep = decodeReply(c.f);
    EXPECT_FALSE(req.ok()) << toString(c.f);
    EXPECT_FALSE(rep.ok()) << toString(c.f);
    EXPECT_EQ(req.error(), c.error) << toString(c.f) << ": " << req.reason();
    EXPECT_EQ(rep.error(), c.error) << toString(c.f) << ": " << rep.reason();
    EXPECT_FALSE(rep.reason().empty());
    EXPECT_THROW(rep.value(), std::logic_error);
  }
  // Field values the firmware cannot send.
  const auto iq = decodeReply(frame(0x141, {0x9C, 0, 0xB8, 0x0B, 0, 0, 0, 0}));  // iq 3000
  EXPECT_EQ(iq.error(), DecodeError::kBadValue) << iq.reason();
  const auto enc = decodeReply(frame(0x141, {0xA4, 0, 0, 0, 0, 0, 0x20, 0x4E}));  // encoder 20000
  EXPECT_EQ(enc.error(), DecodeError::kBadValue) << enc.reason();
  const auto zero = decodeReply(frame(0x141, {0x19, 0, 0, 0, 0, 0, 0xFF, 0xFF}));
  EXPECT_EQ(zero.error(), DecodeError::kBadValue) << zero.reason();
}

TEST(RmdCodec, RepliesToCommandsNotSentAreRejected) {
  const Request sent = positionAbsolute(3, 10.0 * kDeg, 50.0 * kDeg);
  const Frame good = encodeReply(Reply{3, Status2{Command::kPositionAbsolute, 30, 1.0, 0.5, 10}});
  EXPECT_TRUE(decodeReplyTo(good, sent).ok());
  const Frame other_cmd = encodeReply(Reply{3, Status2{Command::kReadStatus2, 30, 1.0, 0.5, 10}});
  EXPECT_EQ(decodeReplyTo(other_cmd, sent).error(), DecodeError::kUnexpectedReply);
  const Frame other_motor = encodeReply(Reply{4, Status2{Command::kPositionAbsolute, 30, 1.0, 0.5, 10}});
  EXPECT_EQ(decodeReplyTo(other_motor, sent).error(), DecodeError::kUnexpectedReply);
  EXPECT_EQ(decodeReplyTo(frame(0x143, {0xA4, 0, 0, 0}), sent).error(), DecodeError::kWrongLength);
}

TEST(RmdCodec, ReplyMatcherPairsInOrderAndCountsLoss) {
  ReplyMatcher m;
  const Frame status = encodeReply(Reply{1, Status2{Command::kReadStatus2, 30, 0, 0, 0}});
  EXPECT_EQ(m.match(status).error(), DecodeError::kUnexpectedReply);  // nothing sent yet
  m.sent(simpleRequest(1, Command::kReadStatus1));
  m.sent(simpleRequest(1, Command::kReadStatus2));
  m.sent(simpleRequest(1, Command::kReadMultiTurnAngle));
  EXPECT_EQ(m.outstanding(1), 3u);
  EXPECT_TRUE(m.match(status).ok());  // answers the second: the first went unanswered
  EXPECT_EQ(m.lost(), 1u);
  EXPECT_EQ(m.outstanding(1), 1u);
  EXPECT_EQ(m.match(status).error(), DecodeError::kUnexpectedReply);  // answered already
  EXPECT_TRUE(m.match(encodeReply(Reply{1, MultiTurnAngle{0.0}})).ok());
  EXPECT_EQ(m.outstanding(1), 0u);
  m.sent(simpleRequest(2, Command::kMotorRun));
  m.clear(2);
  EXPECT_EQ(m.match(encodeReply(Reply{2, Echo{Command::kMotorRun}})).error(), DecodeError::kUnexpectedReply);
}

TEST(RmdCodec, ErrorFlagsAreDescribedForMessages) {
  EXPECT_EQ(describeErrorFlags(0), "0x0");
  EXPECT_EQ(describeErrorFlags(kErrorOverTemperature), "0x8 (over-temperature)");
  EXPECT_EQ(describeErrorFlags(kErrorLowVoltage | kErrorOverTemperature | kErrorEncoder),
            "0x89 (low voltage, over-temperature, encoder)");
  EXPECT_EQ(describeErrorFlags(0x02), "0x2");  // a bit the codec does not name: the value alone
}
