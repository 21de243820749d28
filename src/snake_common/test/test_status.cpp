#include "snake_common/status.h"

#include <gtest/gtest.h>

using snake_common::Fault;
using snake_common::FaultCode;
using snake_common::Status;

TEST(Status, OkAndError) {
  EXPECT_TRUE(Status::ok().isOk());
  EXPECT_TRUE(static_cast<bool>(Status()));
  EXPECT_EQ(Status().message(), "");
  const Status s = Status::error(FaultCode::kNoReply, "stopped answering (3 cycles)", "motor 25 (feed)", 25);
  EXPECT_FALSE(s.isOk());
  EXPECT_EQ(s.code(), FaultCode::kNoReply);
  EXPECT_EQ(s.fault().motor_id, 25);
  EXPECT_EQ(s.message(), "motor 25 (feed): stopped answering (3 cycles)");
  EXPECT_STREQ(snake_common::toString(s.code()), "no_reply");
}

TEST(Status, AFaultWithoutCodeIsNotSuccess) {
  const Status s{Fault{FaultCode::kNone, "broken", "", -1}};
  EXPECT_FALSE(s.isOk());
  EXPECT_EQ(s.code(), FaultCode::kInternal);
}
