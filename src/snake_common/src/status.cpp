#include "snake_common/status.h"

namespace snake_common {

const char* toString(FaultCode code) {
  switch (code) {
    case FaultCode::kNone: return "none";
    case FaultCode::kInvalidArgument: return "invalid_argument";
    case FaultCode::kOutOfRange: return "out_of_range";
    case FaultCode::kNotReady: return "not_ready";
    case FaultCode::kTimeout: return "timeout";
    case FaultCode::kNoReply: return "no_reply";
    case FaultCode::kBus: return "bus";
    case FaultCode::kDevice: return "device";
    case FaultCode::kIo: return "io";
    case FaultCode::kInternal: return "internal";
  }
  return "internal";
}

}  // namespace snake_common
