#include <snake_can/can_frame.h>

#include <snake_can/can_error.h>

#include <cstdio>
#include <cstring>

namespace snake_can {

Frame makeFrame(uint32_t id, const uint8_t* data, uint8_t dlc, bool extended) {
  if (dlc > CAN_MAX_DLEN)
    throw CanError(CanStatus::kInvalidArgument, "CAN frame with " + std::to_string(dlc) + " bytes");
  const uint32_t limit = extended ? CAN_EFF_MASK : CAN_SFF_MASK;
  if (id > limit) throw CanError(CanStatus::kInvalidArgument, "CAN id " + std::to_string(id) + " out of range");
  Frame f;
  std::memset(&f, 0, sizeof f);
  f.can_id = id | (extended ? CAN_EFF_FLAG : 0u);
  f.can_dlc = dlc;
  if (dlc > 0) std::memcpy(f.data, data, dlc);
  return f;
}

Frame makeFrame(uint32_t id, std::initializer_list<uint8_t> data, bool extended) {
  if (data.size() > CAN_MAX_DLEN)
    throw CanError(CanStatus::kInvalidArgument, "CAN frame with " + std::to_string(data.size()) + " bytes");
  return makeFrame(id, data.begin(), static_cast<uint8_t>(data.size()), extended);
}

bool sameFrame(const Frame& a, const Frame& b) {
  if (a.can_id != b.can_id || a.can_dlc != b.can_dlc) return false;
  const int n = a.can_dlc > CAN_MAX_DLEN ? CAN_MAX_DLEN : a.can_dlc;
  // Remote frames carry no data: only id and DLC count.
  return isRemote(a) || std::memcmp(a.data, b.data, n) == 0;
}

std::string toString(const Frame& f) {
  char buf[64];
  int n;
  if (isErrorFrame(f)) {
    n = std::snprintf(buf, sizeof buf, "ERR:%08X#", f.can_id & CAN_ERR_MASK);
  } else if (isExtended(f)) {
    n = std::snprintf(buf, sizeof buf, "%08X#", frameId(f));
  } else {
    n = std::snprintf(buf, sizeof buf, "%03X#", frameId(f));
  }
  std::string s(buf, n);
  if (isRemote(f)) return s + "R" + std::to_string(f.can_dlc);
  const int len = f.can_dlc > CAN_MAX_DLEN ? CAN_MAX_DLEN : f.can_dlc;
  for (int i = 0; i < len; ++i) {
    std::snprintf(buf, sizeof buf, "%02X", f.data[i]);
    s += buf;
  }
  return s;
}

ErrorFrameInfo decodeErrorFrame(const Frame& f) {
  ErrorFrameInfo info;
  if (!isErrorFrame(f)) return info;
  info.classes = f.can_id & CAN_ERR_MASK;
  info.bus_off = (info.classes & CAN_ERR_BUSOFF) != 0;
  info.restarted = (info.classes & CAN_ERR_RESTARTED) != 0;
  info.no_ack = (info.classes & CAN_ERR_ACK) != 0;
  if (info.classes & CAN_ERR_CRTL) {
    info.error_passive = (f.data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
  }
  return info;
}

std::string ErrorFrameInfo::describe() const {
  std::string s;
  auto add = [&s](const char* t) { s += (s.empty() ? "" : ", ") + std::string(t); };
  if (bus_off) add("bus-off");
  if (restarted) add("controller restarted");
  if (error_passive) add("controller error passive");
  if (no_ack) add("no acknowledgement");
  if (classes & CAN_ERR_LOSTARB) add("lost arbitration");
  if (classes & CAN_ERR_PROT) add("protocol violation");
  if (classes & CAN_ERR_TRX) add("transceiver error");
  if (classes & CAN_ERR_BUSERROR) add("bus error");
  if (classes & CAN_ERR_TX_TIMEOUT) add("tx timeout");
  if (s.empty()) add("error frame");
  return s;
}

Frame makeBusOffFrame(bool restarted) {
  Frame f;
  std::memset(&f, 0, sizeof f);
  f.can_id = CAN_ERR_FLAG | (restarted ? CAN_ERR_RESTARTED : CAN_ERR_BUSOFF);
  f.can_dlc = CAN_ERR_DLC;
  return f;
}

bool FrameFilter::accepts(const Frame& f) const {
  for (const auto& flt : filters_) {
    const bool inverted = (flt.can_id & CAN_INV_FILTER) != 0;
    const canid_t fid = flt.can_id & ~CAN_INV_FILTER;
    const bool match = (f.can_id & flt.can_mask) == (fid & flt.can_mask);
    if (match != inverted) return true;
  }
  return false;
}

}  // namespace snake_can
