// Pieces shared by the backends of CanBus (private to the library).
#pragma once

#include <snake_can/can_error.h>
#include <snake_can/can_frame.h>

#include <atomic>
#include <chrono>

namespace snake_can {
namespace detail {

/**
 * @brief Tracks bus-off from an error frame and says what read() reports for it.
 * @return kBusOff, kErrorFrame (a class the mask asks for) or kOk (not reported: read on)
 */
inline CanStatus classifyErrorFrame(const Frame& f, std::atomic<bool>& bus_off, can_err_mask_t mask) {
  const ErrorFrameInfo info = decodeErrorFrame(f);
  if (info.bus_off) bus_off = true;
  if (info.restarted) bus_off = false;
  if (info.bus_off) return CanStatus::kBusOff;
  return (info.classes & mask) ? CanStatus::kErrorFrame : CanStatus::kOk;
}

/** @brief Waits for @p events on @p fd until @p deadline; false on timeout; CanError(kIoError) if poll fails. */
bool waitFd(int fd, short events, std::chrono::steady_clock::time_point deadline);

}  // namespace detail
}  // namespace snake_can
