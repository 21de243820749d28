/**
 * @file errors.h
 * @brief Typed exceptions of the snake_ut core library.
 *
 * Configuration errors are snake_common::OptionsError (snake_common/options.h): every loader reads its YAML through
 * snake_common::OptionsReader and every validate() throws through snake_common::require, so one error type names
 * the file (where there is one), the dotted key path and the reason. Catch snake_common::OptionsError.
 */
#pragma once

#include <snake_common/options.h>

#include <stdexcept>
#include <string>

namespace snake_ut {

/**
 * @brief An OptionsError built from a key and a reason, for code outside snake_ut that still throws it by hand
 *        (snake_ut itself throws snake_common::OptionsError). Catch snake_common::OptionsError, its base.
 */
class ConfigError : public snake_common::OptionsError {
 public:
  /**
   * @brief Builds the error (kind kInvalid, no file).
   * @param key dotted path of the offending key, e.g. "tfm.grid.nx"
   * @param reason what is wrong with it
   */
  ConfigError(const std::string& key, const std::string& reason)
      : snake_common::OptionsError(snake_common::OptionsErrorKind::kInvalid, "", key, reason) {}

  /** @brief The dotted key that failed validation (keyPath()). */
  const std::string& key() const { return keyPath(); }
};

/** @brief Data handed to an algorithm do not match its setup (sizes, sampling, ranges). */
class DataError : public std::runtime_error {
 public:
  /** @brief Builds the error. @param what description of the mismatch */
  explicit DataError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace snake_ut
