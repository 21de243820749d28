// openCanBusRetrying, the drivers' start-up: a bus that is not there yet is retried until the caller stops it; a
// URI no retry can cure fails at once.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "snake_can/can_bus.h"
#include "snake_can/can_error.h"

namespace sc = snake_can;

TEST(OpenCanBusRetrying, RetriesAMissingBusUntilTheCallerStops) {
  int asked = 0;
  int told = 0;
  std::string last;
  const auto bus = sc::openCanBusRetrying(
      "sim:///tmp/snake_can_test_no_such_bus.sock", [&] { return ++asked <= 3; },
      [&](const sc::CanError& e) {
        ++told;
        last = e.what();
      },
      std::chrono::milliseconds(1));
  EXPECT_EQ(bus, nullptr);
  EXPECT_EQ(asked, 4);  // three tries, then the caller said stop
  EXPECT_EQ(told, 3);
  EXPECT_NE(last.find("snake_can_test_no_such_bus.sock"), std::string::npos) << last;
}

TEST(OpenCanBusRetrying, ABadUriFailsAtOnce) {
  int told = 0;
  try {
    sc::openCanBusRetrying(
        "carrier-pigeon://coop", [] { return true; }, [&](const sc::CanError&) { ++told; },
        std::chrono::milliseconds(1));
    ADD_FAILURE() << "a bad URI was retried";
  } catch (const sc::CanError& e) {
    EXPECT_EQ(e.status(), sc::CanStatus::kInvalidArgument) << e.what();
  }
  EXPECT_EQ(told, 0);
}

TEST(OpenCanBusRetrying, AStopBeforeTheFirstTryOpensNothing) {
  EXPECT_EQ(sc::openCanBusRetrying("sim:///tmp/x.sock", [] { return false; }, {}), nullptr);
}
