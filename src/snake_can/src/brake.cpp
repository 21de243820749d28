#include <snake_can/brake.h>

#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace snake_can {
namespace brake {
namespace {

void putMask(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint32_t getMask(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}

Frame blank(uint32_t id, Command c, uint32_t mask, uint8_t seq) {
  if (mask & ~kAllBrakes) throw std::out_of_range("brake mask has bits above brake 25");
  Frame f;
  std::memset(&f, 0, sizeof f);
  f.can_id = id;
  f.can_dlc = 8;
  f.data[0] = static_cast<uint8_t>(c);
  putMask(f.data + 1, mask);
  f.data[7] = seq;
  return f;
}

/** Checks shared by both directions; returns kNone or the rejection and its reason. */
DecodeError check(const Frame& f, uint32_t id, std::string& reason) {
  if (isErrorFrame(f) || isRemote(f) || isExtended(f)) {
    reason = "not an 11-bit data frame: " + toString(f);
    return DecodeError::kWrongFormat;
  }
  if (frameId(f) != id) {
    reason = "not the brake controller's id: " + toString(f);
    return DecodeError::kNotOurs;
  }
  if (f.can_dlc != 8) {
    reason = "DLC " + std::to_string(f.can_dlc) + " (8 required): " + toString(f);
    return DecodeError::kWrongLength;
  }
  if (f.data[0] != static_cast<uint8_t>(Command::kSet) && f.data[0] != static_cast<uint8_t>(Command::kRead)) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "0x%02X", f.data[0]);
    reason = std::string("brake command ") + buf + ": " + toString(f);
    return DecodeError::kUnknownCommand;
  }
  if (getMask(f.data + 1) & ~kAllBrakes) {
    reason = "mask bits above brake 25: " + toString(f);
    return DecodeError::kBadValue;
  }
  return DecodeError::kNone;
}

}  // namespace

uint32_t bit(int motor_id) {
  if (motor_id < 1 || motor_id > kBrakeCount)
    throw std::out_of_range("brake of motor " + std::to_string(motor_id) + " outside 1..25");
  return 1u << (motor_id - 1);
}

Frame encodeRequest(const Request& r) {
  if (r.command == Command::kRead && r.engage_mask != 0) throw std::out_of_range("a brake READ carries no mask");
  return blank(kCommandId, r.command, r.engage_mask, r.sequence);
}

Decoded<Request> decodeRequest(const Frame& f) {
  std::string reason;
  const DecodeError e = check(f, kCommandId, reason);
  if (e != DecodeError::kNone) return Decoded<Request>::reject(e, reason);
  Request r{static_cast<Command>(f.data[0]), getMask(f.data + 1), f.data[7]};
  if (r.command == Command::kRead && r.engage_mask != 0)
    return Decoded<Request>::reject(DecodeError::kBadValue, "brake READ with a mask: " + toString(f));
  return Decoded<Request>::ok(r);
}

Frame encodeStatus(const Status& s) {
  if (s.flags & ~(kFlagInTransition | kFlagSupplyFault)) throw std::out_of_range("unknown brake status flags");
  Frame f = blank(kStatusId, s.command, s.holding_mask, s.sequence);
  f.data[5] = s.flags;
  return f;
}

Decoded<Status> decodeStatus(const Frame& f) {
  std::string reason;
  const DecodeError e = check(f, kStatusId, reason);
  if (e != DecodeError::kNone) return Decoded<Status>::reject(e, reason);
  if (f.data[5] & ~(kFlagInTransition | kFlagSupplyFault))
    return Decoded<Status>::reject(DecodeError::kBadValue, "unknown brake status flags: " + toString(f));
  return Decoded<Status>::ok(Status{static_cast<Command>(f.data[0]), getMask(f.data + 1), f.data[5], f.data[7]});
}

Decoded<Status> decodeStatusTo(const Frame& f, const Request& sent) {
  Decoded<Status> d = decodeStatus(f);
  if (!d) return d;
  if (d.value().command != sent.command || d.value().sequence != sent.sequence)
    return Decoded<Status>::reject(
        DecodeError::kUnexpectedReply,
        "brake status answers command " + std::to_string(static_cast<int>(d.value().command)) + " seq " +
            std::to_string(d.value().sequence) + ", sent command " + std::to_string(static_cast<int>(sent.command)) +
            " seq " + std::to_string(sent.sequence));
  return d;
}

}  // namespace brake
}  // namespace snake_can
