#include "snake_common/joint_state.h"

#include <gtest/gtest.h>

#include <cmath>

using snake_common::JointStateError;
using snake_common::makeJointState;
using snake_common::positionsByName;

TEST(JointState, PositionsByNameInAnyOrder) {
  sensor_msgs::JointState js = makeJointState({"b", "extra", "a"}, {2.0, 9.0, 1.0});
  EXPECT_EQ(positionsByName(js, {"a", "b"}), (std::vector<double>{1.0, 2.0}));
}

TEST(JointState, ErrorsNameTheJoint) {
  sensor_msgs::JointState js = makeJointState({"a", "b"}, {1.0, NAN});
  try {
    positionsByName(js, {"a", "b"});
    FAIL();
  } catch (const JointStateError& e) {
    EXPECT_NE(std::string(e.what()).find("'b'"), std::string::npos);
  }
  EXPECT_THROW(positionsByName(js, {"c"}), JointStateError);
  js = makeJointState({"a", "a"}, {1.0, 2.0});
  EXPECT_THROW(positionsByName(js, {"a"}), JointStateError);
  js.position.pop_back();
  EXPECT_THROW(positionsByName(js, {"a"}), JointStateError);
  EXPECT_THROW(makeJointState({"a", "b"}, {1.0}), JointStateError);
  EXPECT_THROW(makeJointState({"a"}, {1.0}, {1.0, 2.0}), JointStateError);
}
