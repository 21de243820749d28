/**
 * @file home_store.h
 * @brief The home file: the motor shaft angles of the arm's zero pose, written by ~home and read at start-up.
 *
 * Format (YAML, one key): `motor_zero_angles: [25 numbers]` (rad; cable motors 0..23, then the feed). The file is
 * read through snake_common::OptionsReader, so a wrong length, a value that is not a finite number or another key
 * is refused with the file and the key named.
 */
#pragma once

#include <snake_arm_driver/transmission.h>
#include <snake_common/status.h>

#include <string>

namespace snake_arm_driver {

class HomeStore {
 public:
  /** @param path the file ("~" expanded by the caller); empty = the zero pose is not persisted */
  explicit HomeStore(std::string path) : path_(std::move(path)) {}

  /**
   * @brief Reads the stored zero pose into @p zero (untouched unless it succeeds).
   * @return ok; kNotReady when there is no file to read (none configured, or never homed); kIo when the file cannot
   *         be read or is not YAML; kInvalidArgument when its content is wrong (the message names file and key)
   */
  snake_common::Status load(MotorVector* zero) const;
  /** @brief Writes @p zero. @return ok (also without a file: then nothing is written), or kIo naming the file */
  snake_common::Status save(const MotorVector& zero) const;

  const std::string& path() const { return path_; }
  bool persistent() const { return !path_.empty(); }

 private:
  std::string path_;
};

}  // namespace snake_arm_driver
