/**
 * @file status.h
 * @brief Status and Fault: what a library call or a device reports, in place of bool + string returns and bare
 *        integer status codes. A Fault names its code, says what happened and names what it concerns (a motor,
 *        a bus, a field of a message).
 */
#pragma once

#include <string>
#include <utility>

namespace snake_common {

/** @brief Class of a fault; diagnostics and action results map from it. */
enum class FaultCode {
  kNone = 0,
  kInvalidArgument,  ///< a request or message field is malformed (NaN, wrong size, unknown name)
  kOutOfRange,       ///< a value is outside its limits (joint limit, speed limit, tolerance)
  kNotReady,         ///< the device or component cannot do this now (faulted, not homed, busy)
  kTimeout,          ///< something did not happen in time (a command stream, a reply, a goal)
  kNoReply,          ///< a device stopped answering
  kBus,              ///< the bus itself: bus-off, error frames, overload
  kDevice,           ///< a device reports an error of its own (over-temperature, under-voltage, encoder)
  kIo,               ///< a file or socket operation failed
  kInternal,         ///< a broken invariant (a bug)
};

/** @brief Stable name of a code ("no_reply", "bus", ...), for logs and diagnostics. */
const char* toString(FaultCode code);

/** @brief One fault: code, message, and the motor / bus / field it concerns. */
struct Fault {
  FaultCode code = FaultCode::kNone;
  std::string message;  ///< a sentence for a person
  std::string subject;  ///< what it concerns, e.g. "motor 25 (feed)", "bus", "points[3].positions"; may be empty
  int motor_id = -1;    ///< the motor concerned, -1 for none

  /** @brief "subject: message" (or the message alone). */
  std::string describe() const { return subject.empty() ? message : subject + ": " + message; }
};

/** @brief Success, or a Fault. */
class Status {
 public:
  /** @brief Success. */
  Status() = default;
  /** @brief A failed status carrying @p fault (its code must not be kNone). */
  explicit Status(Fault fault) : fault_(std::move(fault)) {
    if (fault_.code == FaultCode::kNone) fault_.code = FaultCode::kInternal;
  }
  static Status ok() { return Status(); }
  static Status error(FaultCode code, std::string message, std::string subject = "", int motor_id = -1) {
    return Status(Fault{code, std::move(message), std::move(subject), motor_id});
  }

  bool isOk() const { return fault_.code == FaultCode::kNone; }
  explicit operator bool() const { return isOk(); }
  FaultCode code() const { return fault_.code; }
  /** @brief The fault (code kNone on success). */
  const Fault& fault() const { return fault_; }
  /** @brief "" on success, else Fault::describe(). */
  std::string message() const { return isOk() ? std::string() : fault_.describe(); }

 private:
  Fault fault_;
};

}  // namespace snake_common
