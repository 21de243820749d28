#include <snake_can/can_error.h>

#include <cstring>

namespace snake_can {

const char* toString(CanStatus status) {
  switch (status) {
    case CanStatus::kOk: return "ok";
    case CanStatus::kTimeout: return "timeout";
    case CanStatus::kErrorFrame: return "error frame";
    case CanStatus::kBusOff: return "bus-off";
    case CanStatus::kBufferFull: return "transmit buffer full";
    case CanStatus::kInterfaceDown: return "interface down";
    case CanStatus::kClosed: return "connection closed";
    case CanStatus::kUnsupported: return "unsupported";
    case CanStatus::kInvalidArgument: return "invalid argument";
    case CanStatus::kProtocolError: return "protocol error";
    case CanStatus::kIoError: return "i/o error";
  }
  return "unknown";
}

CanError::CanError(CanStatus status, const std::string& what)
    : std::runtime_error(std::string(toString(status)) + ": " + what), status_(status) {}

void throwSystemError(CanStatus status, const std::string& what, int err) {
  throw CanError(status, what + ": " + std::strerror(err));
}

}  // namespace snake_can
