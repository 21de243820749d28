#include "snake_common/command_line.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace snake_common {

namespace {

std::string message(const std::string& flag, const std::string& value, const std::string& reason) {
  return value.empty() ? flag + ": " + reason : flag + ": '" + value + "' " + reason;
}

std::string range(double min, double max) {
  std::ostringstream s;
  s << "[" << min << ", " << max << "]";
  return s.str();
}

}  // namespace

FlagError::FlagError(std::string flag, std::string value, std::string reason)
    : std::invalid_argument(message(flag, value, reason)),
      flag_(std::move(flag)),
      value_(std::move(value)),
      reason_(std::move(reason)) {}

double parseFlagNumber(const std::string& flag, const std::string& text, double min, double max) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  // strtod skips leading blanks and takes "nan" / "inf": a flag value is the number alone, finite.
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0])) || end != begin + text.size() ||
      !std::isfinite(v) || errno == ERANGE)
    throw FlagError(flag, text, "is not a number");
  if (v < min || v > max) throw FlagError(flag, text, "is outside " + range(min, max));
  return v;
}

long long parseFlagInteger(const std::string& flag, const std::string& text, long long min, long long max) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(begin, &end, 10);
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0])) || end != begin + text.size() ||
      errno == ERANGE)
    throw FlagError(flag, text, "is not an integer");
  if (v < min || v > max)
    throw FlagError(flag, text, "is outside [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return v;
}

std::vector<int> parseFlagIntegers(const std::string& flag, const std::string& text, int min, int max) {
  std::vector<int> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    try {
      out.push_back(static_cast<int>(parseFlagInteger(flag, item, min, max)));
    } catch (const FlagError& e) {
      throw FlagError(flag, text,
                      "is not a comma-separated list of integers in [" + std::to_string(min) + ", " +
                          std::to_string(max) + "] (item '" + item + "' " + e.reason() + ")");
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

CommandLine::CommandLine(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) args_.emplace_back(argv[i]);
}

bool CommandLine::next() {
  if (next_ >= args_.size()) return false;
  flag_ = args_[next_++];
  return true;
}

std::string CommandLine::value() {
  if (next_ >= args_.size()) throw FlagError(flag_, "", "needs a value");
  return args_[next_++];
}

double CommandLine::number(double min, double max) {
  const std::string flag = flag_;
  return parseFlagNumber(flag, value(), min, max);
}

long long CommandLine::integer(long long min, long long max) {
  const std::string flag = flag_;
  return parseFlagInteger(flag, value(), min, max);
}

std::vector<int> CommandLine::integers(int min, int max) {
  const std::string flag = flag_;
  return parseFlagIntegers(flag, value(), min, max);
}

void CommandLine::unknown() const { throw FlagError(flag_, "", "unknown option"); }

}  // namespace snake_common
