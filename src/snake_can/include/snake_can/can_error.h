/**
 * @file can_error.h
 * @brief Typed status and exception of the CAN layer: no bare integer codes leave snake_can.
 */
#pragma once

#include <stdexcept>
#include <string>

namespace snake_can {

/** @brief Outcome of a bus operation. */
enum class CanStatus {
  kOk,               ///< the operation succeeded (a frame was read or written)
  kTimeout,          ///< nothing arrived, or the frame could not be queued, within the timeout
  kErrorFrame,       ///< an error frame was received (see ErrorFrameInfo); the bus is still usable
  kBusOff,           ///< the controller is bus-off: nothing is sent until the bus restarts
  kBufferFull,       ///< the transmit queue is full (ENOBUFS)
  kInterfaceDown,    ///< the network interface is down (ENETDOWN)
  kClosed,           ///< the other end closed the connection (sim server or socketcand gone)
  kUnsupported,      ///< the backend cannot work on this machine (e.g. the kernel has no AF_CAN)
  kInvalidArgument,  ///< a malformed URI, frame or option
  kProtocolError,    ///< the peer broke the wire protocol (socketcand or sim records)
  kIoError,          ///< any other operating-system error
};

/** @brief Short lower-case name of a status, for logs and diagnostics. */
const char* toString(CanStatus status);

/** @brief Exception thrown by the CAN layer; carries the typed status and a message saying why. */
class CanError : public std::runtime_error {
 public:
  /**
   * @brief Builds the error.
   * @param status what went wrong
   * @param what human-readable detail (the URI, the system error text...)
   */
  CanError(CanStatus status, const std::string& what);
  /** @brief The typed status. */
  CanStatus status() const { return status_; }

 private:
  CanStatus status_;
};

/** @brief Throws CanError(status, what + ": " + strerror(err)); maps nothing itself. */
[[noreturn]] void throwSystemError(CanStatus status, const std::string& what, int err);

}  // namespace snake_can
