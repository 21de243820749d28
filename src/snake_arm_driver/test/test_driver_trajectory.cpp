// Trajectory validation and interpolation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <snake_arm_driver/trajectory.h>
#include <snake_kinematics/arm_model.h>

using namespace snake_arm_driver;

namespace {

class TrajectoryTest : public ::testing::Test {
 protected:
  void SetUp() override { model_ = snake_kinematics::loadArmModel(SNAKE_ARM_YAML); }
  snake_kinematics::ArmModel model_;
  TrajectoryError error_ = TrajectoryError::kNone;
  std::string message_;
};

TEST_F(TrajectoryTest, InterpolatesThroughEveryPointFromTheStart) {
  DofVector start = DofVector::Zero();
  start[3] = 0.03;  // snake_joint_3: not named by the goal
  start[4] = 0.05;  // snake_joint_4: named
  Trajectory t;
  std::vector<RawPoint> pts(2);
  pts[0].time_from_start = 2.0;
  pts[0].positions = {0.1, -0.2};
  pts[1].time_from_start = 5.0;
  pts[1].positions = {0.2, 0.1};
  ASSERT_TRUE(t.build(model_, {"snake_joint_1", "snake_joint_4"}, pts, start, &error_, &message_)) << message_;
  EXPECT_DOUBLE_EQ(t.duration(), 5.0);
  EXPECT_NEAR(t.sample(0.0)[4], 0.05, 1e-12);  // starts where the arm is (snake_joint_4 is index 4)
  EXPECT_NEAR(t.sample(2.0)[1], 0.1, 1e-12);
  EXPECT_NEAR(t.sample(2.0)[4], -0.2, 1e-12);
  EXPECT_NEAR(t.sample(5.0)[1], 0.2, 1e-12);
  EXPECT_NEAR(t.sample(9.0)[4], 0.1, 1e-12);   // holds the goal after the end
  EXPECT_NEAR(t.sample(3.0)[3], 0.03, 1e-12);  // joints not named keep their start value
  DofVector v;
  t.sample(0.0, &v);
  EXPECT_NEAR(v.norm(), 0.0, 1e-12);  // at rest at both ends
  t.sample(5.0, &v);
  EXPECT_NEAR(v.norm(), 0.0, 1e-12);
  // The interpolated velocity is the derivative of the position.
  DofVector a, b;
  const double h = 1e-6;
  a = t.sample(3.3 - h);
  b = t.sample(3.3 + h);
  t.sample(3.3, &v);
  EXPECT_LT(((b - a) / (2 * h) - v).norm(), 1e-6);
  EXPECT_EQ(t.named()[1], true);
  EXPECT_EQ(t.named()[2], false);
}

TEST_F(TrajectoryTest, UsesGivenVelocities) {
  Trajectory t;
  std::vector<RawPoint> pts(2);
  pts[0].time_from_start = 1.0;
  pts[0].positions = {0.1};
  pts[0].velocities = {0.05};
  pts[1].time_from_start = 2.0;
  pts[1].positions = {0.2};
  pts[1].velocities = {0.0};
  ASSERT_TRUE(t.build(model_, {"snake_joint_2"}, pts, DofVector::Zero(), &error_, &message_)) << message_;
  DofVector v;
  t.sample(1.0 + 1e-9, &v);
  EXPECT_NEAR(v[2], 0.05, 1e-6);
}

TEST_F(TrajectoryTest, RefusesWhatTheArmCannotDo) {
  Trajectory t;
  std::vector<RawPoint> pts(1);
  pts[0].time_from_start = 1.0;
  pts[0].positions = {0.7};  // beyond +30 deg
  EXPECT_FALSE(t.build(model_, {"snake_joint_5"}, pts, DofVector::Zero(), &error_, &message_));
  EXPECT_EQ(error_, TrajectoryError::kInvalidGoal);
  EXPECT_NE(message_.find("snake_joint_5"), std::string::npos) << message_;

  pts[0].positions = {0.1};
  EXPECT_FALSE(t.build(model_, {"elbow_joint"}, pts, DofVector::Zero(), &error_, &message_));
  EXPECT_EQ(error_, TrajectoryError::kInvalidJoints);
  EXPECT_FALSE(t.build(model_, {"snake_joint_1", "snake_joint_1"}, {}, DofVector::Zero(), &error_, &message_));
  EXPECT_EQ(error_, TrajectoryError::kInvalidJoints);

  std::vector<RawPoint> back(2);
  back[0].time_from_start = 2.0;
  back[0].positions = {0.1};
  back[1].time_from_start = 1.0;
  back[1].positions = {0.2};
  EXPECT_FALSE(t.build(model_, {"snake_joint_1"}, back, DofVector::Zero(), &error_, &message_));
  EXPECT_NE(message_.find("increase"), std::string::npos);

  // A first point at t = 0 away from the current position would be a step.
  pts[0].time_from_start = 0.0;
  pts[0].positions = {0.2};
  EXPECT_FALSE(t.build(model_, {"snake_joint_3"}, pts, DofVector::Zero(), &error_, &message_));
  EXPECT_NE(message_.find("current position"), std::string::npos) << message_;
  pts[0].positions = {0.0};
  EXPECT_TRUE(t.build(model_, {"snake_joint_3"}, pts, DofVector::Zero(), &error_, &message_)) << message_;
  pts[0].time_from_start = 1.0;

  pts[0].positions = {std::nan("")};
  EXPECT_FALSE(t.build(model_, {"snake_joint_1"}, pts, DofVector::Zero(), &error_, &message_));
  pts[0].positions = {0.1, 0.2};
  EXPECT_FALSE(t.build(model_, {"snake_joint_1"}, pts, DofVector::Zero(), &error_, &message_));
  pts[0].positions = {0.9};  // feed beyond 0.5 m
  EXPECT_FALSE(t.build(model_, {"feed_joint"}, pts, DofVector::Zero(), &error_, &message_));
  EXPECT_NE(message_.find("feed_joint"), std::string::npos);
}

// Points (10 s, 0.45 rad, v 0.08) and (20 s, 0.50 rad, v 0) on snake_joint_16 swing to 0.583 rad in between: the
// waypoints are inside the +-30 deg limit but the path the driver would run is not.
TEST_F(TrajectoryTest, RefusesGivenVelocitiesThatSwingPastALimit) {
  std::vector<RawPoint> pts(2);
  pts[0].time_from_start = 10.0;
  pts[0].positions = {0.45};
  pts[0].velocities = {0.08};
  pts[1].time_from_start = 20.0;
  pts[1].positions = {0.50};
  pts[1].velocities = {0.0};
  Trajectory t;
  EXPECT_FALSE(t.build(model_, {"snake_joint_16"}, pts, DofVector::Zero(), &error_, &message_));
  EXPECT_EQ(error_, TrajectoryError::kInvalidGoal);
  EXPECT_NE(message_.find("snake_joint_16"), std::string::npos) << message_;
  EXPECT_NE(message_.find("interpolated path"), std::string::npos) << message_;
  // The same points at a velocity that keeps the piece inside the limit are taken.
  pts[0].velocities = {0.005};
  EXPECT_TRUE(t.build(model_, {"snake_joint_16"}, pts, DofVector::Zero(), &error_, &message_)) << message_;
}

double peakOf(const Trajectory& t, int dof) {
  double peak = 0.0;
  for (int i = 0; i <= 30000; ++i) peak = std::max(peak, std::fabs(t.sample(t.duration() * i / 30000.0)[dof]));
  return peak;
}

// Without velocities, (5 s, -0.5235), (15 s, 0.5235), (30 s, 0.5235) overshot to 0.542 rad with chord slopes; the
// estimated slopes now keep every piece between its waypoints.
TEST_F(TrajectoryTest, EstimatedVelocitiesDoNotOvershootAWaypoint) {
  std::vector<RawPoint> pts(3);
  pts[0].time_from_start = 5.0;
  pts[0].positions = {-0.5235};
  pts[1].time_from_start = 15.0;
  pts[1].positions = {0.5235};
  pts[2].time_from_start = 30.0;
  pts[2].positions = {0.5235};
  Trajectory t;
  ASSERT_TRUE(t.build(model_, {"snake_joint_16"}, pts, DofVector::Zero(), &error_, &message_)) << message_;
  EXPECT_LE(peakOf(t, 16), 0.5235 + 1e-12);
  EXPECT_NEAR(t.sample(15.0)[16], 0.5235, 1e-12);
}

TEST_F(TrajectoryTest, EveryEstimatedPieceStaysBetweenItsWaypoints) {
  std::srand(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<RawPoint> pts(6);
    double time = 0.0;
    for (auto& p : pts) {
      time += 0.2 + 3.0 * std::rand() / RAND_MAX;
      p.time_from_start = time;
      p.positions = {(2.0 * std::rand() / RAND_MAX - 1.0) * 0.5};
    }
    Trajectory t;
    ASSERT_TRUE(t.build(model_, {"snake_joint_7"}, pts, DofVector::Zero(), &error_, &message_)) << message_;
    const auto& times = t.times();
    for (size_t k = 1; k < times.size(); ++k) {
      const double a = t.sample(times[k - 1])[7], b = t.sample(times[k])[7];
      for (int i = 1; i < 100; ++i) {
        const double x = t.sample(times[k - 1] + (times[k] - times[k - 1]) * i / 100.0)[7];
        EXPECT_GE(x, std::min(a, b) - 1e-12);
        EXPECT_LE(x, std::max(a, b) + 1e-12);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
