// Generic IK plugin test, driven by rostest parameters (test/ik_plugin.test): ~plugin names the plugin to load,
// ~arm_yaml the arm geometry.  Every plugin gets the same seeds and targets: poses the tip reaches by advancing the
// seed along its own spine, which all three solvers can reach (FTL by feeding, the hybrid by sliding its spine part,
// the pseudo-inverse freely).
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <snake_msgs/IkStatus.h>
#include <pluginlib/class_loader.hpp>

#include "snake_ik/conversions.h"
#include "snake_ik/ik_solver_plugin.h"
#include "snake_kinematics/ftl.h"
#include "snake_kinematics/kinematics.h"
#include "snake_kinematics/spine.h"

namespace sk = snake_kinematics;

namespace {

std::string g_plugin;
std::string g_arm_yaml;

pluginlib::ClassLoader<snake_ik::IkSolverPlugin>& loader() {
  static pluginlib::ClassLoader<snake_ik::IkSolverPlugin> l("snake_ik", "snake_ik::IkSolverPlugin");
  return l;
}

struct Case {
  sk::DofVector seed;
  std::shared_ptr<const sk::CubicBSpline> spine;
  sk::Pose target;
  double advance;
};

class IkPluginTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(g_plugin.empty()) << "parameter ~plugin not set";
    model_ = sk::loadArmModel(g_arm_yaml);
    solver_ = loader().createUniqueInstance(g_plugin);
    solver_->initialize(g_arm_yaml, ros::NodeHandle("~"));
  }

  /// Seeds bent by up to 12 deg per joint at feed 0.1 m; targets 30, 100 and 250 mm further along their spines.
  std::vector<Case> cases() const {
    sk::FtlOptions exact;
    exact.tip_tolerance = 1e-8;
    exact.intersection_tolerance = 1e-8;
    const sk::FtlSolver ftl(model_, exact);
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> joint(-12.0 * M_PI / 180, 12.0 * M_PI / 180);
    std::vector<Case> out;
    for (int k = 0; k < 4; ++k) {
      sk::DofVector seed = sk::DofVector::Zero();
      seed[sk::kFeedIndex] = 0.1;
      for (int i = 1; i < sk::kNumDof; ++i) seed[i] = joint(rng);
      auto spine = std::make_shared<const sk::CubicBSpline>(sk::spineFromConfiguration(model_, seed));
      for (double d : {0.03, 0.10, 0.25}) {
        const sk::FtlResult r = ftl.advance(*spine, seed, d);
        EXPECT_EQ(r.status, sk::FtlStatus::kSuccess) << "fixture: " << sk::toString(r.status);
        out.push_back(Case{seed, spine, sk::forwardKinematics(model_, r.solution), d});
      }
    }
    return out;
  }

  sk::ArmModel model_;
  pluginlib::UniquePtr<snake_ik::IkSolverPlugin> solver_;
};

}  // namespace

TEST_F(IkPluginTest, NameMatchesTheRegisteredClass) { EXPECT_EQ("snake_ik/" + solver_->solverName(), g_plugin); }

TEST_F(IkPluginTest, SolvesTheSameTargetsAsEveryOtherPlugin) {
  int k = 0;
  for (const Case& c : cases()) {
    snake_ik::IkRequest request;
    request.target = c.target;
    request.seed = c.seed;
    if (k++ % 2) request.spine = c.spine;  // explicit spine half the time; the seed's own spine otherwise
    const snake_ik::IkReply reply = solver_->solve(request);
    EXPECT_TRUE(reply.success()) << g_plugin << " advance " << c.advance << ": "
                                 << snake_ik::msgStatusName(reply.status) << " " << reply.message << " ("
                                 << reply.position_error * 1e3 << " mm, " << reply.orientation_error * 180 / M_PI
                                 << " deg)";
    EXPECT_TRUE(model_.withinLimits(reply.solution));
    // Independent check of the reply's claims.
    const sk::Pose reached = sk::forwardKinematics(model_, reply.solution);
    const double pos = (reached.translation() - c.target.translation()).norm();
    const double ori = sk::rotationDistance(reached, c.target);
    EXPECT_NEAR(reply.position_error, pos, 1e-12);
    EXPECT_NEAR(reply.orientation_error, ori, 1e-12);
    if (reply.success()) {
      EXPECT_LE(pos, 0.05e-3);
      EXPECT_LE(ori, 0.05 * M_PI / 180);
    }
    EXPECT_GT(reply.solve_time, 0.0);
    EXPECT_LT(reply.solve_time, 1.0);
  }
}

TEST_F(IkPluginTest, LooserTolerancesAreHonoured) {
  const Case c = cases().back();
  snake_ik::IkRequest request;
  request.target = c.target;
  request.target.translation().z() += 0.5e-3;  // 0.5 mm off every spine point: needs a 1 mm tolerance for FTL
  request.seed = c.seed;
  request.position_tolerance = 1e-3;
  request.orientation_tolerance = 0.5 * M_PI / 180;
  const snake_ik::IkReply reply = solver_->solve(request);
  EXPECT_TRUE(reply.success()) << snake_ik::msgStatusName(reply.status) << " " << reply.message;
  EXPECT_LE(reply.position_error, 1e-3);
}

TEST_F(IkPluginTest, RejectsInvalidInput) {
  const Case c = cases().front();
  snake_ik::IkRequest request;
  request.target = c.target;
  request.seed = c.seed;
  request.target.translation().x() = NAN;
  EXPECT_EQ(solver_->solve(request).status, snake_msgs::IkStatus::INVALID_INPUT);
  request.target = c.target;
  request.target.linear() *= 2.0;  // not a rotation
  EXPECT_EQ(solver_->solve(request).status, snake_msgs::IkStatus::INVALID_INPUT);
  request.target = c.target;
  request.seed[5] = 1.0;  // beyond 30 deg
  const snake_ik::IkReply reply = solver_->solve(request);
  EXPECT_EQ(reply.status, snake_msgs::IkStatus::INVALID_INPUT);
  EXPECT_FALSE(reply.message.empty());
  request.seed = c.seed;
  request.position_tolerance = -1.0;
  EXPECT_EQ(solver_->solve(request).status, snake_msgs::IkStatus::INVALID_INPUT);
}

TEST_F(IkPluginTest, UnreachableTargetFailsWithinLimits) {
  const Case c = cases().front();
  snake_ik::IkRequest request;
  request.seed = c.seed;
  request.target = c.target;
  request.target.translation() += Eigen::Vector3d(2.0, 1.0, -1.0);  // far outside the 1.2 m arm's reach
  const snake_ik::IkReply reply = solver_->solve(request);
  EXPECT_FALSE(reply.success());
  EXPECT_TRUE(reply.status == snake_msgs::IkStatus::UNREACHABLE || reply.status == snake_msgs::IkStatus::NO_PROGRESS ||
              reply.status == snake_msgs::IkStatus::MAX_ITERATIONS)
      << snake_ik::msgStatusName(reply.status);
  EXPECT_TRUE(model_.withinLimits(reply.solution));
  EXPECT_GT(reply.position_error, 1.0);
}

TEST(IkPluginInit, InvalidParameterAndModelAreNamed) {
  pluginlib::UniquePtr<snake_ik::IkSolverPlugin> solver = loader().createUniqueInstance(g_plugin);
  try {
    solver->initialize(g_arm_yaml, ros::NodeHandle("~bad"));
    ADD_FAILURE() << "no exception for ~bad/max_iterations = 0";
  } catch (const snake_ik::PluginInitError& e) {
    EXPECT_EQ(e.key(), "max_iterations") << e.what();
  }
  EXPECT_THROW(solver->initialize("/nonexistent/arm.yaml", ros::NodeHandle("~")), snake_ik::PluginInitError);
  // Not initialised: every request is refused rather than answered with a default model.
  snake_ik::IkRequest request;
  EXPECT_EQ(loader().createUniqueInstance(g_plugin)->solve(request).status, snake_msgs::IkStatus::INVALID_INPUT);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_ik_plugin");
  ros::NodeHandle nh("~");
  nh.getParam("plugin", g_plugin);
  nh.getParam("arm_yaml", g_arm_yaml);
  return RUN_ALL_TESTS();
}
