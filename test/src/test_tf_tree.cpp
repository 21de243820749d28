// rostest: description.launch publishes every interface frame, and the tf tree agrees with the D-H table of
// config/arm.yaml (read by the arm model's loader) for the joint values the launch file was given (~joints, the same
// map joint_state_publisher got).
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/master.h>
#include <ros/ros.h>
#include <ros/topic.h>
#include <sensor_msgs/PointCloud2.h>
#include <snake_kinematics/arm_model.h>
#include <std_msgs/UInt64.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace {

std::map<std::string, double> g_joints;
std::string g_arm_yaml;
std::vector<std::string> g_skip_frames;  ///< frames a launch file legitimately lacks (it says why)

double joint(const std::string& name) {
  auto it = g_joints.find(name);
  return it == g_joints.end() ? 0.0 : it->second;
}

class TfTree : public ::testing::Test {
 protected:
  TfTree() : listener_(buffer_) {}
  Eigen::Isometry3d lookup(const std::string& parent, const std::string& child) {
    std::string err;
    EXPECT_TRUE(buffer_.canTransform(parent, child, ros::Time(0), ros::Duration(15.0), &err))
        << parent << " -> " << child << ": " << err;
    return tf2::transformToEigen(buffer_.lookupTransform(parent, child, ros::Time(0)));
  }
  tf2_ros::Buffer buffer_;
  tf2_ros::TransformListener listener_;
};

TEST_F(TfTree, EveryInterfaceFrameIsPublished) {
  std::vector<std::string> frames = {"arm_mount",       "feed_link",        "tool0",
                                     "probe",           "camera_link",      "camera_depth_optical_frame",
                                     "left_wheel_link", "right_wheel_link", "laser"};
  for (int i = 0; i <= 16; ++i) frames.push_back("snake_link_" + std::to_string(i));
  for (const auto& f : frames) {
    if (std::find(g_skip_frames.begin(), g_skip_frames.end(), f) != g_skip_frames.end()) continue;
    std::string err;
    EXPECT_TRUE(buffer_.canTransform("base_link", f, ros::Time(0), ros::Duration(15.0), &err)) << f << ": " << err;
  }
}

TEST_F(TfTree, ChainMatchesDhTable) {
  const snake_kinematics::ArmModel arm = snake_kinematics::loadArmModel(g_arm_yaml);
  Eigen::Isometry3d expected = arm.mount;
  expected.translate(Eigen::Vector3d(joint(arm.feed.joint), 0, 0));  // F0' = F0 * Tx(d)
  EXPECT_TRUE(lookup("base_link", "snake_link_0").isApprox(expected, 1e-6));
  const Eigen::Isometry3d base_to_link0 = expected;
  for (std::size_t i = 0; i < arm.dh.size(); ++i) {
    const snake_kinematics::DhRow& row = arm.dh[i];
    // Craig: Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i + offset_i) Tz(d_i), composed here by hand.
    expected.rotate(Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()));
    expected.translate(Eigen::Vector3d(row.a, 0, 0));
    expected.rotate(Eigen::AngleAxisd(joint(row.joint) + row.theta_offset, Eigen::Vector3d::UnitZ()));
    expected.translate(Eigen::Vector3d(0, 0, row.d));
    const std::string link = "snake_link_" + std::to_string(i + 1);
    const Eigen::Isometry3d got = lookup("base_link", link);
    EXPECT_LT((got.translation() - expected.translation()).norm(), 1e-6) << link;
    EXPECT_LT((got.linear() - expected.linear()).norm(), 1e-6) << link;
  }
  expected = expected * arm.tool;
  const Eigen::Isometry3d tool = lookup("base_link", "tool0");
  EXPECT_LT((tool.translation() - expected.translation()).norm(), 1e-6);
  EXPECT_LT((tool.linear() - expected.linear()).norm(), 1e-6);
  // Same through tf's own composition from the arm base.
  const Eigen::Isometry3d link0_tool = lookup("snake_link_0", "tool0");
  EXPECT_LT((link0_tool.translation() - (base_to_link0.inverse() * expected).translation()).norm(), 1e-6);
}

TEST_F(TfTree, StraightArmIs1225mmLong) {
  bool straight = true;
  for (const auto& kv : g_joints) straight = straight && kv.second == 0.0;
  if (!straight) GTEST_SKIP() << "launched with a bent configuration; ChainMatchesDhTable covers it";
  const Eigen::Isometry3d t = lookup("snake_link_0", "tool0");
  EXPECT_NEAR(t.translation().x(), 1.225, 1e-6);
  EXPECT_NEAR(t.translation().y(), 0.0, 1e-6);
  EXPECT_NEAR(t.translation().z(), 0.0, 1e-6);
  EXPECT_TRUE(t.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-6));
  // Arm base 1045 mm above the floor and 120 mm ahead of the base centre.
  const Eigen::Isometry3d b = lookup("base_link", "snake_link_0");
  EXPECT_NEAR(b.translation().x(), 0.120, 1e-6);
  EXPECT_NEAR(b.translation().z(), 1.045, 1e-6);
}

TEST_F(TfTree, ProbeAndCameraConventions) {
  // Probe: z into the part along the tool axis, x along the element row (tool y).
  const Eigen::Matrix3d p = lookup("tool0", "probe").linear();
  EXPECT_TRUE(p.col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-6));
  EXPECT_TRUE(p.col(0).isApprox(Eigen::Vector3d::UnitY(), 1e-6));
  // REP-103 optical frame: z forward (camera_link x), x right (-y), y down (-z).
  const Eigen::Matrix3d c = lookup("camera_link", "camera_depth_optical_frame").linear();
  EXPECT_TRUE(c.col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-6));
  EXPECT_TRUE(c.col(0).isApprox(-Eigen::Vector3d::UnitY(), 1e-6));
  EXPECT_TRUE(c.col(1).isApprox(-Eigen::Vector3d::UnitZ(), 1e-6));
  // The camera looks forward along the tool, tilted down by less than 45 degrees.
  const Eigen::Vector3d view = lookup("tool0", "camera_depth_optical_frame").linear().col(2);
  EXPECT_GT(view.x(), std::cos(M_PI / 4));
}

// Ground truth lives under sim/ and only simulator nodes may read it (docs/architecture.md): checked against the
// master's list of subscribers when the launch file names its simulator nodes (~sim_nodes).
TEST(GroundTruth, NoProductNodeSubscribesToSim) {
  std::vector<std::string> sim_nodes;
  if (!ros::param::get("~sim_nodes", sim_nodes)) GTEST_SKIP() << "no ~sim_nodes given: not a simulation launch";
  sim_nodes.push_back(ros::this_node::getName());
  // This test reads ground truth itself (it is allowed to), so the check below sees at least one subscription.
  ros::NodeHandle nh;
  ros::Subscriber own = nh.subscribe<geometry_msgs::PoseStamped>(
      "/sim/camera_true_pose", 1,
      boost::function<void(const geometry_msgs::PoseStamped::ConstPtr&)>([](const auto&) {}));
  XmlRpc::XmlRpcValue request(std::string("test_tf_tree")), response, payload;
  ros::WallDuration(3.0).sleep();  // let every node subscribe
  ASSERT_TRUE(ros::master::execute("getSystemState", request, response, payload, true));
  // payload = [publishers, subscribers, services]; each entry [topic, [node, ...]]
  int checked = 0;
  XmlRpc::XmlRpcValue& subscribers = payload[1];
  for (int i = 0; i < subscribers.size(); ++i) {
    const std::string topic = subscribers[i][0];
    if (topic.rfind("/sim/", 0) != 0) continue;
    for (int k = 0; k < subscribers[i][1].size(); ++k) {
      const std::string node = subscribers[i][1][k];
      ++checked;
      EXPECT_NE(std::find(sim_nodes.begin(), sim_nodes.end(), node), sim_nodes.end())
          << node << " subscribes to ground truth " << topic;
    }
  }
  std::printf("[ figures  ] %d subscriptions to sim/ topics checked\n", checked);
  EXPECT_GE(checked, 1) << "the master lists no subscriber of sim/ at all, not even this test";
}

// Nor does ground truth reach a product node through a frame: the simulated camera renders from the true pose but
// stamps its clouds in the product's nominal optical frame, so tf gives a consumer the FK pose (with the arm's
// error), never sim/camera_depth_optical_frame.
TEST(GroundTruth, CameraCloudsNameTheNominalFrame) {
  std::vector<std::string> sim_nodes;
  if (!ros::param::get("~sim_nodes", sim_nodes)) GTEST_SKIP() << "no ~sim_nodes given: not a simulation launch";
  sensor_msgs::PointCloud2::ConstPtr cloud =
      ros::topic::waitForMessage<sensor_msgs::PointCloud2>("/camera/depth/points", ros::Duration(60.0));
  ASSERT_TRUE(cloud) << "no cloud on /camera/depth/points";
  EXPECT_EQ(cloud->header.frame_id, "camera_depth_optical_frame");
  EXPECT_NE(cloud->header.frame_id.rfind("sim/", 0), 0u) << "a product topic names a ground-truth frame";
}

// Every topic the launch file promises is advertised (~expected_topics).
TEST(Topics, EveryExpectedTopicIsAdvertised) {
  std::vector<std::string> expected;
  if (!ros::param::get("~expected_topics", expected)) GTEST_SKIP() << "no ~expected_topics given";
  std::vector<std::string> missing = expected;
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(30.0);
  while (!missing.empty() && ros::WallTime::now() < end) {
    ros::master::V_TopicInfo topics;
    ros::master::getTopics(topics);
    std::vector<std::string> still;
    for (const auto& name : missing) {
      bool found = false;
      for (const auto& t : topics) found = found || t.name == name;
      if (!found) still.push_back(name);
    }
    missing.swap(still);
    if (!missing.empty()) ros::WallDuration(0.5).sleep();
  }
  for (const auto& name : missing) ADD_FAILURE() << "topic " << name << " is not advertised";
}

// Every topic the launch file promises a subscriber for has one (~expected_subscribed, e.g. /cmd_vel), and every
// node it promises runs (~expected_nodes).
TEST(Graph, ExpectedSubscribersAndNodesRun) {
  std::vector<std::string> topics, nodes;
  const bool have_topics = ros::param::get("~expected_subscribed", topics);
  const bool have_nodes = ros::param::get("~expected_nodes", nodes);
  if (!have_topics && !have_nodes) GTEST_SKIP() << "no ~expected_subscribed / ~expected_nodes given";
  std::vector<std::string> missing_topics = topics, missing_nodes = nodes;
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(30.0);
  while ((!missing_topics.empty() || !missing_nodes.empty()) && ros::WallTime::now() < end) {
    XmlRpc::XmlRpcValue request(std::string("test_tf_tree")), response, payload;
    ASSERT_TRUE(ros::master::execute("getSystemState", request, response, payload, true));
    XmlRpc::XmlRpcValue& subscribers = payload[1];
    std::vector<std::string> still;
    for (const auto& name : missing_topics) {
      bool found = false;
      for (int i = 0; i < subscribers.size(); ++i)
        found = found || (static_cast<std::string>(subscribers[i][0]) == name && subscribers[i][1].size() > 0);
      if (!found) still.push_back(name);
    }
    missing_topics.swap(still);
    std::vector<std::string> running;
    ros::master::getNodes(running);
    still.clear();
    for (const auto& n : missing_nodes)
      if (std::find(running.begin(), running.end(), n) == running.end()) still.push_back(n);
    missing_nodes.swap(still);
    if (!missing_topics.empty() || !missing_nodes.empty()) ros::WallDuration(0.5).sleep();
  }
  for (const auto& name : missing_topics) ADD_FAILURE() << "nobody subscribes to " << name;
  for (const auto& n : missing_nodes) ADD_FAILURE() << "node " << n << " is not running";
}

// The simulated truth does not hang off the estimate (~truth_prefix, e.g. "sim/"): every true frame reaches the
// scene frame odom through true frames only, and the true mount equals the description's base_link -> arm_mount.
TEST_F(TfTree, TruthChainIsIndependentOfTheEstimate) {
  std::string prefix;
  if (!ros::param::get("~truth_prefix", prefix)) GTEST_SKIP() << "no ~truth_prefix given: not a simulation launch";
  for (const std::string leaf : {"camera_depth_optical_frame", "tool0", "probe"}) {
    std::string frame = prefix + leaf, err;
    ASSERT_TRUE(buffer_.canTransform("odom", frame, ros::Time(0), ros::Duration(15.0), &err)) << frame << ": " << err;
    std::string chain = frame;
    for (int depth = 0; depth < 64 && frame != "odom"; ++depth) {
      std::string parent;
      ASSERT_TRUE(buffer_._getParent(frame, ros::Time(0), parent)) << "no parent of " << frame;
      EXPECT_TRUE(parent == "odom" || parent.rfind(prefix, 0) == 0)
          << "the true frame " << frame << " hangs off the estimated frame " << parent;
      frame = parent;
      chain += " <- " + frame;
    }
    EXPECT_EQ(frame, "odom") << chain;
    if (leaf == "camera_depth_optical_frame") std::printf("[ figures  ] truth chain: %s\n", chain.c_str());
  }
  const Eigen::Isometry3d est = lookup("base_link", "arm_mount");
  const Eigen::Isometry3d truth = lookup(prefix + "base_link", prefix + "arm_mount");
  EXPECT_LT((est.translation() - truth.translation()).norm(), 1e-9);
  EXPECT_LT((est.linear() - truth.linear()).norm(), 1e-9);
}

// The simulator's truth: the true arm stayed inside its limits through the whole bring-up (sim_arm_plant counts
// every true state past a limit plus its error allowance on the latched sim/limit_violations). Runs last.
TEST(TrueArm, NeverLeftItsLimits) {
  bool check = false;
  if (!ros::param::get("~check_true_limits", check) || !check) GTEST_SKIP() << "~check_true_limits not set";
  ros::NodeHandle nh;
  std::mutex m;
  bool got = false;
  std::uint64_t violations = 0;
  ros::Subscriber sub = nh.subscribe<std_msgs::UInt64>("/sim/limit_violations", 1, [&](const auto& msg) {
    std::lock_guard<std::mutex> lock(m);
    got = true;
    violations = msg->data;
  });
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::WallTime::now() < end) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (got) break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(m);
  ASSERT_TRUE(got) << "sim_arm_plant published no /sim/limit_violations";
  EXPECT_EQ(violations, 0u) << "the TRUE arm left its limits (sim_arm_plant's log and diagnostics say where)";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_tf_tree");
  ros::NodeHandle pnh("~");
  pnh.getParam("joints", g_joints);
  pnh.getParam("skip_frames", g_skip_frames);
  if (!pnh.getParam("arm_yaml", g_arm_yaml)) {
    ROS_FATAL("test_tf_tree: missing parameter ~arm_yaml");
    return 1;
  }
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
