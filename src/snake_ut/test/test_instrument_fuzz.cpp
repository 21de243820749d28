/**
 * @file test_instrument_fuzz.cpp
 * @brief Runs the libFuzzer target of the instrument stream parser for a bounded number of inputs, starting from
 *        the committed seed corpus; fails on a crash, a sanitizer report (ASan, UBSan) or a leak. Skips, saying
 *        why, where the fuzzer could not be built (no clang with -fsanitize=fuzzer).
 */
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace {

/** @brief Runs @p command, returns its exit status and fills @p output with stdout + stderr. */
int run(const std::string& command, std::string* output) {
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) output->append(buf, n);
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

TEST(InstrumentFuzz, ParserSurvivesBoundedRun) {
  const std::string fuzzer = SNAKE_UT_FUZZER;
  if (fuzzer.empty()) GTEST_SKIP() << "instrument parser fuzzer not built: " << SNAKE_UT_FUZZ_SKIP;
  ASSERT_TRUE(std::filesystem::exists(fuzzer)) << fuzzer;
  const std::filesystem::path corpus = SNAKE_UT_FUZZ_CORPUS;
  ASSERT_TRUE(std::filesystem::is_directory(corpus)) << corpus;
  ASSERT_GE(std::distance(std::filesystem::directory_iterator(corpus), std::filesystem::directory_iterator()), 5);
  // New inputs go to a scratch directory; the committed seeds are only read.
  const std::filesystem::path work = SNAKE_UT_FUZZ_WORK;
  std::filesystem::remove_all(work);
  std::filesystem::create_directories(work);
  std::string output;
  const int rc = run("ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=halt_on_error=1 " + fuzzer +
                         " -runs=200000 -max_total_time=120 -max_len=8192 -rss_limit_mb=2048 -timeout=10"
                         " -print_final_stats=1 " +
                         work.string() + " " + corpus.string(),
                     &output);
  const std::string tail = output.size() > 6000 ? output.substr(output.size() - 6000) : output;
  EXPECT_EQ(rc, 0) << tail;
  EXPECT_EQ(output.find("ERROR: AddressSanitizer"), std::string::npos) << tail;
  EXPECT_EQ(output.find("ERROR: LeakSanitizer"), std::string::npos) << tail;
  EXPECT_EQ(output.find("runtime error:"), std::string::npos) << tail;
  EXPECT_NE(output.find("Done "), std::string::npos) << tail;
  std::printf("%s\n", tail.substr(tail.size() > 800 ? tail.size() - 800 : 0).c_str());
}
