/**
 * @file instrument_protocol.cpp
 * @brief Instrument protocol codec: little-endian field encoding, CRC-32, typed payloads and the stream parser.
 */
#include "snake_ut/instrument_protocol.h"

#include <array>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "options_util.h"
#include "snake_ut/errors.h"

namespace snake_ut {

namespace {

[[noreturn]] void malformed(const std::string& what) {
  throw InstrumentError(InstrumentErrorKind::kProtocol, what, ProtocolErrorCode::kMalformed);
}

/** @brief Appends little-endian fields to a payload; num() and str() mirror Reader's so one field list serves both. */
class Writer {
 public:
  Writer(std::vector<std::uint8_t>* out, const char* message) : out_(out), message_(message) {}
  /** @brief Integer, bool (one byte 0/1), enum (its underlying type) or double (IEEE-754 bits). */
  template <typename T>
  void num(const T& v, const char* /*field*/) {
    if constexpr (std::is_same_v<T, double>) {
      std::uint64_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      put(bits, 8);
    } else if constexpr (std::is_enum_v<T>) {
      put(static_cast<std::uint64_t>(static_cast<std::underlying_type_t<T>>(v)), sizeof(T));
    } else {
      put(static_cast<std::uint64_t>(v), sizeof(T));
    }
  }
  /** @brief u16 length + bytes; throws InstrumentError(kProtocol) above @p limit. */
  void str(const std::string& s, std::size_t limit, const char* field) {
    if (s.size() > limit) {
      throw InstrumentError(InstrumentErrorKind::kProtocol, std::string(message_) + "." + field + ": " +
                                                                std::to_string(s.size()) + " bytes, the limit is " +
                                                                std::to_string(limit));
    }
    put(s.size(), 2);
    out_->insert(out_->end(), s.begin(), s.end());
  }

 private:
  void put(std::uint64_t v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) out_->push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }

  std::vector<std::uint8_t>* out_;
  const char* message_;
};

/** @brief Reads little-endian fields from a payload; every shortfall or bad value names the field. */
class Reader {
 public:
  Reader(const std::vector<std::uint8_t>& payload, const char* message) : p_(payload), message_(message) {}
  /** @brief See Writer::num(); a bool other than 0 or 1 is malformed. */
  template <typename T>
  void num(T& v, const char* field) {
    if constexpr (std::is_same_v<T, double>) {
      const std::uint64_t bits = take(8, field);
      std::memcpy(&v, &bits, sizeof v);
    } else if constexpr (std::is_same_v<T, bool>) {
      const std::uint64_t b = take(1, field);
      if (b > 1) malformed(name(field) + ": " + std::to_string(b) + " is not 0 or 1");
      v = b == 1;
    } else if constexpr (std::is_enum_v<T>) {
      v = static_cast<T>(static_cast<std::underlying_type_t<T>>(take(sizeof(T), field)));
    } else {
      v = static_cast<T>(take(sizeof(T), field));
    }
  }
  void str(std::string& s, std::size_t limit, const char* field) {
    const std::size_t n = take(2, field);
    if (n > limit) {
      malformed(name(field) + ": length " + std::to_string(n) + " above the limit " + std::to_string(limit));
    }
    need(n, field);
    s.assign(reinterpret_cast<const char*>(p_.data() + pos_), n);
    pos_ += n;
  }
  /** @brief Throws unless the payload holds exactly @p n more bytes. */
  void expectRemaining(std::size_t n, const char* field) {
    if (p_.size() - pos_ != n) {
      malformed(name(field) + ": " + std::to_string(p_.size() - pos_) + " bytes, expected " + std::to_string(n));
    }
  }
  /** @brief Throws when bytes are left after the last field. */
  void finish() {
    if (pos_ != p_.size()) malformed(std::string(message_) + ": " + std::to_string(p_.size() - pos_) + " extra bytes");
  }
  const std::uint8_t* here() const { return p_.data() + pos_; }

 private:
  std::string name(const char* field) const { return std::string(message_) + "." + field; }
  void need(std::size_t n, const char* field) {
    if (p_.size() - pos_ < n) malformed(name(field) + ": payload too short");
  }
  std::uint64_t take(std::size_t n, const char* field) {
    need(n, field);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p_[pos_ + i]) << (8 * i);
    pos_ += n;
    return v;
  }

  const std::vector<std::uint8_t>& p_;
  const char* message_;
  std::size_t pos_ = 0;
};

/** @brief Payload of @p value through the field list @p fields (a generic lambda taking (io, value)). */
template <typename T, typename F>
std::vector<std::uint8_t> encodeFields(const T& value, const char* message, F fields) {
  std::vector<std::uint8_t> out;
  Writer w(&out, message);
  fields(w, value);
  return out;
}

/** @brief Decodes a whole payload through the same field list; extra bytes are malformed. */
template <typename T, typename F>
T decodeFields(const std::vector<std::uint8_t>& payload, const char* message, F fields) {
  Reader r(payload, message);
  T value;
  fields(r, value);
  r.finish();
  return value;
}

// The field lists of the fixed-layout messages, in wire order (src/snake_sim/README.md).
const auto kHelloFields = [](auto& io, auto& h) {
  io.num(h.protocol_version, "protocol_version");
  io.str(h.client_name, kMaxNameLength, "client_name");
};
const auto kInfoFields = [](auto& io, auto& i) {
  io.str(i.model, kMaxNameLength, "model");
  io.str(i.serial, kMaxNameLength, "serial");
  io.str(i.firmware, kMaxNameLength, "firmware");
  io.num(i.protocol_version, "protocol_version");
  io.num(i.max_elements, "max_elements");
  io.num(i.max_samples, "max_samples");
  io.num(i.max_sampling_rate, "max_sampling_rate");
  io.num(i.max_prf, "max_prf");
};
const auto kConfigureFields = [](auto& io, auto& c) {
  io.num(c.elements, "elements");
  io.num(c.samples, "samples");
  io.num(c.sampling_rate, "sampling_rate");
  io.num(c.start_time, "start_time");
  io.num(c.gain_db, "gain_db");
  io.num(c.bits, "bits");
  io.num(c.prf, "prf");
};
const auto kAckFields = [](auto& io, auto& a) {
  io.num(a.frame_time, "frame_time");
  io.num(a.frame_bytes, "frame_bytes");
};
const auto kStatusFields = [](auto& io, auto& s) {
  io.num(s.frames_sent, "frames_sent");
  io.num(s.errors, "errors");
  io.num(s.temperature, "temperature");
  io.num(s.configured, "configured");
  io.str(s.state, kMaxTextLength, "state");
};
const auto kErrorFields = [](auto& io, auto& e) {
  io.num(e.code, "code");
  io.str(e.text, kMaxTextLength, "text");
};

std::uint32_t readU32(const std::uint8_t* d) {
  return static_cast<std::uint32_t>(d[0]) | static_cast<std::uint32_t>(d[1]) << 8 |
         static_cast<std::uint32_t>(d[2]) << 16 | static_cast<std::uint32_t>(d[3]) << 24;
}

std::uint16_t readU16(const std::uint8_t* d) {
  return static_cast<std::uint16_t>(d[0] | d[1] << 8);
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void checkRange(double v, double lo, double hi, bool lo_open, const std::string& key, const char* unit) {
  if (!std::isfinite(v) || v > hi || (lo_open ? v <= lo : v < lo)) {
    detail::invalid(key, fmt(v) + " is outside " + (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + "] " + unit);
  }
}

}  // namespace

const char* toString(MessageType type) {
  switch (type) {
    case MessageType::kHello: return "hello";
    case MessageType::kInfo: return "info";
    case MessageType::kConfigure: return "configure";
    case MessageType::kAck: return "ack";
    case MessageType::kTrigger: return "trigger";
    case MessageType::kFmcFrame: return "fmc_frame";
    case MessageType::kStatusRequest: return "status_request";
    case MessageType::kStatus: return "status";
    case MessageType::kError: return "error";
  }
  return "unknown";
}

bool isKnownMessageType(std::uint16_t value) {
  return std::string(toString(static_cast<MessageType>(value))) != "unknown";
}

std::uint32_t maxPayload(MessageType type) {
  return type == MessageType::kFmcFrame ? kMaxFramePayload : kMaxControlPayload;
}

const char* toString(ProtocolErrorCode code) {
  switch (code) {
    case ProtocolErrorCode::kNone: return "none";
    case ProtocolErrorCode::kBadMagic: return "bad_magic";
    case ProtocolErrorCode::kUnsupportedVersion: return "unsupported_version";
    case ProtocolErrorCode::kUnknownType: return "unknown_type";
    case ProtocolErrorCode::kOversized: return "oversized";
    case ProtocolErrorCode::kBadCrc: return "bad_crc";
    case ProtocolErrorCode::kMalformed: return "malformed";
    case ProtocolErrorCode::kNotConfigured: return "not_configured";
    case ProtocolErrorCode::kInvalidConfig: return "invalid_config";
    case ProtocolErrorCode::kBusy: return "busy";
    case ProtocolErrorCode::kHelloRequired: return "hello_required";
    case ProtocolErrorCode::kTimeout: return "timeout";
    case ProtocolErrorCode::kInternal: return "internal";
    case ProtocolErrorCode::kIdleTimeout: return "idle_timeout";
    case ProtocolErrorCode::kTakenOver: return "taken_over";
  }
  return "unknown";
}

bool endsSession(ProtocolErrorCode code) {
  return code == ProtocolErrorCode::kIdleTimeout || code == ProtocolErrorCode::kTakenOver;
}

const char* toString(InstrumentErrorKind kind) {
  switch (kind) {
    case InstrumentErrorKind::kConnect: return "connect";
    case InstrumentErrorKind::kTimeout: return "timeout";
    case InstrumentErrorKind::kClosed: return "closed";
    case InstrumentErrorKind::kProtocol: return "protocol";
    case InstrumentErrorKind::kRefused: return "refused";
    case InstrumentErrorKind::kRemote: return "remote";
    case InstrumentErrorKind::kConfig: return "config";
  }
  return "unknown";
}

InstrumentError::InstrumentError(InstrumentErrorKind kind, const std::string& what, ProtocolErrorCode remote_code)
    : std::runtime_error(what), kind_(kind), remote_code_(remote_code) {}

void AcquisitionConfig::validate(const std::string& prefix) const {
  if (elements < 1 || elements > kMaxElements) {
    detail::invalid(prefix + ".elements",
                    std::to_string(elements) + " is outside [1, " + std::to_string(kMaxElements) + "]");
  }
  if (samples < 1 || samples > kMaxSamplesPerAscan) {
    detail::invalid(prefix + ".samples",
                    std::to_string(samples) + " is outside [1, " + std::to_string(kMaxSamplesPerAscan) + "]");
  }
  const std::uint64_t total = static_cast<std::uint64_t>(elements) * elements * samples;
  if (total > kMaxFrameSamples) {
    detail::invalid(prefix + ".samples", "elements^2 x samples = " + std::to_string(total) +
                                             " is above the frame limit " + std::to_string(kMaxFrameSamples));
  }
  checkRange(sampling_rate, 0.0, 1e9, true, prefix + ".sampling_rate", "Hz");
  checkRange(start_time, 0.0, 1e-3, false, prefix + ".start_time", "s");
  checkRange(gain_db, -20.0, 80.0, false, prefix + ".gain_db", "dB");
  if (bits < 8 || bits > 16) detail::invalid(prefix + ".bits", std::to_string(bits) + " is outside [8, 16]");
  checkRange(prf, 0.0, 100e3, true, prefix + ".prf", "Hz");
}

void AcquisitionConfig::checkAgainst(const InstrumentInfo& info) const {
  auto refuse = [](const std::string& field, const std::string& value, const std::string& limit) {
    throw InstrumentError(InstrumentErrorKind::kConfig,
                          "acquisition." + field + ": " + value + " is above the instrument's limit " + limit);
  };
  if (elements > info.max_elements) refuse("elements", std::to_string(elements), std::to_string(info.max_elements));
  if (samples > info.max_samples) refuse("samples", std::to_string(samples), std::to_string(info.max_samples));
  if (sampling_rate > info.max_sampling_rate) refuse("sampling_rate", fmt(sampling_rate), fmt(info.max_sampling_rate));
  if (prf > info.max_prf) refuse("prf", fmt(prf), fmt(info.max_prf));
}

std::uint64_t AcquisitionConfig::frameMessageBytes() const {
  return kInstrumentHeaderSize + kFmcFrameFixedSize + 2ull * elements * elements * samples;
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  // Slicing-by-8: table k advances the CRC of a byte followed by k zero bytes (a 16 MiB frame in ~10 ms).
  static const auto tables = [] {
    std::array<std::array<std::uint32_t, 256>, 8> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (std::size_t k = 1; k < 8; ++k) {
      for (std::uint32_t i = 0; i < 256; ++i) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFFu];
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (; size >= 8; size -= 8, data += 8) {
    const std::uint32_t lo = c ^ readU32(data), hi = readU32(data + 4);
    c = tables[7][lo & 0xFFu] ^ tables[6][(lo >> 8) & 0xFFu] ^ tables[5][(lo >> 16) & 0xFFu] ^ tables[4][lo >> 24] ^
        tables[3][hi & 0xFFu] ^ tables[2][(hi >> 8) & 0xFFu] ^ tables[1][(hi >> 16) & 0xFFu] ^ tables[0][hi >> 24];
  }
  for (; size > 0; --size, ++data) c = tables[0][(c ^ *data) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::vector<std::uint8_t> encodeMessage(MessageType type, std::uint32_t request_id,
                                        const std::vector<std::uint8_t>& payload) {
  if (payload.size() > maxPayload(type)) {
    throw InstrumentError(InstrumentErrorKind::kProtocol, std::string(toString(type)) + ": payload of " +
                                                              std::to_string(payload.size()) +
                                                              " bytes above the limit " +
                                                              std::to_string(maxPayload(type)));
  }
  std::vector<std::uint8_t> out;
  out.reserve(kInstrumentHeaderSize + payload.size());
  Writer w(&out, "header");
  w.num(kInstrumentMagic, "magic");
  w.num(kInstrumentProtocolVersion, "version");
  w.num(type, "type");
  w.num(request_id, "request_id");
  w.num(static_cast<std::uint32_t>(payload.size()), "payload_length");
  w.num(crc32(payload.data(), payload.size()), "payload_crc");
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

MessageHeader decodeHeader(const std::uint8_t* data, std::uint32_t* magic, std::uint16_t* raw_type) {
  MessageHeader h;
  *magic = readU32(data);
  h.version = readU16(data + 4);
  *raw_type = readU16(data + 6);
  h.type = static_cast<MessageType>(*raw_type);
  h.request_id = readU32(data + 8);
  h.payload_length = readU32(data + 12);
  h.payload_crc = readU32(data + 16);
  return h;
}

std::vector<std::uint8_t> encodeHello(const HelloRequest& hello) { return encodeFields(hello, "hello", kHelloFields); }

HelloRequest decodeHello(const std::vector<std::uint8_t>& payload) {
  return decodeFields<HelloRequest>(payload, "hello", kHelloFields);
}

std::vector<std::uint8_t> encodeInfo(const InstrumentInfo& info) { return encodeFields(info, "info", kInfoFields); }

InstrumentInfo decodeInfo(const std::vector<std::uint8_t>& payload) {
  const auto i = decodeFields<InstrumentInfo>(payload, "info", kInfoFields);
  if (i.max_elements < 1 || i.max_elements > kMaxElements) {
    malformed("info.max_elements: " + std::to_string(i.max_elements) + " is outside [1, " +
              std::to_string(kMaxElements) + "]");
  }
  if (i.max_samples < 1 || i.max_samples > kMaxSamplesPerAscan) {
    malformed("info.max_samples: " + std::to_string(i.max_samples) + " is outside [1, " +
              std::to_string(kMaxSamplesPerAscan) + "]");
  }
  if (!std::isfinite(i.max_sampling_rate) || i.max_sampling_rate <= 0) {
    malformed("info.max_sampling_rate: " + fmt(i.max_sampling_rate) + " is not a positive rate");
  }
  if (!std::isfinite(i.max_prf) || i.max_prf <= 0) {
    malformed("info.max_prf: " + fmt(i.max_prf) + " is not a positive rate");
  }
  return i;
}

std::vector<std::uint8_t> encodeConfigure(const AcquisitionConfig& c) {
  return encodeFields(c, "configure", kConfigureFields);
}

AcquisitionConfig decodeConfigure(const std::vector<std::uint8_t>& payload) {
  return decodeFields<AcquisitionConfig>(payload, "configure", kConfigureFields);
}

std::vector<std::uint8_t> encodeAck(const ConfigureAck& ack) { return encodeFields(ack, "ack", kAckFields); }

ConfigureAck decodeAck(const std::vector<std::uint8_t>& payload) {
  const auto a = decodeFields<ConfigureAck>(payload, "ack", kAckFields);
  if (!std::isfinite(a.frame_time) || a.frame_time < 0) malformed("ack.frame_time: " + fmt(a.frame_time));
  return a;
}

std::vector<std::uint8_t> encodeStatus(const InstrumentStatus& s) { return encodeFields(s, "status", kStatusFields); }

InstrumentStatus decodeStatus(const std::vector<std::uint8_t>& payload) {
  return decodeFields<InstrumentStatus>(payload, "status", kStatusFields);
}

std::vector<std::uint8_t> encodeError(const ErrorMessage& e) {
  return encodeFields(ErrorMessage{e.code, e.text.substr(0, kMaxTextLength)}, "error", kErrorFields);
}

ErrorMessage decodeError(const std::vector<std::uint8_t>& payload) {
  return decodeFields<ErrorMessage>(payload, "error", kErrorFields);
}

std::vector<std::uint8_t> encodeFmcFrame(const FmcFrameMessage& frame) {
  const FmcData& f = frame.fmc;
  auto refuse = [](const std::string& what) {
    throw InstrumentError(InstrumentErrorKind::kProtocol, "fmc_frame: " + what);
  };
  if (f.format() != SampleFormat::kInt16) refuse("only int16 samples can be sent");
  if (f.txCount() < 1 || f.txCount() > kMaxElements || f.rxCount() < 1 || f.rxCount() > kMaxElements) {
    refuse(std::to_string(f.txCount()) + " x " + std::to_string(f.rxCount()) + " elements, the limit is " +
           std::to_string(kMaxElements));
  }
  if (f.sampleCount() < 1 || static_cast<std::uint32_t>(f.sampleCount()) > kMaxSamplesPerAscan) {
    refuse(std::to_string(f.sampleCount()) + " samples, the limit is " + std::to_string(kMaxSamplesPerAscan));
  }
  const std::uint64_t count = static_cast<std::uint64_t>(f.txCount()) * f.rxCount() * f.sampleCount();
  if (count > kMaxFrameSamples) {
    refuse(std::to_string(count) + " samples, the limit is " + std::to_string(kMaxFrameSamples));
  }
  std::vector<std::uint8_t> out;
  out.reserve(kFmcFrameFixedSize + 2 * count);
  Writer w(&out, "fmc_frame");
  const auto n_tx = static_cast<std::uint16_t>(f.txCount()), n_rx = static_cast<std::uint16_t>(f.rxCount());
  const auto n_t = static_cast<std::uint32_t>(f.sampleCount());
  w.num(frame.frame_index, "frame_index");
  w.num(frame.instrument_time, "instrument_time");
  w.num(n_tx, "tx_count");
  w.num(n_rx, "rx_count");
  w.num(n_t, "sample_count");
  w.num(f.samplingRate(), "sampling_rate");
  w.num(f.startTime(), "start_time");
  w.num(f.int16Scale(), "scale");
  w.num(std::uint32_t{0}, "reserved");
  const std::int16_t* s = f.int16Data();
  out.resize(kFmcFrameFixedSize + 2 * count);
  std::uint8_t* d = out.data() + kFmcFrameFixedSize;
  for (std::uint64_t i = 0; i < count; ++i) {
    const auto v = static_cast<std::uint16_t>(s[i]);
    d[2 * i] = static_cast<std::uint8_t>(v & 0xFFu);
    d[2 * i + 1] = static_cast<std::uint8_t>(v >> 8);
  }
  return out;
}

FmcFrameMessage decodeFmcFrame(const std::vector<std::uint8_t>& payload) {
  Reader r(payload, "fmc_frame");
  FmcFrameMessage m;
  std::uint16_t tx_count, rx_count;
  std::uint32_t n_t, reserved;
  double fs, t0, scale;
  r.num(m.frame_index, "frame_index");
  r.num(m.instrument_time, "instrument_time");
  r.num(tx_count, "tx_count");
  r.num(rx_count, "rx_count");
  r.num(n_t, "sample_count");
  r.num(fs, "sampling_rate");
  r.num(t0, "start_time");
  r.num(scale, "scale");
  r.num(reserved, "reserved");
  const int n_tx = tx_count, n_rx = rx_count;
  if (n_tx < 1 || n_tx > kMaxElements || n_rx < 1 || n_rx > kMaxElements) {
    malformed("fmc_frame.tx_count / rx_count: " + std::to_string(n_tx) + " x " + std::to_string(n_rx) +
              " is outside [1, " + std::to_string(kMaxElements) + "]");
  }
  if (n_t < 1 || n_t > kMaxSamplesPerAscan) {
    malformed("fmc_frame.sample_count: " + std::to_string(n_t) + " is outside [1, " +
              std::to_string(kMaxSamplesPerAscan) + "]");
  }
  const std::uint64_t count = static_cast<std::uint64_t>(n_tx) * n_rx * n_t;
  if (count > kMaxFrameSamples) malformed("fmc_frame: " + std::to_string(count) + " samples above the frame limit");
  if (!std::isfinite(m.instrument_time)) malformed("fmc_frame.instrument_time: not finite");
  if (!std::isfinite(fs) || fs <= 0) malformed("fmc_frame.sampling_rate: " + fmt(fs) + " is not a positive rate");
  if (!std::isfinite(t0)) malformed("fmc_frame.start_time: not finite");
  if (!std::isfinite(scale) || scale <= 0) malformed("fmc_frame.scale: " + fmt(scale) + " is not positive");
  if (reserved != 0) malformed("fmc_frame.reserved: " + std::to_string(reserved) + " is not 0");
  r.expectRemaining(2 * count, "samples");
  m.fmc = FmcData(n_tx, n_rx, static_cast<int>(n_t), fs, t0, SampleFormat::kInt16, scale);
  std::int16_t* s = m.fmc.int16Data();
  const std::uint8_t* d = r.here();
  for (std::uint64_t i = 0; i < count; ++i) {
    s[i] = static_cast<std::int16_t>(static_cast<std::uint16_t>(d[2 * i] | d[2 * i + 1] << 8));
  }
  return m;
}

void expectEmptyPayload(const std::vector<std::uint8_t>& payload, MessageType type) {
  if (!payload.empty()) {
    malformed(std::string(toString(type)) + ": payload must be empty, got " + std::to_string(payload.size()) +
              " bytes");
  }
}

bool allowedIn(MessageType type, StreamDirection direction) {
  switch (type) {
    case MessageType::kHello:
    case MessageType::kConfigure:
    case MessageType::kTrigger:
    case MessageType::kStatusRequest:
      return direction == StreamDirection::kToInstrument;
    case MessageType::kInfo:
    case MessageType::kAck:
    case MessageType::kFmcFrame:
    case MessageType::kStatus:
    case MessageType::kError:
      return direction == StreamDirection::kToHost;
  }
  return false;
}

StreamParser::StreamParser(StreamDirection direction) : direction_(direction) {}

void StreamParser::feed(const std::uint8_t* data, std::size_t size) {
  compact();
  buffer_.insert(buffer_.end(), data, data + size);
}

void StreamParser::clear() {
  buffer_.clear();
  start_ = 0;
  resync_ = false;
}

void StreamParser::compact() {
  if (start_ == buffer_.size()) {
    buffer_.clear();
    start_ = 0;
  } else if (start_ > 0 && start_ >= buffer_.size() / 2) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
}

std::optional<ParseEvent> StreamParser::next() {
  std::uint8_t magic_bytes[4];
  for (int i = 0; i < 4; ++i) magic_bytes[i] = static_cast<std::uint8_t>(kInstrumentMagic >> (8 * i));
  if (resync_) {
    // Skip to the next magic; keep a tail that may be the start of one.
    std::size_t i = start_;
    for (; i + 4 <= buffer_.size(); ++i) {
      if (std::memcmp(buffer_.data() + i, magic_bytes, 4) == 0) break;
    }
    if (i + 4 > buffer_.size()) {
      start_ = buffer_.size() >= 3 && buffer_.size() - 3 > start_ ? buffer_.size() - 3 : start_;
      compact();
      return std::nullopt;
    }
    start_ = i;
    resync_ = false;
  }
  const std::size_t avail = buffered();
  if (avail == 0) return std::nullopt;
  const std::uint8_t* p = buffer_.data() + start_;
  auto error = [&](ProtocolErrorCode code, const std::string& detail, std::uint32_t request_id) {
    ParseEvent e;
    e.error = code;
    e.detail = detail;
    e.request_id = request_id;
    resync_ = true;
    ++start_;  // the next magic is searched after this byte
    return e;
  };
  const std::size_t prefix = avail < 4 ? avail : 4;
  if (std::memcmp(p, magic_bytes, prefix) != 0) return error(ProtocolErrorCode::kBadMagic, "bad magic", 0);
  if (avail < kInstrumentHeaderSize) return std::nullopt;
  std::uint32_t magic;
  std::uint16_t raw_type;
  const MessageHeader h = decodeHeader(p, &magic, &raw_type);
  if (h.version != kInstrumentProtocolVersion) {
    return error(ProtocolErrorCode::kUnsupportedVersion,
                 "version " + std::to_string(h.version) + ", this end speaks " +
                     std::to_string(kInstrumentProtocolVersion),
                 h.request_id);
  }
  if (!isKnownMessageType(raw_type) || !allowedIn(h.type, direction_)) {
    return error(ProtocolErrorCode::kUnknownType,
                 "message type " + std::to_string(raw_type) + " (" + toString(h.type) + ") is not valid " +
                     (direction_ == StreamDirection::kToInstrument ? "towards the instrument" : "towards the host"),
                 h.request_id);
  }
  if (h.payload_length > maxPayload(h.type)) {
    return error(ProtocolErrorCode::kOversized,
                 std::string(toString(h.type)) + ": payload_length " + std::to_string(h.payload_length) +
                     " above the limit " + std::to_string(maxPayload(h.type)),
                 h.request_id);
  }
  if (avail < kInstrumentHeaderSize + h.payload_length) return std::nullopt;
  const std::uint8_t* body = p + kInstrumentHeaderSize;
  const std::uint32_t crc = crc32(body, h.payload_length);
  if (crc != h.payload_crc) {
    ParseEvent e;
    e.error = ProtocolErrorCode::kBadCrc;
    e.detail = std::string(toString(h.type)) + ": payload CRC mismatch";
    e.request_id = h.request_id;
    start_ += kInstrumentHeaderSize + h.payload_length;
    return e;
  }
  ParseEvent e;
  e.message = Message{h, std::vector<std::uint8_t>(body, body + h.payload_length)};
  e.request_id = h.request_id;
  start_ += kInstrumentHeaderSize + h.payload_length;
  compact();
  return e;
}

}  // namespace snake_ut
