#include "snake_common/options.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

using snake_common::OptionsError;
using snake_common::OptionsErrorKind;
using snake_common::OptionsReader;

namespace {

const char* kDoc = R"(
driver:
  rate: 100.0
  priority: 30
  name: arm
  enabled: true
  mode: fast
  ids: [1, 2, 3]
  feed:
    id: 25
    ratio: 0.5
  motors:
    - {id: 1, mirrored: false}
    - {id: 2, mirrored: true}
other:
  anything: 1
)";

template <class F>
OptionsError errorOf(F f) {
  try {
    f();
  } catch (const OptionsError& e) {
    return e;
  }
  ADD_FAILURE() << "no OptionsError";
  return OptionsError(OptionsErrorKind::kInvalid, "", "", "none");
}

}  // namespace

TEST(OptionsReader, ReadsEveryKindOfValue) {
  const OptionsReader r = OptionsReader::fromString(kDoc, "test.yaml", "driver");
  EXPECT_DOUBLE_EQ(r.getInRange("rate", 10, 500), 100.0);
  EXPECT_EQ(r.getInt("priority", 0, 99), 30);
  EXPECT_EQ(r.get<std::string>("name"), "arm");
  EXPECT_TRUE(r.get<bool>("enabled"));
  enum class Mode { kFast, kSlow };
  EXPECT_EQ(r.getChoice<Mode>("mode", {{"fast", Mode::kFast}, {"slow", Mode::kSlow}}), Mode::kFast);
  EXPECT_EQ(r.getList<int>("ids", 3), (std::vector<int>{1, 2, 3}));
  const OptionsReader feed = r.map("feed");
  EXPECT_EQ(feed.getInt("id", 1, 25), 25);
  EXPECT_DOUBLE_EQ(feed.getFinite("ratio"), 0.5);
  const auto motors = r.mapList("motors");
  ASSERT_EQ(motors.size(), 2u);
  EXPECT_TRUE(motors[1].get<bool>("mirrored"));
  EXPECT_EQ(motors[0].get<int>("id"), 1);
  motors[0].get<bool>("mirrored");
  motors[1].get<int>("id");
  EXPECT_EQ(r.get<double>("absent", 7.5), 7.5);
  EXPECT_NO_THROW(r.finish());  // "other" belongs to another reader of the file
}

TEST(OptionsReader, MissingKeyNamesFileAndPath) {
  const OptionsReader r = OptionsReader::fromString(kDoc, "test.yaml", "driver");
  const OptionsError e = errorOf([&] { r.map("feed").get<int>("motor_id"); });
  EXPECT_EQ(e.kind(), OptionsErrorKind::kMissing);
  EXPECT_EQ(e.file(), "test.yaml");
  EXPECT_EQ(e.keyPath(), "driver.feed.motor_id");
  EXPECT_NE(std::string(e.what()).find("test.yaml: driver.feed.motor_id: missing"), std::string::npos) << e.what();
}

TEST(OptionsReader, WrongTypeIsOneError) {
  const OptionsReader r = OptionsReader::fromString(kDoc, "t.yaml", "driver");
  EXPECT_EQ(errorOf([&] { r.get<double>("name"); }).kind(), OptionsErrorKind::kWrongType);
  EXPECT_EQ(errorOf([&] { r.getInt("rate", 0, 1000); }).kind(), OptionsErrorKind::kWrongType) << "100.0 as int";
  EXPECT_EQ(errorOf([&] { r.map("name"); }).keyPath(), "driver.name");
  EXPECT_EQ(errorOf([&] { r.getList<int>("feed"); }).kind(), OptionsErrorKind::kWrongType);
  EXPECT_EQ(errorOf([&] { r.getList<int>("ids", 4); }).kind(), OptionsErrorKind::kOutOfRange);
  const OptionsReader bad = OptionsReader::fromString("a: {ids: [1, x, 3]}", "t.yaml", "a");
  EXPECT_EQ(errorOf([&] { bad.getList<int>("ids"); }).keyPath(), "a.ids[1]");
}

TEST(OptionsReader, OutOfRangeNamesTheValue) {
  const OptionsReader r = OptionsReader::fromString("d: {rate: -5, nan: .nan, prio: 120, mode: fastt}", "t.yaml", "d");
  OptionsError e = errorOf([&] { r.getInRange("rate", 0, 100); });
  EXPECT_EQ(e.kind(), OptionsErrorKind::kOutOfRange);
  EXPECT_NE(std::string(e.what()).find("-5"), std::string::npos) << e.what();
  EXPECT_EQ(errorOf([&] { r.getInRange("nan", -1e9, 1e9); }).kind(), OptionsErrorKind::kOutOfRange);
  EXPECT_EQ(errorOf([&] { r.getFinite("nan"); }).kind(), OptionsErrorKind::kOutOfRange);
  EXPECT_EQ(errorOf([&] { r.getInt("prio", 0, 99); }).kind(), OptionsErrorKind::kOutOfRange);
  e = errorOf([&] { r.getChoice<int>("mode", {{"fast", 1}, {"slow", 2}}); });
  EXPECT_NE(std::string(e.what()).find("must be fast or slow, not 'fastt'"), std::string::npos) << e.what();
}

TEST(OptionsReader, FiniteListNamesTheItem) {
  const OptionsReader r =
      OptionsReader::fromString("d: {xyz: [1, 2.5, 3], bad: [0, .inf], word: [1, x]}", "t.yaml", "d");
  EXPECT_EQ(r.getFiniteList("xyz", 3), (std::vector<double>{1.0, 2.5, 3.0}));
  EXPECT_EQ(errorOf([&] { r.getFiniteList("xyz", 2); }).kind(), OptionsErrorKind::kOutOfRange);
  const OptionsError e = errorOf([&] { r.getFiniteList("bad"); });
  EXPECT_EQ(e.kind(), OptionsErrorKind::kOutOfRange);
  EXPECT_EQ(e.keyPath(), "d.bad[1]");
  EXPECT_EQ(errorOf([&] { r.getFiniteList("word"); }).kind(), OptionsErrorKind::kWrongType);
}

TEST(OptionsReader, PositiveAndNonEmpty) {
  const OptionsReader r =
      OptionsReader::fromString("d: {len: 0.5, zero: 0, neg: -1, inf: .inf, name: arm, empty: ''}", "t.yaml", "d");
  EXPECT_DOUBLE_EQ(r.getPositive("len"), 0.5);
  for (const char* key : {"zero", "neg", "inf"}) {
    const OptionsError e = errorOf([&] { r.getPositive(key); });
    EXPECT_EQ(e.kind(), OptionsErrorKind::kOutOfRange) << key;
    EXPECT_EQ(e.keyPath(), std::string("d.") + key);
  }
  EXPECT_DOUBLE_EQ(r.getNonNegative("zero"), 0.0);
  EXPECT_EQ(errorOf([&] { r.getNonNegative("neg"); }).keyPath(), "d.neg");
  EXPECT_EQ(errorOf([&] { r.getNonNegative("inf"); }).kind(), OptionsErrorKind::kOutOfRange);
  EXPECT_EQ(r.getNonEmpty("name"), "arm");
  EXPECT_EQ(errorOf([&] { r.getNonEmpty("empty"); }).kind(), OptionsErrorKind::kOutOfRange);
  EXPECT_EQ(errorOf([&] { r.getNonEmpty("absent"); }).kind(), OptionsErrorKind::kMissing);
}

TEST(OptionsReader, AMissingKeyNamesItsLikelyMisspelling) {
  const OptionsReader r =
      OptionsReader::fromString("d: {prot: 5600, host: a, max_misssed_cycles: 3, port_: 1}", "t.yaml", "d");
  EXPECT_EQ(r.get<std::string>("host"), "a");
  const OptionsError e = errorOf([&] { r.get<int>("port"); });
  EXPECT_EQ(e.kind(), OptionsErrorKind::kMissing);
  EXPECT_EQ(e.keyPath(), "d.port");
  EXPECT_NE(std::string(e.what()).find("the map has 'prot': a misspelling?"), std::string::npos) << e.what();
  // A key already read, or one too far from the missing name, is no suggestion.
  EXPECT_EQ(std::string(errorOf([&] { r.get<int>("hast"); }).what()).find("misspelling"), std::string::npos);
  EXPECT_EQ(std::string(errorOf([&] { r.get<int>("elements"); }).what()).find("misspelling"), std::string::npos);
  // Two edits on a long key; "host" is two edits from "port" and no suggestion for it.
  EXPECT_NE(std::string(errorOf([&] { r.get<int>("max_missed_cycles"); }).what()).find("'max_misssed_cycles'"),
            std::string::npos);
  EXPECT_EQ(std::string(errorOf([&] { r.get<int>("hast"); }).what()).find("'port_'"), std::string::npos);
}

TEST(OptionsReader, UnknownKeyAnywhereBelowIsRefused) {
  const OptionsReader r =
      OptionsReader::fromString("d: {max_missed_cycles: 3, max_misssed_cycles: 4, sub: {a: 1, b: 2}}", "t.yaml", "d");
  r.getInt("max_missed_cycles", 1, 100);
  const OptionsReader sub = r.map("sub");
  sub.get<int>("a");
  OptionsError e = errorOf([&] { r.finish(); });
  EXPECT_EQ(e.kind(), OptionsErrorKind::kUnknownKey);
  EXPECT_EQ(e.keyPath(), "d.max_misssed_cycles");
  r.ignore("max_misssed_cycles");
  e = errorOf([&] { r.finish(); });
  EXPECT_EQ(e.keyPath(), "d.sub.b");
  sub.ignore("b");
  EXPECT_NO_THROW(r.finish());
}

// The unknown-key error lists the keys the map accepts (those its loader read), so a user sees the valid ones.
TEST(OptionsReader, UnknownKeyListsTheValidKeysOfItsMap) {
  const OptionsReader r = OptionsReader::fromString("d: {rate: 1.0, thread: 2, sub: {a: 1, zz: 2}}", "t.yaml", "d");
  r.get<double>("rate");
  r.getInt("threads", 0, 64, 0);  // absent: default, still a valid key
  r.ignore("tile");
  EXPECT_FALSE(r.has("extra"));  // probed optional key (an absent map): valid too
  const OptionsReader sub = r.map("sub");
  sub.get<int>("a");
  OptionsError e = errorOf([&] { r.finish(); });
  EXPECT_EQ(e.kind(), OptionsErrorKind::kUnknownKey);
  EXPECT_EQ(e.keyPath(), "d.thread");
  EXPECT_EQ(e.reason(), "unknown key (valid keys of d: extra, rate, sub, threads, tile)") << e.what();
  r.ignore("thread");
  e = errorOf([&] { r.finish(); });
  EXPECT_EQ(e.keyPath(), "d.sub.zz");
  EXPECT_EQ(e.reason(), "unknown key (valid keys of d.sub: a)") << e.what();
  // A map nobody read from: no list to give.
  const OptionsReader top = OptionsReader::fromString("x: 1", "t.yaml");
  e = errorOf([&] { top.finish(); });
  EXPECT_EQ(e.reason(), "unknown key (this map takes no keys)") << e.what();
}

TEST(OptionsReader, SiblingMapsAreCheckedBySubtree) {
  const OptionsReader r = OptionsReader::fromString("d: {x: {a: 1}, xy: {b: 2}}", "t.yaml", "d");
  const OptionsReader x = r.map("x");
  x.get<int>("a");
  const OptionsReader xy = r.map("xy");
  EXPECT_NO_THROW(x.finish()) << "d.xy is not below d.x";
  EXPECT_EQ(errorOf([&] { r.finish(); }).keyPath(), "d.xy.b");
}

TEST(OptionsReader, FileErrors) {
  EXPECT_EQ(errorOf([] { OptionsReader::fromFile("/nonexistent/x.yaml"); }).kind(), OptionsErrorKind::kFile);
  const std::string path = testing::TempDir() + "/snake_common_bad.yaml";
  {
    std::ofstream f(path);
    f << "d: {a: [1, 2\n";
  }
  const OptionsError e = errorOf([&] { OptionsReader::fromFile(path); });
  EXPECT_EQ(e.kind(), OptionsErrorKind::kFile);
  EXPECT_EQ(e.file(), path);
  {
    std::ofstream f(path);
    f << "d: {a: 1}\n";
  }
  EXPECT_EQ(errorOf([&] { OptionsReader::fromFile(path, "driver"); }).keyPath(), "driver");
  EXPECT_EQ(OptionsReader::fromFile(path, "d").get<int>("a"), 1);
  std::remove(path.c_str());
  EXPECT_EQ(errorOf([] { OptionsReader::fromString("- 1\n- 2", "list.yaml"); }).kind(), OptionsErrorKind::kWrongType);
}

TEST(OptionsReader, NullValueIsMissing) {
  const OptionsReader r = OptionsReader::fromString("d: {port: }", "t.yaml", "d");
  EXPECT_EQ(errorOf([&] { r.get<int>("port"); }).kind(), OptionsErrorKind::kMissing);
  EXPECT_EQ(r.get<int>("port", 7), 7);
}

TEST(OptionsReader, RequireAndWithFile) {
  const OptionsError e = errorOf([] { snake_common::require(false, "driver.rate", "must be > 0"); });
  EXPECT_EQ(std::string(e.what()), "driver.rate: must be > 0");
  EXPECT_EQ(std::string(e.withFile("a.yaml").what()), "a.yaml: driver.rate: must be > 0");
  EXPECT_NO_THROW(snake_common::require(true, "x", "y"));
}
