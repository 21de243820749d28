// Private helpers of snake_ut's validate() functions and of its loaders on snake_common::OptionsReader.
#pragma once

#include <snake_common/options.h>

#include <string>

namespace snake_ut {
namespace detail {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

inline std::string joinKey(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

using snake_common::require;

// Throws what snake_common::require throws (OptionsError kOutOfRange naming the key, no file).
[[noreturn]] inline void invalid(const std::string& key, const std::string& reason) {
  throw snake_common::OptionsError(snake_common::OptionsErrorKind::kOutOfRange, "", key, reason);
}

// Runs a validate() call for what `reader` loaded: its errors (which name no file) get the reader's file.
using snake_common::validateIn;

}  // namespace detail
}  // namespace snake_ut
