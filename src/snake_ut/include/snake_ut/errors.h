/**
 * @file errors.h
 * @brief Typed exceptions of the snake_ut core library.
 */
#pragma once

#include <stdexcept>
#include <string>

namespace snake_ut {

/**
 * @brief A configuration value is missing, has the wrong type or is out of range.
 *
 * The message always starts with the dotted key (e.g. "probe.pitch"), which key() returns alone.
 */
class ConfigError : public std::runtime_error {
 public:
  /**
   * @brief Builds the error.
   * @param key dotted path of the offending key, e.g. "tfm.grid.nx"
   * @param reason what is wrong with it
   */
  ConfigError(const std::string& key, const std::string& reason)
      : std::runtime_error(key + ": " + reason), key_(key) {}

  /** @brief The dotted key that failed validation. */
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

/** @brief Data handed to an algorithm do not match its setup (sizes, sampling, ranges). */
class DataError : public std::runtime_error {
 public:
  /** @brief Builds the error. @param what description of the mismatch */
  explicit DataError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace snake_ut
