// The generated URDF, config/arm.yaml (through the arm model's loader) and config/base.yaml describe the same robot;
// every launch argument documents itself.
#include <gtest/gtest.h>
#include <snake_kinematics/arm_model.h>
#include <urdf/model.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>

namespace {

const std::string kRoot = WORKSPACE_ROOT;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string runCommand(const std::string& cmd, int* status) {
  std::string out;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) {
    *status = -1;
    return out;
  }
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  *status = pclose(pipe);
  return out;
}

double deg(double d) { return d * M_PI / 180.0; }

class Description : public ::testing::Test {
 protected:
  void SetUp() override {
    arm_ = snake_kinematics::loadArmModel(kRoot + "/config/arm.yaml");
    // base.yaml's body, casters and mast are the URDF generator's alone (no C++ loader reads them): checked raw.
    base_ = YAML::LoadFile(kRoot + "/config/base.yaml");
    ASSERT_TRUE(model_.initFile(kRoot + "/urdf/snake.urdf")) << "urdf/snake.urdf does not parse";
  }
  snake_kinematics::ArmModel arm_;
  YAML::Node base_;
  urdf::Model model_;
  double b_height() const { return base_["base"]["height"].as<double>(); }
};

TEST_F(Description, GeneratedUrdfIsUpToDate) {
  int status = 0;
  const std::string generated =
      runCommand("/usr/bin/python3 " + kRoot + "/scripts/generate_urdf.py --out - 2>&1", &status);
  ASSERT_EQ(status, 0) << generated;
  EXPECT_EQ(generated, readFile(kRoot + "/urdf/snake.urdf"))
      << "urdf/snake.urdf is stale: run `make urdf` after editing config/arm.yaml or config/base.yaml";
}

TEST_F(Description, SnakeJointsMatchDhTable) {
  for (std::size_t i = 0; i < arm_.dh.size(); ++i) {
    const snake_kinematics::DhRow& row = arm_.dh[i];
    SCOPED_TRACE(row.joint);
    EXPECT_EQ(row.joint, "snake_joint_" + std::to_string(i + 1));
    auto joint = model_.getJoint(row.joint);
    ASSERT_TRUE(joint) << "joint missing from the URDF";
    EXPECT_EQ(joint->type, urdf::Joint::REVOLUTE);
    EXPECT_EQ(joint->parent_link_name, "snake_link_" + std::to_string(i));
    EXPECT_EQ(joint->child_link_name, "snake_link_" + std::to_string(i + 1));
    const auto& o = joint->parent_to_joint_origin_transform;
    EXPECT_NEAR(o.position.x, row.a, 1e-12);
    EXPECT_NEAR(o.position.y, 0.0, 1e-12);
    EXPECT_NEAR(o.position.z, 0.0, 1e-12);
    double roll, pitch, yaw;
    o.rotation.getRPY(roll, pitch, yaw);
    EXPECT_NEAR(roll, row.alpha, 1e-9);
    EXPECT_NEAR(pitch, 0.0, 1e-12);
    EXPECT_NEAR(yaw, 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(joint->axis.z, 1.0);
    ASSERT_TRUE(joint->limits);
    EXPECT_NEAR(joint->limits->lower, row.lower, 1e-9);
    EXPECT_NEAR(joint->limits->upper, row.upper, 1e-9);
    // SPEC section 4: joints alternate yaw (odd) and pitch (even), with shaft (61 mm) and cylinder (89 mm) parts.
    if (i == 0) {
      EXPECT_DOUBLE_EQ(row.a, 0.0);
    } else if ((i + 1) % 2 == 0) {
      EXPECT_NEAR(row.alpha, deg(90.0), 1e-15);
      EXPECT_DOUBLE_EQ(row.a, 0.061);
    } else {
      EXPECT_NEAR(row.alpha, deg(-90.0), 1e-15);
      EXPECT_DOUBLE_EQ(row.a, 0.089);
    }
  }
}

TEST_F(Description, FeedToolAndMountMatchArmYaml) {
  auto feed = model_.getJoint(arm_.feed.joint);
  ASSERT_TRUE(feed);
  EXPECT_EQ(feed->type, urdf::Joint::PRISMATIC);
  EXPECT_EQ(feed->parent_link_name, "arm_mount");
  EXPECT_DOUBLE_EQ(feed->axis.x, 1.0);
  EXPECT_NEAR(feed->limits->lower, arm_.feed.lower, 1e-12);
  EXPECT_NEAR(feed->limits->upper, arm_.feed.upper, 1e-12);

  auto tool = model_.getJoint("tool0_joint");
  ASSERT_TRUE(tool);
  EXPECT_EQ(tool->parent_link_name, "snake_link_16");
  EXPECT_NEAR(tool->parent_to_joint_origin_transform.position.x, arm_.tool.translation().x(), 1e-12);
  EXPECT_NEAR(arm_.tool.translation().x(), 0.114, 1e-12);

  auto mount = model_.getJoint("arm_mount_joint");
  ASSERT_TRUE(mount);
  EXPECT_NEAR(mount->parent_to_joint_origin_transform.position.x, arm_.mount.translation().x(), 1e-12);
  EXPECT_NEAR(mount->parent_to_joint_origin_transform.position.z, arm_.mount.translation().z(), 1e-12);
  EXPECT_NEAR(arm_.mount.translation().x(), 0.120, 1e-12);
  EXPECT_NEAR(arm_.mount.translation().z(), 1.045, 1e-12);

  // Straight arm: the a_(i-1) plus the tool offset add up to the 1225 mm of SPEC section 4.
  double length = arm_.tool.translation().x();
  for (const auto& row : arm_.dh) length += row.a;
  EXPECT_NEAR(length, 1.225, 1e-12);
  EXPECT_DOUBLE_EQ(arm_.link_diameter, 0.090);
}

TEST_F(Description, BaseMatchesBaseYaml) {
  const YAML::Node b = base_["base"];
  EXPECT_DOUBLE_EQ(b["length"].as<double>(), 0.660);
  EXPECT_DOUBLE_EQ(b["width"].as<double>(), 0.500);
  EXPECT_DOUBLE_EQ(b["height"].as<double>(), 0.255);
  for (const char* side : {"left", "right"}) {
    const std::string name = b["wheels"][std::string(side) + "_joint"].as<std::string>();
    auto wheel = model_.getJoint(name);
    ASSERT_TRUE(wheel) << name;
    EXPECT_EQ(wheel->type, urdf::Joint::CONTINUOUS);
    const double sign = std::string(side) == "left" ? 1.0 : -1.0;
    EXPECT_NEAR(wheel->parent_to_joint_origin_transform.position.y, sign * b["wheels"]["separation"].as<double>() / 2,
                1e-12);
    EXPECT_NEAR(wheel->parent_to_joint_origin_transform.position.z, b["wheels"]["radius"].as<double>(), 1e-12);
  }
  auto body = model_.getLink("base_link");
  ASSERT_TRUE(body && body->visual);
  auto box = std::dynamic_pointer_cast<urdf::Box>(body->visual->geometry);
  ASSERT_TRUE(box);
  EXPECT_NEAR(box->dim.x, 0.660, 1e-12);
  EXPECT_NEAR(box->dim.y, 0.500, 1e-12);
}

TEST_F(Description, LaserMatchesBaseYaml) {
  // The 2-D lidar's frame: fixed on base_link at base.yaml's lidar mount (config/sim_lidar.yaml mounts the simulated
  // one at the same pose; snake_world's test_lidar checks that).
  const YAML::Node l = base_["base"]["lidar"];
  ASSERT_TRUE(l) << "config/base.yaml has no base.lidar";
  auto joint = model_.getJoint(l["frame"].as<std::string>() + "_joint");
  ASSERT_TRUE(joint);
  EXPECT_EQ(joint->type, urdf::Joint::FIXED);
  EXPECT_EQ(joint->parent_link_name, "base_link");
  EXPECT_EQ(joint->child_link_name, "laser");
  const auto& o = joint->parent_to_joint_origin_transform;
  EXPECT_NEAR(o.position.x, l["xyz"][0].as<double>(), 1e-12);
  EXPECT_NEAR(o.position.y, l["xyz"][1].as<double>(), 1e-12);
  EXPECT_NEAR(o.position.z, l["xyz"][2].as<double>(), 1e-12);
  double roll, pitch, yaw;
  o.rotation.getRPY(roll, pitch, yaw);
  EXPECT_NEAR(roll, deg(l["rpy_deg"][0].as<double>()), 1e-9);
  EXPECT_NEAR(pitch, deg(l["rpy_deg"][1].as<double>()), 1e-9);
  EXPECT_NEAR(yaw, deg(l["rpy_deg"][2].as<double>()), 1e-9);
  // Above the body top, its scan plane below the arm mount.
  EXPECT_GT(o.position.z, b_height());
  EXPECT_LT(o.position.z, arm_.mount.translation().z());
}

TEST_F(Description, EveryLinkOfTheInterfaceExists) {
  std::vector<std::string> frames = {
      "base_link",       "arm_mount",        "feed_link", "tool0", "probe", "camera_link", "camera_depth_optical_frame",
      "left_wheel_link", "right_wheel_link", "laser"};
  for (int i = 0; i <= 16; ++i) frames.push_back("snake_link_" + std::to_string(i));
  for (const auto& f : frames) EXPECT_TRUE(model_.getLink(f)) << f;
  EXPECT_EQ(model_.getRoot()->name, "base_link");
}

// docs/architecture.md style rule 8: every launch argument documents itself (`roslaunch --ros-args` shows it).
TEST(Launch, EveryArgumentHasDoc) {
  const std::regex arg_tag("<arg\\s[^>]*>");
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kRoot + "/launch")) {
    if (entry.path().extension() != ".launch") continue;
    const std::string text = readFile(entry.path().string());
    for (auto it = std::sregex_iterator(text.begin(), text.end(), arg_tag); it != std::sregex_iterator(); ++it) {
      const std::string tag = it->str();
      // <arg name=".." value=".."/> passes a value to an included file; only declarations need doc=.
      if (tag.find("value=") != std::string::npos) continue;
      EXPECT_NE(tag.find("doc=\""), std::string::npos) << entry.path().filename() << ": " << tag;
      ++count;
    }
  }
  EXPECT_GE(count, 3);
}

// Every rostest of the workspace gives its test a time-limit: a hung node fails its test instead of stalling the
// suite (rostest's own default is 60 s, too short for some and silent about the choice).
TEST(Rostest, EveryTestHasATimeLimit) {
  const std::regex test_tag("<test\\s[^>]*>");
  const std::regex limit("time-limit=\"([0-9.]+)\"");
  int count = 0;
  for (auto entry = std::filesystem::recursive_directory_iterator(kRoot);
       entry != std::filesystem::recursive_directory_iterator(); ++entry) {
    const std::string name = entry->path().filename().string();
    if (entry->is_directory() && (name == "build" || name == "devel" || name == "install" || name[0] == '.')) {
      entry.disable_recursion_pending();  // build trees and hidden folders hold no rostest of ours
      continue;
    }
    if (entry->path().extension() != ".test") continue;
    const std::string path = entry->path().string();
    const std::string text = readFile(path);
    for (auto it = std::sregex_iterator(text.begin(), text.end(), test_tag); it != std::sregex_iterator(); ++it) {
      const std::string tag = it->str();
      std::smatch m;
      ASSERT_TRUE(std::regex_search(tag, m, limit)) << path << ": no time-limit in " << tag;
      EXPECT_GT(std::stod(m[1].str()), 0.0) << path << ": " << tag;
      ++count;
    }
  }
  EXPECT_GE(count, 15);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
