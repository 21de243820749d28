/**
 * @file test_instrument_protocol.cpp
 * @brief Instrument protocol codec: round trips of every message, every limit, truncated / oversized / garbage
 *        input through the typed decoders and the stream parser.
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "snake_ut/errors.h"
#include "snake_ut/instrument_protocol.h"

using namespace snake_ut;

namespace {

std::vector<std::uint8_t> bytesOf(const std::string& s) { return std::vector<std::uint8_t>(s.begin(), s.end()); }

/** @brief Runs @p f and returns the error code of the InstrumentError(kProtocol) it must throw. */
template <typename F>
ProtocolErrorCode protocolError(F f) {
  try {
    f();
  } catch (const InstrumentError& e) {
    EXPECT_EQ(e.kind(), InstrumentErrorKind::kProtocol) << e.what();
    return e.remoteCode();
  }
  ADD_FAILURE() << "no InstrumentError";
  return ProtocolErrorCode::kNone;
}

FmcFrameMessage smallFrame(int n_tx, int n_rx, int n_t) {
  FmcFrameMessage m;
  m.frame_index = 42;
  m.instrument_time = 12.5;
  m.fmc = FmcData(n_tx, n_rx, n_t, 60e6, 1e-6, SampleFormat::kInt16, 1.0 / 2048);
  std::int16_t* s = m.fmc.int16Data();
  const std::size_t count = static_cast<std::size_t>(n_tx) * n_rx * n_t;
  for (std::size_t i = 0; i < count; ++i) s[i] = static_cast<std::int16_t>((i * 7919) % 65536 - 32768);
  return m;
}

/** @brief Every strict prefix of @p payload must be refused as malformed by @p decode. */
template <typename D>
void expectPrefixesRefused(const std::vector<std::uint8_t>& payload, D decode) {
  for (std::size_t n = 0; n < payload.size(); ++n) {
    const std::vector<std::uint8_t> cut(payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_EQ(protocolError([&] { decode(cut); }), ProtocolErrorCode::kMalformed) << "prefix " << n;
  }
  std::vector<std::uint8_t> longer = payload;
  longer.push_back(0);
  EXPECT_EQ(protocolError([&] { decode(longer); }), ProtocolErrorCode::kMalformed) << "one extra byte";
}

}  // namespace

TEST(InstrumentProtocol, Crc32KnownVector) {
  const auto v = bytesOf("123456789");
  EXPECT_EQ(crc32(v.data(), v.size()), 0xCBF43926u);
  EXPECT_EQ(crc32(nullptr, 0), 0u);
}

TEST(InstrumentProtocol, Crc32MatchesBitwiseReference) {
  auto reference = [](const std::vector<std::uint8_t>& d) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::uint8_t b : d) {
      c ^= b;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xFFFFFFFFu;
  };
  std::vector<std::uint8_t> d;
  for (std::size_t n = 0; n < 100; ++n) {  // every alignment of the 8-byte blocks and their tail
    EXPECT_EQ(crc32(d.data(), d.size()), reference(d)) << n << " bytes";
    d.push_back(static_cast<std::uint8_t>(n * 37 + 11));
  }
}

TEST(InstrumentProtocol, HeaderLayoutIsLittleEndian) {
  const auto bytes = encodeMessage(MessageType::kConfigure, 0x01020304u, {0xAA, 0xBB});
  ASSERT_EQ(bytes.size(), kInstrumentHeaderSize + 2);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "SNUT");
  EXPECT_EQ(bytes[4], 2);  // version 2 (session lifetime: idle_timeout, taken_over)
  EXPECT_EQ(bytes[5], 0);
  EXPECT_EQ(bytes[6], 0x10);  // type configure
  EXPECT_EQ(bytes[7], 0x00);
  EXPECT_EQ(bytes[8], 0x04);  // request id, low byte first
  EXPECT_EQ(bytes[11], 0x01);
  EXPECT_EQ(bytes[12], 2);  // payload length
  std::uint32_t magic;
  std::uint16_t raw_type;
  const MessageHeader h = decodeHeader(bytes.data(), &magic, &raw_type);
  EXPECT_EQ(magic, kInstrumentMagic);
  EXPECT_EQ(raw_type, 0x10);
  EXPECT_EQ(h.request_id, 0x01020304u);
  EXPECT_EQ(h.payload_length, 2u);
  EXPECT_EQ(h.payload_crc, crc32(bytes.data() + kInstrumentHeaderSize, 2));
}

TEST(InstrumentProtocol, HelloInfoRoundTrip) {
  HelloRequest hello{1, "ut_imaging"};
  const HelloRequest h = decodeHello(encodeHello(hello));
  EXPECT_EQ(h.protocol_version, 1);
  EXPECT_EQ(h.client_name, "ut_imaging");
  InstrumentInfo info{"snake_sim FMC emulator", "SIM-0001", "1.2.3", 1, 128, 16384, 100e6, 25e3};
  const InstrumentInfo i = decodeInfo(encodeInfo(info));
  EXPECT_EQ(i.model, info.model);
  EXPECT_EQ(i.serial, info.serial);
  EXPECT_EQ(i.firmware, info.firmware);
  EXPECT_EQ(i.protocol_version, 1);
  EXPECT_EQ(i.max_elements, 128);
  EXPECT_EQ(i.max_samples, 16384u);
  EXPECT_EQ(i.max_sampling_rate, 100e6);
  EXPECT_EQ(i.max_prf, 25e3);
  expectPrefixesRefused(encodeHello(hello), [](const auto& p) { decodeHello(p); });
  expectPrefixesRefused(encodeInfo(info), [](const auto& p) { decodeInfo(p); });
}

TEST(InstrumentProtocol, InfoLimitsChecked) {
  InstrumentInfo info{"m", "s", "f", 1, 129, 2048, 60e6, 25e3};
  EXPECT_EQ(protocolError([&] { decodeInfo(encodeInfo(info)); }), ProtocolErrorCode::kMalformed);
  info.max_elements = 64;
  info.max_samples = kMaxSamplesPerAscan + 1;
  EXPECT_EQ(protocolError([&] { decodeInfo(encodeInfo(info)); }), ProtocolErrorCode::kMalformed);
  info.max_samples = 2048;
  info.max_prf = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(protocolError([&] { decodeInfo(encodeInfo(info)); }), ProtocolErrorCode::kMalformed);
}

TEST(InstrumentProtocol, StringLimits) {
  HelloRequest hello{1, std::string(kMaxNameLength, 'a')};
  EXPECT_EQ(decodeHello(encodeHello(hello)).client_name.size(), kMaxNameLength);
  hello.client_name.push_back('a');
  EXPECT_EQ(protocolError([&] { encodeHello(hello); }), ProtocolErrorCode::kNone);  // refused locally
  // A hand-made hello whose string length is over the limit but fully present.
  std::vector<std::uint8_t> p = {1, 0, static_cast<std::uint8_t>(kMaxNameLength + 1), 0};
  p.insert(p.end(), kMaxNameLength + 1, 'x');
  EXPECT_EQ(protocolError([&] { decodeHello(p); }), ProtocolErrorCode::kMalformed);
  // Error texts are cut to the limit rather than refused.
  const ErrorMessage e = decodeError(encodeError({ProtocolErrorCode::kInternal, std::string(1000, 'e')}));
  EXPECT_EQ(e.text.size(), kMaxTextLength);
  InstrumentStatus s;
  s.state = std::string(kMaxTextLength + 1, 's');
  EXPECT_EQ(protocolError([&] { encodeStatus(s); }), ProtocolErrorCode::kNone);
}

TEST(InstrumentProtocol, ConfigureAckStatusErrorRoundTrip) {
  AcquisitionConfig c;
  c.elements = 32;
  c.samples = 1000;
  c.sampling_rate = 50e6;
  c.start_time = 2e-6;
  c.gain_db = 33.5;
  c.bits = 14;
  c.prf = 10e3;
  const AcquisitionConfig d = decodeConfigure(encodeConfigure(c));
  EXPECT_EQ(d.elements, 32);
  EXPECT_EQ(d.samples, 1000u);
  EXPECT_EQ(d.sampling_rate, 50e6);
  EXPECT_EQ(d.start_time, 2e-6);
  EXPECT_EQ(d.gain_db, 33.5);
  EXPECT_EQ(d.bits, 14);
  EXPECT_EQ(d.prf, 10e3);
  EXPECT_EQ(encodeConfigure(c).size(), 39u);
  expectPrefixesRefused(encodeConfigure(c), [](const auto& p) { decodeConfigure(p); });

  const ConfigureAck a = decodeAck(encodeAck({0.0032, 123456}));
  EXPECT_EQ(a.frame_time, 0.0032);
  EXPECT_EQ(a.frame_bytes, 123456u);
  expectPrefixesRefused(encodeAck({0.0032, 123456}), [](const auto& p) { decodeAck(p); });

  InstrumentStatus s;
  s.frames_sent = 7;
  s.errors = 2;
  s.temperature = 41.25;
  s.configured = true;
  s.state = "configured";
  const InstrumentStatus t = decodeStatus(encodeStatus(s));
  EXPECT_EQ(t.frames_sent, 7u);
  EXPECT_EQ(t.errors, 2u);
  EXPECT_EQ(t.temperature, 41.25);
  EXPECT_TRUE(t.configured);
  EXPECT_EQ(t.state, "configured");
  expectPrefixesRefused(encodeStatus(s), [](const auto& p) { decodeStatus(p); });
  auto bad_bool = encodeStatus(s);
  bad_bool[16] = 2;  // configured must be 0 or 1
  EXPECT_EQ(protocolError([&] { decodeStatus(bad_bool); }), ProtocolErrorCode::kMalformed);

  const ErrorMessage e = decodeError(encodeError({ProtocolErrorCode::kBusy, "busy"}));
  EXPECT_EQ(e.code, ProtocolErrorCode::kBusy);
  EXPECT_EQ(e.text, "busy");
  expectPrefixesRefused(encodeError({ProtocolErrorCode::kBusy, "busy"}), [](const auto& p) { decodeError(p); });
  EXPECT_STREQ(toString(ProtocolErrorCode::kBusy), "busy");
  EXPECT_STREQ(toString(static_cast<ProtocolErrorCode>(999)), "unknown");
  // Version 2: the lifetime rules' codes, the only ones that end a session without a failure.
  EXPECT_STREQ(toString(ProtocolErrorCode::kIdleTimeout), "idle_timeout");
  EXPECT_STREQ(toString(ProtocolErrorCode::kTakenOver), "taken_over");
  EXPECT_EQ(static_cast<int>(ProtocolErrorCode::kIdleTimeout), 13);
  EXPECT_EQ(static_cast<int>(ProtocolErrorCode::kTakenOver), 14);
  for (int code = 0; code <= 14; ++code)
    EXPECT_EQ(endsSession(static_cast<ProtocolErrorCode>(code)), code == 13 || code == 14) << code;
}

TEST(InstrumentProtocol, FmcFrameRoundTrip) {
  const FmcFrameMessage m = smallFrame(3, 5, 7);
  const auto payload = encodeFmcFrame(m);
  EXPECT_EQ(payload.size(), kFmcFrameFixedSize + 2u * 3 * 5 * 7);
  const FmcFrameMessage d = decodeFmcFrame(payload);
  EXPECT_EQ(d.frame_index, 42u);
  EXPECT_EQ(d.instrument_time, 12.5);
  ASSERT_EQ(d.fmc.txCount(), 3);
  ASSERT_EQ(d.fmc.rxCount(), 5);
  ASSERT_EQ(d.fmc.sampleCount(), 7);
  EXPECT_EQ(d.fmc.samplingRate(), 60e6);
  EXPECT_EQ(d.fmc.startTime(), 1e-6);
  EXPECT_EQ(d.fmc.int16Scale(), 1.0 / 2048);
  for (int i = 0; i < 3 * 5 * 7; ++i) ASSERT_EQ(d.fmc.int16Data()[i], m.fmc.int16Data()[i]) << i;
  // Sample byte order: the first sample low byte first.
  const auto v = static_cast<std::uint16_t>(m.fmc.int16Data()[1]);
  EXPECT_EQ(payload[kFmcFrameFixedSize + 2], v & 0xFF);
  EXPECT_EQ(payload[kFmcFrameFixedSize + 3], v >> 8);
  expectPrefixesRefused(encodeFmcFrame(smallFrame(1, 1, 2)), [](const auto& p) { decodeFmcFrame(p); });
}

TEST(InstrumentProtocol, FmcFrameLimits) {
  FmcFrameMessage f;
  f.fmc = FmcData(2, 2, 4, 60e6, 0, SampleFormat::kFloat32);
  EXPECT_EQ(protocolError([&] { encodeFmcFrame(f); }), ProtocolErrorCode::kNone);  // float data cannot be sent
  f.fmc = FmcData(kMaxElements + 1, 1, 4, 60e6, 0, SampleFormat::kInt16);
  EXPECT_EQ(protocolError([&] { encodeFmcFrame(f); }), ProtocolErrorCode::kNone);
  f.fmc = FmcData(1, 1, kMaxSamplesPerAscan + 1, 60e6, 0, SampleFormat::kInt16);
  EXPECT_EQ(protocolError([&] { encodeFmcFrame(f); }), ProtocolErrorCode::kNone);

  const auto good = encodeFmcFrame(smallFrame(2, 2, 4));
  auto patch16 = [&](std::size_t at, std::uint16_t v) {
    auto p = good;
    p[at] = static_cast<std::uint8_t>(v);
    p[at + 1] = static_cast<std::uint8_t>(v >> 8);
    return p;
  };
  EXPECT_EQ(protocolError([&] { decodeFmcFrame(patch16(12, 0)); }), ProtocolErrorCode::kMalformed);    // n_tx 0
  EXPECT_EQ(protocolError([&] { decodeFmcFrame(patch16(12, 129)); }), ProtocolErrorCode::kMalformed);  // n_tx 129
  EXPECT_EQ(protocolError([&] { decodeFmcFrame(patch16(14, 0)); }), ProtocolErrorCode::kMalformed);    // n_rx 0
  EXPECT_EQ(protocolError([&] { decodeFmcFrame(patch16(14, 3)); }), ProtocolErrorCode::kMalformed);  // too few bytes
  // 128 x 128 x 4096 samples: above the frame limit though each count is within its own.
  auto big = patch16(12, 128);
  big[14] = 128;
  big[16] = 0x00;
  big[17] = 0x10;
  EXPECT_EQ(protocolError([&] { decodeFmcFrame(big); }), ProtocolErrorCode::kMalformed);
  auto nan_rate = good;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(nan_rate.data() + 20, &nan, 8);
  EXPECT_EQ(protocolError([&] { decodeFmcFrame(nan_rate); }), ProtocolErrorCode::kMalformed);
  auto zero_scale = good;
  std::memset(zero_scale.data() + 36, 0, 8);
  EXPECT_EQ(protocolError([&] { decodeFmcFrame(zero_scale); }), ProtocolErrorCode::kMalformed);
  auto reserved = good;
  reserved[44] = 1;
  EXPECT_EQ(protocolError([&] { decodeFmcFrame(reserved); }), ProtocolErrorCode::kMalformed);
}

TEST(InstrumentProtocol, PayloadLimits) {
  EXPECT_EQ(maxPayload(MessageType::kFmcFrame), kMaxFramePayload);
  EXPECT_EQ(maxPayload(MessageType::kConfigure), kMaxControlPayload);
  EXPECT_EQ(kMaxFramePayload, kFmcFrameFixedSize + 2 * 128u * 128u * 2048u);
  EXPECT_NO_THROW(encodeMessage(MessageType::kStatus, 1, std::vector<std::uint8_t>(kMaxControlPayload)));
  EXPECT_EQ(protocolError([] {
              encodeMessage(MessageType::kStatus, 1, std::vector<std::uint8_t>(kMaxControlPayload + 1));
            }),
            ProtocolErrorCode::kNone);
  EXPECT_EQ(protocolError([] { expectEmptyPayload({1}, MessageType::kTrigger); }), ProtocolErrorCode::kMalformed);
  EXPECT_NO_THROW(expectEmptyPayload({}, MessageType::kTrigger));
}

TEST(InstrumentProtocol, AcquisitionConfigValidation) {
  EXPECT_NO_THROW(AcquisitionConfig().validate());
  auto key = [](AcquisitionConfig c) {
    try {
      c.validate();
    } catch (const snake_common::OptionsError& e) {
      return e.keyPath();
    }
    return std::string("none");
  };
  AcquisitionConfig c;
  c.elements = 0;
  EXPECT_EQ(key(c), "acquisition.elements");
  c.elements = 129;
  EXPECT_EQ(key(c), "acquisition.elements");
  c = AcquisitionConfig();
  c.samples = 0;
  EXPECT_EQ(key(c), "acquisition.samples");
  c.samples = kMaxSamplesPerAscan + 1;
  EXPECT_EQ(key(c), "acquisition.samples");
  c.elements = 128;
  c.samples = 2049;  // 128^2 x 2049 above the frame limit
  EXPECT_EQ(key(c), "acquisition.samples");
  c.samples = 2048;
  EXPECT_EQ(key(c), "none");
  c = AcquisitionConfig();
  c.sampling_rate = 0;
  EXPECT_EQ(key(c), "acquisition.sampling_rate");
  c.sampling_rate = std::numeric_limits<double>::infinity();
  EXPECT_EQ(key(c), "acquisition.sampling_rate");
  c = AcquisitionConfig();
  c.start_time = -1e-9;
  EXPECT_EQ(key(c), "acquisition.start_time");
  c = AcquisitionConfig();
  c.gain_db = 81;
  EXPECT_EQ(key(c), "acquisition.gain_db");
  c = AcquisitionConfig();
  c.bits = 7;
  EXPECT_EQ(key(c), "acquisition.bits");
  c = AcquisitionConfig();
  c.prf = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(key(c), "acquisition.prf");

  c = AcquisitionConfig();
  EXPECT_DOUBLE_EQ(c.acquisitionTime(), 64 / 25e3);  // 2.56 ms
  EXPECT_EQ(c.frameMessageBytes(), 20u + 48u + 2u * 64 * 64 * 2048);
  InstrumentInfo info{"m", "s", "f", 1, 32, 4096, 100e6, 50e3};
  try {
    c.checkAgainst(info);
    ADD_FAILURE() << "64 elements accepted by a 32-channel instrument";
  } catch (const InstrumentError& e) {
    EXPECT_EQ(e.kind(), InstrumentErrorKind::kConfig);
    EXPECT_NE(std::string(e.what()).find("acquisition.elements"), std::string::npos) << e.what();
  }
  c.elements = 32;
  EXPECT_NO_THROW(c.checkAgainst(info));
}

TEST(InstrumentParser, WholeStreamByteByByte) {
  std::vector<std::uint8_t> stream;
  for (std::uint32_t id = 1; id <= 3; ++id) {
    const auto m = encodeMessage(MessageType::kStatusRequest, id, {});
    stream.insert(stream.end(), m.begin(), m.end());
  }
  const auto c = encodeMessage(MessageType::kConfigure, 4, encodeConfigure(AcquisitionConfig()));
  stream.insert(stream.end(), c.begin(), c.end());
  StreamParser parser(StreamDirection::kToInstrument);
  std::vector<std::uint32_t> ids;
  for (std::uint8_t b : stream) {
    parser.feed(&b, 1);
    while (auto e = parser.next()) {
      ASSERT_EQ(e->error, ProtocolErrorCode::kNone) << e->detail;
      ids.push_back(e->message->header.request_id);
    }
  }
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{1, 2, 3, 4}));
  EXPECT_EQ(parser.buffered(), 0u);
  EXPECT_FALSE(parser.midMessage());
}

TEST(InstrumentParser, GarbageGetsOneErrorThenResyncs) {
  StreamParser parser(StreamDirection::kToInstrument);
  const auto garbage = bytesOf("GET / HTTP/1.1\r\nHost: x\r\n\r\n");
  parser.feed(garbage.data(), garbage.size());
  const auto hello = encodeMessage(MessageType::kHello, 9, encodeHello({1, "ok"}));
  parser.feed(hello.data(), hello.size());
  auto e = parser.next();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->error, ProtocolErrorCode::kBadMagic);
  e = parser.next();
  ASSERT_TRUE(e);
  ASSERT_TRUE(e->message) << e->detail;
  EXPECT_EQ(e->message->header.type, MessageType::kHello);
  EXPECT_EQ(e->message->header.request_id, 9u);
  EXPECT_FALSE(parser.next());
}

TEST(InstrumentParser, ShortGarbageReportedAtOnce) {
  StreamParser parser(StreamDirection::kToInstrument);
  const std::uint8_t x = 'x';
  parser.feed(&x, 1);
  auto e = parser.next();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->error, ProtocolErrorCode::kBadMagic);
  EXPECT_FALSE(parser.next());
  // Pure garbage does not pile up: at most a possible magic prefix is kept.
  std::vector<std::uint8_t> junk(100000, 0x5A);
  parser.feed(junk.data(), junk.size());
  EXPECT_FALSE(parser.next());
  EXPECT_LE(parser.buffered(), 3u);
}

TEST(InstrumentParser, BadHeaderFields) {
  auto first = [](const std::vector<std::uint8_t>& bytes, StreamDirection d) {
    StreamParser parser(d);
    parser.feed(bytes.data(), bytes.size());
    auto e = parser.next();
    EXPECT_TRUE(e);
    return e ? *e : ParseEvent{};
  };
  auto m = encodeMessage(MessageType::kTrigger, 5, {});
  auto bad_version = m;
  bad_version[4] = 1;  // a version-1 peer
  ParseEvent e = first(bad_version, StreamDirection::kToInstrument);
  EXPECT_EQ(e.error, ProtocolErrorCode::kUnsupportedVersion);
  EXPECT_EQ(e.request_id, 5u);
  auto bad_type = m;
  bad_type[6] = 0x77;
  EXPECT_EQ(first(bad_type, StreamDirection::kToInstrument).error, ProtocolErrorCode::kUnknownType);
  // A reply type sent towards the instrument, and a request type towards the host.
  EXPECT_EQ(first(encodeMessage(MessageType::kStatus, 1, encodeStatus({})), StreamDirection::kToInstrument).error,
            ProtocolErrorCode::kUnknownType);
  EXPECT_EQ(first(m, StreamDirection::kToHost).error, ProtocolErrorCode::kUnknownType);
  // Oversized: reported from the header alone, without waiting for 4 GB.
  auto oversized = encodeMessage(MessageType::kConfigure, 6, {});
  oversized[12] = 0xF0;
  oversized[13] = 0xFF;
  oversized[14] = 0xFF;
  oversized[15] = 0xFF;
  e = first(oversized, StreamDirection::kToInstrument);
  EXPECT_EQ(e.error, ProtocolErrorCode::kOversized);
  EXPECT_EQ(e.request_id, 6u);
  // Just over the control limit is refused; an fmc_frame of the same length is waited for.
  auto over_control = encodeMessage(MessageType::kStatus, 7, {});
  const std::uint32_t n = kMaxControlPayload + 1;
  for (int i = 0; i < 4; ++i) over_control[12 + i] = static_cast<std::uint8_t>(n >> (8 * i));
  EXPECT_EQ(first(over_control, StreamDirection::kToHost).error, ProtocolErrorCode::kOversized);
  auto frame_header = over_control;
  frame_header[6] = 0x21;
  StreamParser parser(StreamDirection::kToHost);
  parser.feed(frame_header.data(), frame_header.size());
  EXPECT_FALSE(parser.next());
  EXPECT_TRUE(parser.midMessage());
}

TEST(InstrumentParser, CrcMismatchDropsOnlyThatMessage) {
  auto bad = encodeMessage(MessageType::kConfigure, 1, encodeConfigure(AcquisitionConfig()));
  bad.back() ^= 0x01;
  const auto good = encodeMessage(MessageType::kTrigger, 2, {});
  StreamParser parser(StreamDirection::kToInstrument);
  parser.feed(bad.data(), bad.size());
  parser.feed(good.data(), good.size());
  auto e = parser.next();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->error, ProtocolErrorCode::kBadCrc);
  EXPECT_EQ(e->request_id, 1u);
  e = parser.next();
  ASSERT_TRUE(e && e->message);
  EXPECT_EQ(e->message->header.request_id, 2u);
}

TEST(InstrumentParser, TruncatedMessageWaits) {
  const auto m = encodeMessage(MessageType::kConfigure, 3, encodeConfigure(AcquisitionConfig()));
  for (std::size_t n = 1; n < m.size(); ++n) {
    StreamParser parser(StreamDirection::kToInstrument);
    parser.feed(m.data(), n);
    EXPECT_FALSE(parser.next()) << n;
    EXPECT_TRUE(parser.midMessage()) << n;
    parser.clear();
    EXPECT_FALSE(parser.midMessage());
  }
}

TEST(InstrumentParser, FrameThroughParser) {
  const FmcFrameMessage f = smallFrame(4, 4, 64);
  const auto m = encodeMessage(MessageType::kFmcFrame, 11, encodeFmcFrame(f));
  StreamParser parser(StreamDirection::kToHost);
  for (std::size_t pos = 0; pos < m.size(); pos += 100) {
    parser.feed(m.data() + pos, std::min<std::size_t>(100, m.size() - pos));
  }
  auto e = parser.next();
  ASSERT_TRUE(e && e->message);
  const FmcFrameMessage d = decodeFmcFrame(e->message->payload);
  EXPECT_EQ(d.fmc.sampleCount(), 64);
  EXPECT_EQ(d.fmc.int16Data()[100], f.fmc.int16Data()[100]);
}
