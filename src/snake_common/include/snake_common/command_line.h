/**
 * @file command_line.h
 * @brief Strict command-line flags for the workspace's programs: a bad value is an error naming the flag and the
 *        value ("--bitrate: 'abc' is not a number"), never a silent 0 from atoi/atof or a bare "stoi".
 *
 * Usage:
 * @code
 *   snake_common::CommandLine cl(argc, argv);
 *   try {
 *     while (cl.next()) {
 *       if (cl.is("--socket")) o.socket_path = cl.value();
 *       else if (cl.is("--bitrate")) o.bitrate = cl.number(1.0, 1e7);
 *       else if (cl.is("--realtime-priority")) priority = static_cast<int>(cl.integer(0, 99));
 *       else cl.unknown();
 *     }
 *   } catch (const snake_common::FlagError& e) { ... e.what() ... exit(2) }
 * @endcode
 */
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace snake_common {

/** @brief One bad flag. what() is "<flag>: '<value>' <reason>", or "<flag>: <reason>" without a value. */
class FlagError : public std::invalid_argument {
 public:
  /**
   * @param flag the flag as written ("--bitrate"), or a positional argument's name
   * @param value the value given ("" when there was none)
   * @param reason what is wrong with it, in words ("is not a number")
   */
  FlagError(std::string flag, std::string value, std::string reason);
  const std::string& flag() const { return flag_; }
  const std::string& value() const { return value_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string flag_;
  std::string value_;
  std::string reason_;
};

/**
 * @brief The whole of @p text as a finite number in [@p min, @p max].
 * @throws FlagError naming @p flag and @p text otherwise (trailing characters, empty, NaN, out of range)
 */
double parseFlagNumber(const std::string& flag, const std::string& text, double min, double max);

/**
 * @brief The whole of @p text as a decimal integer in [@p min, @p max].
 * @throws FlagError naming @p flag and @p text otherwise
 */
long long parseFlagInteger(const std::string& flag, const std::string& text, long long min, long long max);

/**
 * @brief A comma-separated list of decimal integers, each in [@p min, @p max] ("3,7"; at least one).
 * @throws FlagError naming @p flag and @p text, and the bad item
 */
std::vector<int> parseFlagIntegers(const std::string& flag, const std::string& text, int min, int max);

/** @brief Walks argv flag by flag; the values are taken and checked by the caller's choice of accessor. */
class CommandLine {
 public:
  /** @brief Reads argv[1 .. argc-1] (argv[0] is the program). */
  CommandLine(int argc, char** argv);

  /** @brief Moves to the next argument; false when there is none left. */
  bool next();
  /** @brief The current argument. */
  const std::string& flag() const { return flag_; }
  /** @brief True when the current argument is @p name. */
  bool is(const char* name) const { return flag_ == name; }

  /** @brief Takes the argument after the flag as its value. @throws FlagError when there is none */
  std::string value();
  /** @brief value() as a number in [min, max] (parseFlagNumber). */
  double number(double min, double max);
  /** @brief value() as an integer in [min, max] (parseFlagInteger). */
  long long integer(long long min, long long max);
  /** @brief value() as a comma-separated integer list (parseFlagIntegers). */
  std::vector<int> integers(int min, int max);
  /** @brief Refuses the current argument as an unknown option. @throws FlagError always */
  [[noreturn]] void unknown() const;

 private:
  std::vector<std::string> args_;
  std::size_t next_ = 0;
  std::string flag_;
};

}  // namespace snake_common
