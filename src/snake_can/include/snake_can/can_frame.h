/**
 * @file can_frame.h
 * @brief Helpers around Linux's 16-byte `struct can_frame`, the one frame record of every backend.
 *
 * All backends (SocketCAN, the sim bus, socketcand) carry classic CAN frames as `struct can_frame`
 * from <linux/can.h>: `can_id` holds the 11- or 29-bit identifier plus the CAN_EFF_FLAG, CAN_RTR_FLAG and
 * CAN_ERR_FLAG bits, `can_dlc` the data length 0..8, `data` the payload.
 */
#pragma once

#include <linux/can.h>
#include <linux/can/error.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace snake_can {

/** @brief A frame record exactly as the kernel and the sim bus exchange it. */
using Frame = struct can_frame;
static_assert(sizeof(Frame) == 16, "struct can_frame must be the 16-byte classic CAN record");

/**
 * @brief Builds a data frame.
 * @param id 11-bit identifier (0..0x7FF), or a 29-bit one when @p extended
 * @param data up to 8 payload bytes; the DLC is their count
 * @param extended set CAN_EFF_FLAG
 * @throws CanError(kInvalidArgument) if the id or the length is out of range
 */
Frame makeFrame(uint32_t id, std::initializer_list<uint8_t> data, bool extended = false);
/** @copydoc makeFrame */
Frame makeFrame(uint32_t id, const uint8_t* data, uint8_t dlc, bool extended = false);

/** @brief The identifier without the flag bits (11 or 29 bits). */
inline uint32_t frameId(const Frame& f) {
  return (f.can_id & CAN_EFF_FLAG) ? (f.can_id & CAN_EFF_MASK) : (f.can_id & CAN_SFF_MASK);
}
/** @brief True for a 29-bit identifier frame. */
inline bool isExtended(const Frame& f) { return (f.can_id & CAN_EFF_FLAG) != 0; }
/** @brief True for a remote (RTR) frame. */
inline bool isRemote(const Frame& f) { return (f.can_id & CAN_RTR_FLAG) != 0; }
/** @brief True for an error frame (CAN_ERR_FLAG). */
inline bool isErrorFrame(const Frame& f) { return (f.can_id & CAN_ERR_FLAG) != 0; }

/** @brief Byte-wise equality of id, DLC and the first DLC data bytes. */
bool sameFrame(const Frame& a, const Frame& b);

/** @brief candump-like text: `141#A400320010270000`, `1F0AAAAA#`, `141#R`, `ERR:20000040#...`. */
std::string toString(const Frame& f);

/** @brief Meaning of an error frame (linux/can/error.h classes), decoded from can_id and data. */
struct ErrorFrameInfo {
  uint32_t classes = 0;        ///< CAN_ERR_* class bits of can_id (CAN_ERR_BUSOFF, CAN_ERR_CRTL, ...)
  bool bus_off = false;        ///< CAN_ERR_BUSOFF: the controller went bus-off
  bool restarted = false;      ///< CAN_ERR_RESTARTED: the controller restarted after bus-off
  bool error_passive = false;  ///< CAN_ERR_CRTL with an error-passive state in data[1]
  bool no_ack = false;         ///< CAN_ERR_ACK: nobody acknowledged a frame
  /** @brief A one-line description such as "bus-off" or "controller: rx error passive". */
  std::string describe() const;
};

/** @brief Decodes an error frame; all fields false for a non-error frame. */
ErrorFrameInfo decodeErrorFrame(const Frame& f);

/**
 * @brief Builds the error frame a controller reports on bus-off (or on restart when @p restarted).
 *
 * Used by the simulator's fault injection so endpoints see exactly what SocketCAN delivers.
 */
Frame makeBusOffFrame(bool restarted = false);

/**
 * @brief Acceptance filters with SocketCAN CAN_RAW_FILTER semantics, applied in user space by the
 *        backends that have no kernel filter (sim, socketcand).
 *
 * A frame passes when any filter matches: `(rx_id & mask) == (filter_id & mask)`, inverted when the
 * filter's can_id has CAN_INV_FILTER. No filters at all means "receive nothing"; the default is one
 * filter {0, 0} which receives everything, as a fresh CAN_RAW socket does.
 */
class FrameFilter {
 public:
  FrameFilter() : filters_{{0, 0}} {}
  /** @brief Replaces the filter list (an empty list receives no data frames). */
  void set(std::vector<struct can_filter> filters) { filters_ = std::move(filters); }
  /** @brief True if the data/remote frame passes. Error frames are not filtered here. */
  bool accepts(const Frame& f) const;
  /** @brief The current list. */
  const std::vector<struct can_filter>& filters() const { return filters_; }

 private:
  std::vector<struct can_filter> filters_;
};

}  // namespace snake_can
