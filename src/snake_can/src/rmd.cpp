#include <snake_can/rmd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace snake_can {

const char* toString(DecodeError e) {
  switch (e) {
    case DecodeError::kNone: return "ok";
    case DecodeError::kNotOurs: return "not ours";
    case DecodeError::kWrongFormat: return "wrong frame format";
    case DecodeError::kWrongLength: return "wrong length";
    case DecodeError::kUnknownCommand: return "unknown command";
    case DecodeError::kBadValue: return "bad value";
    case DecodeError::kUnexpectedReply: return "unexpected reply";
  }
  return "unknown";
}

namespace rmd {

using snake_can::toString;  // the Frame overload, next to rmd::toString(Command)

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kDegToRad = M_PI / 180.0;

template <class T>
T checkedRound(double v, const char* what) {
  const double r = std::round(v);
  if (!std::isfinite(r) || r < static_cast<double>(std::numeric_limits<T>::min()) ||
      r > static_cast<double>(std::numeric_limits<T>::max()))
    throw std::out_of_range(std::string(what) + " out of range: " + std::to_string(v));
  return static_cast<T>(r);
}

void put16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint16_t get16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t get32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}

Frame blank(int motor_id, Command c) {
  Frame f;
  std::memset(&f, 0, sizeof f);
  f.can_id = canId(motor_id);
  f.can_dlc = 8;
  f.data[0] = static_cast<uint8_t>(c);
  return f;
}

bool isSimple(Command c) {
  switch (c) {
    case Command::kWriteZeroToRom:
    case Command::kMotorOff:
    case Command::kMotorStop:
    case Command::kMotorRun:
    case Command::kReadMultiTurnAngle:
    case Command::kReadStatus1:
    case Command::kClearErrors:
    case Command::kReadStatus2: return true;
    default: return false;
  }
}

bool answersWithStatus2(Command c) {
  return c == Command::kReadStatus2 || c == Command::kSpeedControl || c == Command::kPositionAbsolute ||
         c == Command::kPositionIncrement;
}

std::string hexByte(uint8_t b) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", b);
  return buf;
}

/** Shared checks of every RMD frame: data frame, 11-bit id in 0x141..0x160, DLC 8, known command. */
DecodeError checkFrame(const Frame& f, int& motor_id, Command& command, std::string& reason) {
  if (isErrorFrame(f) || isRemote(f) || isExtended(f)) {
    reason = "not an 11-bit data frame: " + toString(f);
    return DecodeError::kWrongFormat;
  }
  const uint32_t id = frameId(f);
  if (id < kBaseId + kMinMotorId || id > kBaseId + kMaxMotorId) {
    reason = "id outside 0x141..0x160: " + toString(f);
    return DecodeError::kNotOurs;
  }
  if (f.can_dlc != 8) {
    reason = "DLC " + std::to_string(f.can_dlc) + " (8 required): " + toString(f);
    return DecodeError::kWrongLength;
  }
  if (!isKnownCommand(f.data[0])) {
    reason = "command " + hexByte(f.data[0]) + ": " + toString(f);
    return DecodeError::kUnknownCommand;
  }
  motor_id = static_cast<int>(id - kBaseId);
  command = static_cast<Command>(f.data[0]);
  return DecodeError::kNone;
}

}  // namespace

const char* toString(Command c) {
  switch (c) {
    case Command::kWriteZeroToRom: return "write zero to ROM";
    case Command::kMotorOff: return "motor off";
    case Command::kMotorStop: return "motor stop";
    case Command::kMotorRun: return "motor run";
    case Command::kReadMultiTurnAngle: return "read multi-turn angle";
    case Command::kReadStatus1: return "read status 1";
    case Command::kClearErrors: return "clear errors";
    case Command::kReadStatus2: return "read status 2";
    case Command::kSpeedControl: return "speed control";
    case Command::kPositionAbsolute: return "position absolute";
    case Command::kPositionIncrement: return "position increment";
  }
  return "unknown";
}

bool isKnownCommand(uint8_t byte) {
  const Command c = static_cast<Command>(byte);
  return isSimple(c) || answersWithStatus2(c);
}

uint32_t canId(int motor_id) {
  if (motor_id < kMinMotorId || motor_id > kMaxMotorId)
    throw std::out_of_range("RMD motor id " + std::to_string(motor_id) + " outside 1..32");
  return kBaseId + static_cast<uint32_t>(motor_id);
}

Command Request::command() const {
  struct V {
    Command operator()(const Simple& s) const { return s.command; }
    Command operator()(const PositionAbsolute&) const { return Command::kPositionAbsolute; }
    Command operator()(const PositionIncrement&) const { return Command::kPositionIncrement; }
    Command operator()(const SpeedControl&) const { return Command::kSpeedControl; }
  };
  return std::visit(V{}, body);
}

Request simpleRequest(int motor_id, Command command) { return Request{motor_id, Simple{command}}; }
Request positionAbsolute(int motor_id, double angle_rad, double max_speed_rad_s) {
  return Request{motor_id, PositionAbsolute{angle_rad, max_speed_rad_s}};
}
Request positionIncrement(int motor_id, double delta_rad, double max_speed_rad_s) {
  return Request{motor_id, PositionIncrement{delta_rad, max_speed_rad_s}};
}
Request speedControl(int motor_id, double speed_rad_s) { return Request{motor_id, SpeedControl{speed_rad_s}}; }

Frame encodeRequest(const Request& r) {
  Frame f = blank(r.motor_id, r.command());
  if (const auto* s = std::get_if<Simple>(&r.body)) {
    if (!isSimple(s->command))
      throw std::invalid_argument(std::string("command '") + toString(s->command) + "' needs parameters");
  } else if (const auto* p = std::get_if<PositionAbsolute>(&r.body)) {
    put16(f.data + 2, checkedRound<uint16_t>(p->max_speed_rad_s * kRadToDeg, "max speed (dps)"));
    put32(f.data + 4, static_cast<uint32_t>(checkedRound<int32_t>(p->angle_rad * kRadToDeg * 100.0, "angle")));
  } else if (const auto* p = std::get_if<PositionIncrement>(&r.body)) {
    put16(f.data + 2, checkedRound<uint16_t>(p->max_speed_rad_s * kRadToDeg, "max speed (dps)"));
    put32(f.data + 4, static_cast<uint32_t>(checkedRound<int32_t>(p->delta_rad * kRadToDeg * 100.0, "increment")));
  } else if (const auto* p = std::get_if<SpeedControl>(&r.body)) {
    put32(f.data + 4, static_cast<uint32_t>(checkedRound<int32_t>(p->speed_rad_s * kRadToDeg * 100.0, "speed")));
  }
  return f;
}

Decoded<Request> decodeRequest(const Frame& f) {
  int id = 0;
  Command c{};
  std::string reason;
  const DecodeError e = checkFrame(f, id, c, reason);
  if (e != DecodeError::kNone) return Decoded<Request>::reject(e, reason);
  Request r;
  r.motor_id = id;
  switch (c) {
    case Command::kPositionAbsolute:
      r.body =
          PositionAbsolute{static_cast<int32_t>(get32(f.data + 4)) * 0.01 * kDegToRad, get16(f.data + 2) * kDegToRad};
      break;
    case Command::kPositionIncrement:
      r.body =
          PositionIncrement{static_cast<int32_t>(get32(f.data + 4)) * 0.01 * kDegToRad, get16(f.data + 2) * kDegToRad};
      break;
    case Command::kSpeedControl:
      r.body = SpeedControl{static_cast<int32_t>(get32(f.data + 4)) * 0.01 * kDegToRad};
      break;
    default: r.body = Simple{c}; break;
  }
  return Decoded<Request>::ok(r);
}

// ---- replies ----------------------------------------------------------------------------------------------

Command Reply::command() const {
  struct V {
    Command operator()(const Echo& e) const { return e.command; }
    Command operator()(const Status1& s) const { return s.command; }
    Command operator()(const Status2& s) const { return s.command; }
    Command operator()(const MultiTurnAngle&) const { return Command::kReadMultiTurnAngle; }
    Command operator()(const ZeroWritten&) const { return Command::kWriteZeroToRom; }
  };
  return std::visit(V{}, body);
}

Frame encodeReply(const Reply& r) {
  const Command c = r.command();
  Frame f = blank(r.motor_id, c);
  if (const auto* e = std::get_if<Echo>(&r.body)) {
    if (c != Command::kMotorOff && c != Command::kMotorStop && c != Command::kMotorRun)
      throw std::invalid_argument(std::string("an echo does not answer '") + toString(c) + "'");
    (void)e;
  } else if (const auto* s = std::get_if<Status1>(&r.body)) {
    if (c != Command::kReadStatus1 && c != Command::kClearErrors)
      throw std::invalid_argument(std::string("status 1 does not answer '") + toString(c) + "'");
    f.data[1] = static_cast<uint8_t>(checkedRound<int8_t>(s->temperature_c, "temperature"));
    put16(f.data + 3, checkedRound<uint16_t>(s->voltage_v * 10.0, "voltage"));
    f.data[7] = s->error_state;
  } else if (const auto* s = std::get_if<Status2>(&r.body)) {
    if (!answersWithStatus2(c))
      throw std::invalid_argument(std::string("status 2 does not answer '") + toString(c) + "'");
    f.data[1] = static_cast<uint8_t>(checkedRound<int8_t>(s->temperature_c, "temperature"));
    const int16_t iq = checkedRound<int16_t>(s->current_a * kIqRawMax / kIqMaxAmps, "current");
    if (iq < -kIqRawMax || iq > kIqRawMax)
      throw std::out_of_range("current beyond +/-33 A: " + std::to_string(s->current_a));
    put16(f.data + 2, static_cast<uint16_t>(iq));
    put16(f.data + 4, static_cast<uint16_t>(checkedRound<int16_t>(s->speed_rad_s * kRadToDeg, "speed (dps)")));
    if (s->encoder > kEncoderMax) throw std::out_of_range("encoder above 16383: " + std::to_string(s->encoder));
    put16(f.data + 6, s->encoder);
  } else if (const auto* m = std::get_if<MultiTurnAngle>(&r.body)) {
    const double lsb = std::round(m->angle_rad * kRadToDeg * 100.0);
    constexpr double kLimit = 36028797018963968.0;  // 2^55: the 7-byte signed range
    if (!std::isfinite(lsb) || lsb < -kLimit || lsb >= kLimit) throw std::out_of_range("multi-turn angle out of range");
    const uint64_t v = static_cast<uint64_t>(static_cast<int64_t>(lsb));
    for (int i = 0; i < 7; ++i) f.data[1 + i] = static_cast<uint8_t>(v >> (8 * i));
  } else if (const auto* z = std::get_if<ZeroWritten>(&r.body)) {
    if (z->encoder_offset > kEncoderMax) throw std::out_of_range("encoder offset above 16383");
    put16(f.data + 6, z->encoder_offset);
  }
  return f;
}

Decoded<Reply> decodeReply(const Frame& f) {
  int id = 0;
  Command c{};
  std::string reason;
  const DecodeError e = checkFrame(f, id, c, reason);
  if (e != DecodeError::kNone) return Decoded<Reply>::reject(e, reason);
  Reply r;
  r.motor_id = id;
  switch (c) {
    case Command::kMotorOff:
    case Command::kMotorStop:
    case Command::kMotorRun: r.body = Echo{c}; break;
    case Command::kReadStatus1:
    case Command::kClearErrors: {
      Status1 s;
      s.command = c;
      s.temperature_c = static_cast<int8_t>(f.data[1]);
      s.voltage_v = get16(f.data + 3) * 0.1;
      s.error_state = f.data[7];
      r.body = s;
      break;
    }
    case Command::kReadMultiTurnAngle: {
      uint64_t v = 0;
      for (int i = 0; i < 7; ++i) v |= static_cast<uint64_t>(f.data[1 + i]) << (8 * i);
      if (v & (1ull << 55)) v |= 0xFF00000000000000ull;  // sign-extend the 56-bit value
      r.body = MultiTurnAngle{static_cast<int64_t>(v) * 0.01 * kDegToRad};
      break;
    }
    case Command::kWriteZeroToRom: {
      const uint16_t offset = get16(f.data + 6);
      if (offset > kEncoderMax)
        return Decoded<Reply>::reject(DecodeError::kBadValue, "encoder offset " + std::to_string(offset) + " > 16383");
      r.body = ZeroWritten{offset};
      break;
    }
    default: {  // STATUS2
      const int16_t iq = static_cast<int16_t>(get16(f.data + 2));
      if (iq < -kIqRawMax || iq > kIqRawMax)
        return Decoded<Reply>::reject(DecodeError::kBadValue,
                                      "iq " + std::to_string(iq) + " beyond +/-2048: " + toString(f));
      const uint16_t enc = get16(f.data + 6);
      if (enc > kEncoderMax)
        return Decoded<Reply>::reject(DecodeError::kBadValue,
                                      "encoder " + std::to_string(enc) + " > 16383: " + toString(f));
      Status2 s;
      s.command = c;
      s.temperature_c = static_cast<int8_t>(f.data[1]);
      s.current_a = iq * kIqMaxAmps / kIqRawMax;
      s.speed_rad_s = static_cast<int16_t>(get16(f.data + 4)) * kDegToRad;
      s.encoder = enc;
      r.body = s;
      break;
    }
  }
  return Decoded<Reply>::ok(r);
}

Decoded<Reply> decodeReplyTo(const Frame& frame, const Request& sent) {
  Decoded<Reply> d = decodeReply(frame);
  if (!d) return d;
  if (d.value().motor_id != sent.motor_id)
    return Decoded<Reply>::reject(DecodeError::kUnexpectedReply,
                                  "reply from motor " + std::to_string(d.value().motor_id) + ", request went to " +
                                      std::to_string(sent.motor_id));
  if (d.value().command() != sent.command())
    return Decoded<Reply>::reject(
        DecodeError::kUnexpectedReply,
        std::string("reply to '") + toString(d.value().command()) + "', sent '" + toString(sent.command()) + "'");
  return d;
}

void ReplyMatcher::sent(const Request& request) { pending_[request.motor_id].push_back(request.command()); }

Decoded<Reply> ReplyMatcher::match(const Frame& frame) {
  Decoded<Reply> d = decodeReply(frame);
  if (!d) return d;
  auto it = pending_.find(d.value().motor_id);
  const Command c = d.value().command();
  if (it != pending_.end()) {
    auto& q = it->second;
    for (size_t i = 0; i < q.size(); ++i) {
      if (q[i] != c) continue;
      lost_ += i;  // the firmware answers in order: anything older went unanswered
      q.erase(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(i) + 1);
      return d;
    }
  }
  return Decoded<Reply>::reject(DecodeError::kUnexpectedReply,
                                std::string("reply to '") + toString(c) + "' from motor " +
                                    std::to_string(d.value().motor_id) + ", which has no such request outstanding");
}

size_t ReplyMatcher::outstanding(int motor_id) const {
  auto it = pending_.find(motor_id);
  return it == pending_.end() ? 0 : it->second.size();
}

void ReplyMatcher::clear(int motor_id) { pending_.erase(motor_id); }

std::string describeErrorFlags(uint8_t flags) {
  std::ostringstream o;
  o << "0x" << std::hex << int(flags) << std::dec;
  std::string sep = " (";
  if (flags & kErrorLowVoltage) o << sep << "low voltage", sep = ", ";
  if (flags & kErrorOverTemperature) o << sep << "over-temperature", sep = ", ";
  if (flags & kErrorEncoder) o << sep << "encoder", sep = ", ";
  if (sep == ", ") o << ")";
  return o.str();
}

}  // namespace rmd
}  // namespace snake_can
