// The mission's sequence against fake ports: stages in order, an uncoupled point re-approached then coupled, one
// recorded uncoupled, an instrument drop waited out with the point acquired once, cancel mid-scan halting and lifting
// the arm off, a failing stage, the servo's correction applied to its line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include <yaml-cpp/yaml.h>

#include "snake_inspection/mission.h"

namespace si = snake_inspection;

namespace {

class FakePorts : public si::MissionPorts {
 public:
  std::vector<std::string> log;
  std::map<std::uint32_t, int> uncoupled_tries;  // point -> acquisitions that come back uncoupled
  std::map<std::uint32_t, double> needs_press;   // point -> press (m past it along z) below which it is uncoupled
  std::set<std::uint32_t> drop_at;               // the instrument drops at the first acquisition there
  int reconnect_after = 2;                       // waitInstrument calls until it is back
  int cancel_after_acquisitions = -1;            // cancel once this many frames were stored
  std::string fail_stage;
  // Refuse the motion (the arm does not move): kind and the point it goes to (line, index along the line, from the
  // fake plan's positions x = 1 mm * k, y = 10 mm * line).
  std::function<bool(si::Motion, std::uint32_t line, std::uint32_t k)> refuse;
  bool fail_moves = false;  // every motion fails (a driver fault: not a refusal)
  // The arm's driver faults in this motion (once each time it returns true; the arm stops on the way).
  std::function<bool(si::Motion, std::uint32_t line, std::uint32_t k)> arm_fault;
  bool recover_fails = false;
  int recoveries = 0;
  std::map<std::uint32_t, int> stored;  // coupled frames per point
  int acquisitions = 0, waits = 0, halts = 0;
  bool connected = true, moving_in_contact = false;
  si::ToolPose last_target;
  std::vector<si::MissionFeedback> feedbacks;

  si::StepResult ok(const std::string& what) {
    log.push_back(what);
    return {fail_stage != what, fail_stage == what ? "fake failure" : ""};
  }
  si::StepResult navigate() override { return ok("navigate"); }
  si::StepResult capture() override { return ok("capture"); }
  si::StepResult plan(std::vector<si::MissionPoint>* points) override {
    for (std::uint32_t line = 0; line < 3; ++line)
      for (std::uint32_t k = 0; k < 4; ++k) {
        si::MissionPoint p;
        p.index = line * 4 + k;
        p.line = line;
        p.pose.position = {0.001 * k, 0.01 * line, 0.0};
        points->push_back(p);
      }
    return ok("plan");
  }
  si::StepResult insert(const si::ToolPose&) override { return ok("insert"); }
  si::StepResult moveProbe(const si::ToolPose& target, si::Motion kind) override {
    const auto line = static_cast<std::uint32_t>(std::lround(target.position[1] / 0.01));
    const auto k = static_cast<std::uint32_t>(std::lround(target.position[0] / 0.001));
    if (refuse && refuse(kind, line, k)) {
      log.push_back(std::string("refused ") + si::toString(kind));
      return {false, "IK: out of reach", true};
    }
    if (fail_moves) return {false, "driver fault: motor 3 stopped answering", false};
    if (arm_fault && arm_fault(kind, line, k)) {
      log.push_back(std::string("fault ") + si::toString(kind));
      si::StepResult r{false, "driver: the brake controller stopped answering (4 cycles)", false};
      r.arm_fault = true;
      return r;
    }
    last_target = target;
    log.push_back(std::string("move ") + si::toString(kind));
    return {true, ""};
  }
  si::AcquireResult acquire(std::uint32_t index) override {
    log.push_back("acquire " + std::to_string(index));
    if (drop_at.count(index)) {
      drop_at.erase(index);
      connected = false;
    }
    if (!connected) return {si::AcquireStatus::kDisconnected, "instrument not connected (the link dropped)"};
    ++acquisitions;
    if (uncoupled_tries[index] > 0) {
      --uncoupled_tries[index];
      return {si::AcquireStatus::kUncoupled, "not coupled"};
    }
    // The fake plan's probe z is the world's: the press is the last target's z (the plan's points lie at z = 0).
    if (needs_press.count(index) && last_target.position[2] < needs_press[index] - 1e-9)
      return {si::AcquireStatus::kUncoupled, "probe lifted off the surface"};
    ++stored[index];
    return {si::AcquireStatus::kCoupled, "frame"};
  }
  bool waitInstrument(double) override {
    ++waits;
    if (waits >= reconnect_after) connected = true;
    return connected;
  }
  si::StepResult retreat() override { return ok("retreat"); }
  si::StepResult recoverArm() override {
    ++recoveries;
    log.push_back("recover");
    return {!recover_fails, recover_fails ? "recover refused: motor 25 (feed) stopped answering" : ""};
  }
  void halt() override {
    ++halts;
    log.push_back("halt");
  }
  bool cancelled() override { return cancel_after_acquisitions >= 0 && acquisitions >= cancel_after_acquisitions; }
  void feedback(const si::MissionFeedback& f) override { feedbacks.push_back(f); }
};

}  // namespace

TEST(Mission, WholeSequenceWithRetriesAndADrop) {
  FakePorts ports;
  ports.uncoupled_tries[2] = 1;   // coupled after one re-approach
  ports.uncoupled_tries[5] = 10;  // never coupled
  ports.drop_at.insert(9);
  si::MissionOptions o;
  const si::MissionReport r = si::runMission(ports, o);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.points.size(), 12u);
  EXPECT_EQ(r.acquired, 11u);
  EXPECT_EQ(r.uncoupled, 1u);
  EXPECT_EQ(r.not_reached, 0u);
  EXPECT_TRUE(r.points[5].uncoupled);
  EXPECT_EQ(r.points[5].acquisitions, 2);  // the first try and one re-approach
  EXPECT_EQ(r.points[2].acquisitions, 2);
  EXPECT_EQ(r.points[9].reconnect_waits, 1);
  for (std::uint32_t k = 0; k < 12; ++k) EXPECT_EQ(ports.stored[k], k == 5 ? 0 : 1) << k;  // none lost or doubled
  EXPECT_EQ(ports.log.front(), "navigate");
  EXPECT_EQ(ports.log[1], "capture");
  EXPECT_EQ(ports.log[2], "plan");
  EXPECT_EQ(ports.log[3], "insert");
  EXPECT_EQ(ports.log[4], "move standoff");
  EXPECT_EQ(ports.log[5], "move approach");
  EXPECT_EQ(ports.log.back(), "retreat");
  EXPECT_EQ(ports.halts, 0);
  int lifts = 0;
  for (const std::string& l : ports.log) lifts += l == "move lift off";
  EXPECT_EQ(lifts, 3);  // after each line
  EXPECT_EQ(ports.feedbacks.back().stage, "done");
  EXPECT_DOUBLE_EQ(ports.feedbacks.back().progress, 1.0);
  ASSERT_GE(r.timing.size(), 6u);
  EXPECT_EQ(r.timing.front().first, "navigating");
}

TEST(Mission, CancelMidScanHaltsAndLiftsOff) {
  FakePorts ports;
  ports.cancel_after_acquisitions = 6;  // during the second line
  si::MissionOptions o;
  o.standoff = 0.01;
  const si::MissionReport r = si::runMission(ports, o);
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.preempted);
  EXPECT_EQ(r.acquired, 6u);
  EXPECT_EQ(r.not_reached, 6u);
  EXPECT_EQ(ports.halts, 1);
  // After the halt, one lift off to the standoff of the point it was at (point 5: z 10 mm off the surface), then
  // nothing else moves.
  auto it = std::find(ports.log.begin(), ports.log.end(), "halt");
  ASSERT_NE(it, ports.log.end());
  ASSERT_EQ(std::distance(it, ports.log.end()), 2);
  EXPECT_EQ(*(it + 1), "move lift off");
  EXPECT_NEAR(ports.last_target.position[0], 0.001, 1e-12);
  EXPECT_NEAR(ports.last_target.position[1], 0.01, 1e-12);
  EXPECT_NEAR(ports.last_target.position[2], -0.01, 1e-12);  // identity orientation: probe z = +z, standoff at -z
  EXPECT_NE(r.message.find("lifted"), std::string::npos) << r.message;
}

TEST(Mission, FailingStageStopsThere) {
  FakePorts ports;
  ports.fail_stage = "capture";
  const si::MissionReport r = si::runMission(ports, si::MissionOptions());
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("capturing: fake failure"), std::string::npos) << r.message;
  EXPECT_EQ(ports.log.back(), "capture");
}

TEST(Mission, InstrumentThatNeverComesBackFailsTheMission) {
  FakePorts ports;
  ports.drop_at.insert(1);
  ports.reconnect_after = std::numeric_limits<int>::max();  // the fake answers at once: never back
  si::MissionOptions o;
  o.reconnect_timeout = 0.2;
  o.reconnect_attempts = 2;
  const si::MissionReport r = si::runMission(ports, o);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("did not come back"), std::string::npos) << r.message;
  EXPECT_EQ(r.acquired, 1u);
}

TEST(Mission, ServoCorrectionShiftsItsLine) {
  struct Shift : si::ServoCorrection {
    si::ToolPose correct(const si::ToolPose& t, double* e) override {
      *e = 0.002;
      si::ToolPose c = t;
      c.position[1] += 0.002;
      return c;
    }
  } servo;
  FakePorts ports;
  const si::MissionReport r = si::runMission(ports, si::MissionOptions(), &servo);
  ASSERT_TRUE(r.success);
  for (const si::PointRecord& p : r.points)
    EXPECT_NEAR(p.point.pose.position[1], 0.01 * p.point.line + 0.002, 1e-12) << p.point.index;
  EXPECT_DOUBLE_EQ(ports.feedbacks.back().tip_error, 0.002);
}

TEST(Mission, RefusedLineOrPointIsNotReachedAndTheMissionGoesOn) {
  FakePorts ports;
  // Line 1's standoff is out of reach; on line 2 the step to its third point is refused.
  ports.refuse = [](si::Motion kind, std::uint32_t line, std::uint32_t k) {
    return (line == 1 && kind == si::Motion::kStandoff) || (line == 2 && k == 2 && kind == si::Motion::kScanStep);
  };
  const si::MissionReport r = si::runMission(ports, si::MissionOptions());
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.acquired, 7u);
  EXPECT_EQ(r.not_reached, 5u);
  for (std::uint32_t i = 4; i < 8; ++i) {
    EXPECT_TRUE(r.points[i].not_reached) << i;
    EXPECT_NE(r.points[i].message.find("line 1 standoff: IK: out of reach"), std::string::npos) << r.points[i].message;
  }
  EXPECT_TRUE(r.points[10].not_reached);
  EXPECT_NE(r.points[10].message.find("point 10 scan step"), std::string::npos) << r.points[10].message;
  EXPECT_TRUE(r.points[11].acquired);  // the next point, from where the probe was
  EXPECT_EQ(ports.stored.count(10), 0u);
  EXPECT_NE(r.message.find("5 points not reached"), std::string::npos) << r.message;
  EXPECT_EQ(ports.log.back(), "retreat");  // out of the part at the end
}

TEST(Mission, NothingReachableFailsAfterRetreating) {
  FakePorts ports;
  ports.refuse = [](si::Motion kind, std::uint32_t, std::uint32_t) { return kind == si::Motion::kStandoff; };
  const si::MissionReport r = si::runMission(ports, si::MissionOptions());
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.not_reached, 12u);
  EXPECT_NE(r.message.find("no scan point could be reached: line 0 standoff: IK: out of reach"), std::string::npos)
      << r.message;
  EXPECT_EQ(ports.log.back(), "retreat");
}

TEST(Mission, MotionFaultIsNotARefusal) {
  FakePorts ports;
  ports.fail_moves = true;
  const si::MissionReport r = si::runMission(ports, si::MissionOptions());
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("standoff: driver fault"), std::string::npos) << r.message;
  EXPECT_NE(ports.log.back(), "retreat");  // a faulted arm is not driven further
}

TEST(Mission, ArmFaultIsRecoveredAndNoPointIsLostOrDoubled) {
  FakePorts ports;
  // The driver faults once in the step to line 1's third point (in contact) and once in line 2's standoff.
  std::set<std::string> faulted;
  ports.arm_fault = [&](si::Motion kind, std::uint32_t line, std::uint32_t k) {
    const std::string key = std::to_string(line) + si::toString(kind) + std::to_string(k);
    const bool hit =
        (line == 1 && k == 2 && kind == si::Motion::kScanStep) || (line == 2 && kind == si::Motion::kStandoff);
    return hit && faulted.insert(key).second;
  };
  const si::MissionReport r = si::runMission(ports, si::MissionOptions());
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.acquired, 12u);
  for (std::uint32_t i = 0; i < 12; ++i) EXPECT_EQ(ports.stored[i], 1) << "point " << i;
  EXPECT_EQ(ports.recoveries, 2);
  ASSERT_EQ(r.arm_faults.size(), 2u);
  EXPECT_NE(r.arm_faults[0].find("scan step: driver: the brake controller stopped answering"), std::string::npos)
      << r.arm_faults[0];
  EXPECT_NE(r.message.find("2 arm faults recovered"), std::string::npos) << r.message;
  // After the fault in contact: recovered, off the surface to the point's standoff, onto the point, then acquired.
  const auto at = std::find(ports.log.begin(), ports.log.end(), "fault scan step");
  ASSERT_NE(at, ports.log.end());
  const std::vector<std::string> next(at + 1, at + 5);
  EXPECT_EQ(next, (std::vector<std::string>{"recover", "move lift off", "move approach", "acquire 6"}));
  EXPECT_EQ(ports.log.back(), "retreat");
}

TEST(Mission, ArmFaultsBeyondTheRecoveriesOrAFailedRecoveryEndTheMission) {
  for (const bool recover_fails : {false, true}) {
    FakePorts ports;
    ports.recover_fails = recover_fails;
    ports.arm_fault = [](si::Motion kind, std::uint32_t, std::uint32_t) { return kind == si::Motion::kScanStep; };
    si::MissionOptions o;
    o.arm_recoveries = 2;
    const si::MissionReport r = si::runMission(ports, o);
    EXPECT_FALSE(r.success);
    EXPECT_EQ(ports.recoveries, recover_fails ? 1 : 2);
    EXPECT_NE(r.message.find("scan step: driver: the brake controller stopped answering"), std::string::npos)
        << r.message;
    if (recover_fails) {
      EXPECT_NE(r.message.find("the arm's recovery failed: recover refused"), std::string::npos) << r.message;
    }
    EXPECT_NE(ports.log.back(), "retreat");  // a faulted arm is not driven further
  }
}

TEST(Mission, ReapproachesPressFurtherAndTheLineKeepsThePressThatCoupled) {
  FakePorts ports;
  // Line 1 lies 2 mm lower than planned from its second point on (an arm error): those points couple only when
  // pressed 2 mm past the plan; line 2 is as planned. Line 0's last point would need more than max_press.
  for (std::uint32_t i = 5; i < 8; ++i) ports.needs_press[i] = 0.002;
  ports.needs_press[3] = 0.005;
  si::MissionOptions o;
  o.coupling_retries = 3;
  o.reapproach_press = 0.001;
  o.max_press = 0.003;
  const si::MissionReport r = si::runMission(ports, o);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_TRUE(r.points[3].uncoupled);  // 1, 2, 3 mm: never 5 mm
  EXPECT_EQ(r.points[3].acquisitions, 4);
  EXPECT_TRUE(r.points[5].acquired);
  EXPECT_EQ(r.points[5].acquisitions, 3);  // at 0, 1, 2 mm
  EXPECT_NEAR(r.points[5].press, 0.002, 1e-12);
  for (std::uint32_t i : {6u, 7u}) {  // the line's next points start at that press: coupled at once
    EXPECT_TRUE(r.points[i].acquired) << i;
    EXPECT_EQ(r.points[i].acquisitions, 1) << i;
    EXPECT_NEAR(r.points[i].press, 0.002, 1e-12) << i;
  }
  EXPECT_NEAR(r.points[8].press, 0.0, 1e-12);  // a new line starts on the plan again
  EXPECT_EQ(r.points[8].acquisitions, 1);
  EXPECT_EQ(r.acquired, 11u);
  EXPECT_EQ(r.uncoupled, 1u);
}

TEST(Mission, LogIsYamlWhateverTheMessages) {
  FakePorts ports;
  ports.refuse = [](si::Motion kind, std::uint32_t line, std::uint32_t) {
    return line == 2 && kind == si::Motion::kApproach;
  };
  si::MissionReport r = si::runMission(ports, si::MissionOptions());
  r.message += " \"quoted\": {braces}, #hash";
  const std::string dir = (std::filesystem::temp_directory_path() / "snake_mission_log_test").string();
  std::filesystem::create_directories(dir);
  si::writeMissionLog(dir, r, "odom");
  const YAML::Node y = YAML::LoadFile(dir + "/mission_log.yaml");
  EXPECT_EQ(y["message"].as<std::string>(), r.message);
  EXPECT_EQ(y["plan_frame"].as<std::string>(), "odom");
  ASSERT_EQ(y["points"].size(), 12u);
  EXPECT_TRUE(y["points"][9]["not_reached"].as<bool>());
  EXPECT_EQ(y["points"][9]["message"].as<std::string>(), r.points[9].message);
  EXPECT_TRUE(y["points"][3]["acquired"].as<bool>());
  EXPECT_NEAR(y["points"][5]["y"].as<double>(), 0.01, 1e-12);
  const YAML::Node t = YAML::LoadFile(dir + "/timing.yaml");
  EXPECT_GE(t["capturing"].as<double>(), 0.0);
  std::filesystem::remove_all(dir);
}

TEST(Mission, StandoffAlongTheProbeZ) {
  si::ToolPose p;
  p.position = {1.0, 2.0, 3.0};
  // 90 deg about y: probe z along +x.
  p.orientation = {0.0, std::sqrt(0.5), 0.0, std::sqrt(0.5)};
  const si::ToolPose s = si::standoffPose(p, 0.01);
  EXPECT_NEAR(s.position[0], 0.99, 1e-12);
  EXPECT_NEAR(s.position[1], 2.0, 1e-12);
  EXPECT_NEAR(s.position[2], 3.0, 1e-12);
}

TEST(Mission, RegionOutline) {
  // An L-shaped region: 40 x 40 mm less its upper-right 20 x 20 mm quarter.
  const std::vector<std::array<double, 2>> l{{{0, 0}},       {{0.04, 0}},    {{0.04, 0.02}},
                                             {{0.02, 0.02}}, {{0.02, 0.04}}, {{0, 0.04}}};
  EXPECT_TRUE(si::insideOutline(l, 0.01, 0.01));
  EXPECT_TRUE(si::insideOutline(l, 0.03, 0.01));
  EXPECT_TRUE(si::insideOutline(l, 0.01, 0.03));
  EXPECT_FALSE(si::insideOutline(l, 0.03, 0.03));  // the cut-out quarter
  EXPECT_FALSE(si::insideOutline(l, -0.001, 0.01));
  EXPECT_TRUE(si::insideOutline(l, 0.04, 0.01));  // on an edge
  EXPECT_TRUE(si::insideOutline(l, 0.0, 0.0));    // on a corner
  // Clockwise is the same region.
  std::vector<std::array<double, 2>> cw(l.rbegin(), l.rend());
  EXPECT_FALSE(si::insideOutline(cw, 0.03, 0.03));
  EXPECT_TRUE(si::insideOutline(cw, 0.01, 0.03));
  auto message = [](const std::vector<std::array<double, 2>>& c) {
    try {
      si::insideOutline(c, 0, 0);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("none");
  };
  EXPECT_NE(message({{{0, 0}}, {{1, 0}}}).find("at least 3 corners (2 given)"), std::string::npos);
  EXPECT_NE(message({{{0, 0}}, {{1, 0}}, {{NAN, 1}}}).find("corner 2 is not finite"), std::string::npos);
  EXPECT_NE(message({{{0, 0}}, {{1, 0}}, {{2, 0}}}).find("no area"), std::string::npos);
}

TEST(Mission, DeployPoseOnTheFeedAxis) {
  // The mount 1.045 m up, turned 30 deg about z; the probe 72 mm ahead of tool0, z along tool0 x (config/arm.yaml).
  const double yaw = 30.0 * M_PI / 180.0;
  si::ToolPose mount;
  mount.position = {0.2, -0.1, 1.045};
  mount.orientation = {0.0, 0.0, std::sin(0.5 * yaw), std::cos(0.5 * yaw)};
  si::ToolPose probe;  // rpy (90, 0, 90) deg
  probe.position = {0.072, 0.0, 0.0};
  probe.orientation = {0.5, 0.5, 0.5, 0.5};
  // A standoff 1.6 m along the axis, 50 mm to its left and 56 mm below it, facing along the axis.
  const double ax = std::cos(yaw), ay = std::sin(yaw);
  si::ToolPose standoff;
  standoff.position = {0.2 + 1.6 * ax - 0.05 * ay, -0.1 + 1.6 * ay + 0.05 * ax, 1.045 - 0.056};
  standoff.orientation = {0.3, 0.1, 0.2, 0.9};  // any: only its depth along the axis matters
  const si::ToolPose d = si::deployPose(mount, probe, standoff, 0.1);
  // The probe on the axis, 0.1 m short of the standoff's depth; turned as the straight arm's tip (mount x probe).
  EXPECT_NEAR(d.position[0], 0.2 + 1.5 * ax, 1e-12);
  EXPECT_NEAR(d.position[1], -0.1 + 1.5 * ay, 1e-12);
  EXPECT_NEAR(d.position[2], 1.045, 1e-12);
  // Probe z (the approach) along the mount's x axis.
  const double x = d.orientation[0], y = d.orientation[1], z = d.orientation[2], w = d.orientation[3];
  EXPECT_NEAR(2.0 * (x * z + w * y), ax, 1e-12);
  EXPECT_NEAR(2.0 * (y * z - w * x), ay, 1e-12);
  EXPECT_NEAR(1.0 - 2.0 * (x * x + y * y), 0.0, 1e-12);
  EXPECT_THROW(si::deployPose(mount, probe, standoff, 0.0), std::invalid_argument);
  si::ToolPose zero = mount;
  zero.orientation = {0.0, 0.0, 0.0, 0.0};
  EXPECT_THROW(si::deployPose(zero, probe, standoff, 0.1), std::invalid_argument);
}

TEST(Mission, ShippedNodeOptionsLoad) {
  const si::ExecutiveNodeOptions o = si::loadExecutiveNodeOptions(SNAKE_INSPECTION_MISSION_YAML);
  EXPECT_DOUBLE_EQ(o.executive.standoff, 0.010);
  EXPECT_EQ(o.move_tool_action, "arm_motion/move_tool");
  EXPECT_EQ(o.tip_frame, "probe");
  EXPECT_DOUBLE_EQ(o.insertion_speed_scale, 1.0);
  EXPECT_DOUBLE_EQ(o.ready_timeout, 60.0);
  EXPECT_DOUBLE_EQ(o.deploy_distance, 0.10);
  EXPECT_EQ(o.mount_frame, "arm_mount");
  ASSERT_FALSE(o.bag_topics.empty());
  EXPECT_EQ(o.bag_topics.front(), "/tf");
  si::ExecutiveNodeOptions bad = o;
  bad.bag_topics.push_back("/joint states");
  try {
    bad.validate();
    FAIL() << "a topic with a blank was accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("output.bag_topics[" + std::to_string(o.bag_topics.size()) + "]"),
              std::string::npos)
        << e.what();
  }
}
