/**
 * @file decoded.h
 * @brief Result of decoding a received frame: a value, or the typed reason it was rejected.
 */
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace snake_can {

/** @brief Why a frame was rejected. */
enum class DecodeError {
  kNone,             ///< decoded
  kNotOurs,          ///< the id does not belong to this protocol or device (an 11-bit id outside its range)
  kWrongFormat,      ///< remote, extended or error frame where a data frame is required
  kWrongLength,      ///< DLC is not the protocol's (8 for RMD-L and the brake controller)
  kUnknownCommand,   ///< the command byte is not one this codec knows
  kBadValue,         ///< a field is outside its documented range (e.g. iq beyond +/-2048, encoder > 16383)
  kUnexpectedReply,  ///< a well-formed reply to a command that was not sent (or from another motor)
};

/** @brief Short name of a DecodeError. */
const char* toString(DecodeError e);

/**
 * @brief A decoded value or a rejection reason; never both.
 * @tparam T the decoded message type
 */
template <class T>
class Decoded {
 public:
  /** @brief A successful decode. */
  static Decoded ok(T value) { return Decoded(std::move(value)); }
  /** @brief A rejection with a reason that names the offending field. */
  static Decoded reject(DecodeError error, std::string reason) { return Decoded(error, std::move(reason)); }

  /** @brief True when a value is present. */
  bool ok() const { return error_ == DecodeError::kNone; }
  explicit operator bool() const { return ok(); }
  /** @brief The value; throws std::logic_error with the reason when the frame was rejected. */
  const T& value() const {
    if (!ok()) throw std::logic_error("rejected frame used: " + reason_);
    return value_;
  }
  /** @brief The rejection kind (kNone when ok()). */
  DecodeError error() const { return error_; }
  /** @brief Human-readable reason of the rejection (empty when ok()). */
  const std::string& reason() const { return reason_; }

 private:
  explicit Decoded(T value) : value_(std::move(value)) {}
  Decoded(DecodeError error, std::string reason) : error_(error), reason_(std::move(reason)) {}
  T value_{};
  DecodeError error_ = DecodeError::kNone;
  std::string reason_;
};

}  // namespace snake_can
