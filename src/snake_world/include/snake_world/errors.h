/**
 * @file errors.h
 * @brief Typed errors of the snake_world core library.
 */
#ifndef SNAKE_WORLD_ERRORS_H
#define SNAKE_WORLD_ERRORS_H

#include <stdexcept>
#include <string>

namespace snake_world {

/**
 * @brief A scene file or an options struct has a missing, malformed or out-of-range value.
 *
 * what() names the offending key with its full path, e.g. "scene.obstacles[2].hole_diameter".
 */
class ConfigError : public std::runtime_error {
 public:
  /**
   * @brief Builds the error.
   * @param key full path of the offending key
   * @param reason what is wrong with it
   */
  ConfigError(const std::string& key, const std::string& reason)
      : std::runtime_error("'" + key + "': " + reason), key_(key) {}
  /// @brief Full path of the offending key.
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

/// @brief A library call failed at run time (Embree device, mesh import); what() says which and why.
class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace snake_world

#endif  // SNAKE_WORLD_ERRORS_H
