#include "snake_common/command_line.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using snake_common::CommandLine;
using snake_common::FlagError;
using snake_common::parseFlagInteger;
using snake_common::parseFlagIntegers;
using snake_common::parseFlagNumber;

namespace {

/** The message of the FlagError that @p f throws ("" when it throws none). */
template <class F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const FlagError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CommandLine, NumbersAreTheWholeValueFiniteAndInRange) {
  EXPECT_DOUBLE_EQ(parseFlagNumber("--bitrate", "500000", 1.0, 1e7), 5e5);
  EXPECT_DOUBLE_EQ(parseFlagNumber("--p", "1e-3", 0.0, 1.0), 1e-3);
  EXPECT_EQ(errorOf([] { parseFlagNumber("--bitrate", "abc", 1.0, 1e7); }), "--bitrate: 'abc' is not a number");
  EXPECT_EQ(errorOf([] { parseFlagNumber("--bitrate", "12x", 1.0, 1e7); }), "--bitrate: '12x' is not a number");
  EXPECT_EQ(errorOf([] { parseFlagNumber("--bitrate", "", 1.0, 1e7); }), "--bitrate: is not a number");
  EXPECT_EQ(errorOf([] { parseFlagNumber("--p", "nan", 0.0, 1.0); }), "--p: 'nan' is not a number");
  EXPECT_EQ(errorOf([] { parseFlagNumber("--p", " 1", 0.0, 1.0); }), "--p: ' 1' is not a number");
  EXPECT_EQ(errorOf([] { parseFlagNumber("--p", "1.5", 0.0, 1.0); }), "--p: '1.5' is outside [0, 1]");
}

TEST(CommandLine, IntegersRefuseFractionsTrailingTextAndOverflow) {
  EXPECT_EQ(parseFlagInteger("--realtime-priority", "20", 0, 99), 20);
  EXPECT_EQ(parseFlagInteger("--n", "-3", -5, 5), -3);
  EXPECT_EQ(errorOf([] { parseFlagInteger("--realtime-priority", "abc", 0, 99); }),
            "--realtime-priority: 'abc' is not an integer");
  EXPECT_EQ(errorOf([] { parseFlagInteger("--n", "2.5", 0, 9); }), "--n: '2.5' is not an integer");
  EXPECT_EQ(errorOf([] { parseFlagInteger("--n", "99999999999999999999", 0, 9); }),
            "--n: '99999999999999999999' is not an integer");
  EXPECT_EQ(errorOf([] { parseFlagInteger("--realtime-priority", "100", 0, 99); }),
            "--realtime-priority: '100' is outside [0, 99]");
}

TEST(CommandLine, IntegerListsNameTheBadItem) {
  EXPECT_EQ(parseFlagIntegers("--silent", "3,7", 1, 32), (std::vector<int>{3, 7}));
  EXPECT_EQ(parseFlagIntegers("--silent", "5", 1, 32), (std::vector<int>{5}));
  EXPECT_EQ(errorOf([] { parseFlagIntegers("--silent", "3,x", 1, 32); }),
            "--silent: '3,x' is not a comma-separated list of integers in [1, 32] (item 'x' is not an integer)");
  EXPECT_NE(errorOf([] { parseFlagIntegers("--silent", "3,", 1, 32); }), "");
  EXPECT_NE(errorOf([] { parseFlagIntegers("--silent", "40", 1, 32); }).find("item '40' is outside [1, 32]"),
            std::string::npos);
}

TEST(CommandLine, WalksFlagsAndTakesTheirValues) {
  const char* argv[] = {"prog", "--socket", "/tmp/x.sock", "--bitrate", "250000", "--ids", "1,2", "--help"};
  CommandLine cl(8, const_cast<char**>(argv));
  ASSERT_TRUE(cl.next());
  EXPECT_TRUE(cl.is("--socket"));
  EXPECT_EQ(cl.value(), "/tmp/x.sock");
  ASSERT_TRUE(cl.next());
  EXPECT_DOUBLE_EQ(cl.number(1.0, 1e7), 250000.0);
  ASSERT_TRUE(cl.next());
  EXPECT_EQ(cl.integers(1, 32), (std::vector<int>{1, 2}));
  ASSERT_TRUE(cl.next());
  EXPECT_EQ(cl.flag(), "--help");
  EXPECT_FALSE(cl.next());
}

TEST(CommandLine, AMissingValueAndAnUnknownFlagAreNamed) {
  const char* argv[] = {"prog", "--wat", "--bitrate"};
  CommandLine cl(3, const_cast<char**>(argv));
  ASSERT_TRUE(cl.next());
  EXPECT_EQ(errorOf([&] { cl.unknown(); }), "--wat: unknown option");
  ASSERT_TRUE(cl.next());
  EXPECT_EQ(errorOf([&] { cl.number(1.0, 2.0); }), "--bitrate: needs a value");
  try {
    cl.unknown();
  } catch (const FlagError& e) {
    EXPECT_EQ(e.flag(), "--bitrate");
    EXPECT_EQ(e.value(), "");
    EXPECT_EQ(e.reason(), "unknown option");
  }
}
