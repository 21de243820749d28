/**
 * @file errors.h
 * @brief Typed errors of the snake_world core library.
 */
#ifndef SNAKE_WORLD_ERRORS_H
#define SNAKE_WORLD_ERRORS_H

#include <stdexcept>
#include <string>

#include <snake_common/options.h>

namespace snake_world {

/**
 * @brief An options struct or a node parameter has a missing, malformed or out-of-range value (scene files fail
 *        with the snake_common::OptionsError their reader throws; this is the same error without a file).
 *
 * what() is "<key>: <reason>", the key with its full path, e.g. "~horizontal_fov_deg".
 */
class ConfigError : public snake_common::OptionsError {
 public:
  /**
   * @brief Builds the error.
   * @param key full path of the offending key
   * @param reason what is wrong with it
   */
  ConfigError(const std::string& key, const std::string& reason)
      : snake_common::OptionsError(snake_common::OptionsErrorKind::kOutOfRange, "", key, reason) {}
  /// @brief Full path of the offending key.
  const std::string& key() const { return keyPath(); }
};

/// @brief A library call failed at run time (Embree device, mesh import); what() says which and why.
class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace snake_world

#endif  // SNAKE_WORLD_ERRORS_H
