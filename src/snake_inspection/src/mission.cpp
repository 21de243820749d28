#include "snake_inspection/mission.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace snake_inspection {

ToolPose standoffPose(const ToolPose& pose, double distance) {
  // Probe z in the plan frame: the third column of the rotation of the unit quaternion.
  const double x = pose.orientation[0], y = pose.orientation[1], z = pose.orientation[2], w = pose.orientation[3];
  const double zx = 2.0 * (x * z + w * y), zy = 2.0 * (y * z - w * x), zz = 1.0 - 2.0 * (x * x + y * y);
  ToolPose out = pose;
  out.position[0] -= distance * zx;
  out.position[1] -= distance * zy;
  out.position[2] -= distance * zz;
  return out;
}

namespace {

using Vec = std::array<double, 3>;
using Quat = std::array<double, 4>;  // x, y, z, w

Quat multiply(const Quat& a, const Quat& b) {
  return {{a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1], a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
           a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
           a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]}};
}

Vec rotate(const Quat& q, const Vec& v) {
  const Quat r = multiply(multiply(q, {{v[0], v[1], v[2], 0.0}}), {{-q[0], -q[1], -q[2], q[3]}});
  return {{r[0], r[1], r[2]}};
}

Quat normalised(const Quat& q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 1e-9) || !std::isfinite(n)) throw std::invalid_argument("deployPose: a quaternion is zero or not finite");
  return {{q[0] / n, q[1] / n, q[2] / n, q[3] / n}};
}

double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

bool insideOutline(const std::vector<std::array<double, 2>>& corners, double x, double y) {
  const std::size_t n = corners.size();
  if (n < 3) throw std::invalid_argument("the outline needs at least 3 corners (" + std::to_string(n) + " given)");
  double area = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto &a = corners[i], &b = corners[(i + 1) % n];
    if (!std::isfinite(a[0]) || !std::isfinite(a[1]))
      throw std::invalid_argument("the outline's corner " + std::to_string(i) + " is not finite");
    area += a[0] * b[1] - b[0] * a[1];
  }
  if (std::fabs(area) < 1e-12) throw std::invalid_argument("the outline has no area");
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const auto &a = corners[i], &b = corners[j];
    // On the edge a-b (within 1 um): inside.
    const double ex = b[0] - a[0], ey = b[1] - a[1], len2 = ex * ex + ey * ey;
    const double t = len2 > 0.0 ? std::clamp(((x - a[0]) * ex + (y - a[1]) * ey) / len2, 0.0, 1.0) : 0.0;
    if (std::hypot(a[0] + t * ex - x, a[1] + t * ey - y) < 1e-6) return true;
    if ((a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) * ex / ey) inside = !inside;
  }
  return inside;
}

ToolPose deployPose(const ToolPose& mount, const ToolPose& tool_to_tip, const ToolPose& first_standoff,
                    double distance) {
  if (!(distance > 0.0) || !std::isfinite(distance))
    throw std::invalid_argument("deployPose: the distance must be > 0 m");
  const Quat qm = normalised(mount.orientation);
  const Vec axis = rotate(qm, {{1.0, 0.0, 0.0}});
  const Vec tip_offset = rotate(qm, tool_to_tip.position);  // tool0 -> tip, in the plan frame
  Vec rel;
  for (int k = 0; k < 3; ++k) rel[k] = first_standoff.position[k] - mount.position[k];
  // tool0 on the axis at depth d: the tip at d + its offset along the axis = the standoff's depth - distance.
  const double d = dot(rel, axis) - distance - dot(tip_offset, axis);
  ToolPose out;
  for (int k = 0; k < 3; ++k) out.position[k] = mount.position[k] + d * axis[k] + tip_offset[k];
  out.orientation = multiply(qm, normalised(tool_to_tip.orientation));
  return out;
}

void MissionOptions::validate(const std::string& prefix) const {
  using snake_common::OptionsError;
  using snake_common::OptionsErrorKind;
  auto fail = [&](const std::string& key, const std::string& why) {
    throw OptionsError(OptionsErrorKind::kOutOfRange, "", prefix + "." + key, why);
  };
  if (!(standoff > 0.0 && standoff <= 0.1)) fail("standoff", "must be in (0, 0.1] m");
  if (!(reapproach_standoff > 0.0 && reapproach_standoff <= standoff))
    fail("reapproach_standoff", "must be in (0, standoff] m");
  if (coupling_retries < 0 || coupling_retries > 10) fail("coupling_retries", "must be in [0, 10]");
  if (!(reapproach_press >= 0.0 && reapproach_press <= 0.01)) fail("reapproach_press", "must be in [0, 0.01] m");
  if (!(max_press >= 0.0 && max_press <= 0.02)) fail("max_press", "must be in [0, 0.02] m");
  if (!(reconnect_timeout > 0.0 && reconnect_timeout <= 600.0)) fail("reconnect_timeout", "must be in (0, 600] s");
  if (reconnect_attempts < 1 || reconnect_attempts > 100) fail("reconnect_attempts", "must be in [1, 100]");
  if (arm_recoveries < 0 || arm_recoveries > 100) fail("arm_recoveries", "must be in [0, 100]");
}

MissionOptions loadMissionOptions(const snake_common::OptionsReader& map) {
  MissionOptions o;
  o.standoff = map.getInRange("standoff", 1e-4, 0.1, o.standoff);
  o.reapproach_standoff = map.getInRange("reapproach_standoff", 1e-4, 0.1, o.reapproach_standoff);
  o.coupling_retries = map.getInt("coupling_retries", 0, 10, o.coupling_retries);
  o.reapproach_press = map.getInRange("reapproach_press", 0.0, 0.01, o.reapproach_press);
  o.max_press = map.getInRange("max_press", 0.0, 0.02, o.max_press);
  o.reconnect_timeout = map.getInRange("reconnect_timeout", 0.1, 600.0, o.reconnect_timeout);
  o.reconnect_attempts = map.getInt("reconnect_attempts", 1, 100, o.reconnect_attempts);
  o.arm_recoveries = map.getInt("arm_recoveries", 0, 100, o.arm_recoveries);
  o.navigate = map.get<bool>("navigate", o.navigate);
  o.capture = map.get<bool>("capture", o.capture);
  try {
    o.validate(map.path());
  } catch (const snake_common::OptionsError& e) {
    throw e.withFile(map.file());
  }
  return o;
}

void ExecutiveNodeOptions::validate() const {
  using snake_common::OptionsError;
  using snake_common::OptionsErrorKind;
  executive.validate();
  auto fail = [](const std::string& key, const std::string& why) {
    throw OptionsError(OptionsErrorKind::kInvalid, "", "mission." + key, why);
  };
  for (const auto& kv :
       {std::make_pair("names.move_base", move_base_action), std::make_pair("names.capture", capture_action),
        std::make_pair("names.scan_plan", scan_plan_topic), std::make_pair("names.move_tool", move_tool_action),
        std::make_pair("names.acquire", acquire_service), std::make_pair("names.arm_recover", arm_recover_service),
        std::make_pair("navigation.frame", nav_frame), std::make_pair("motion.tip_frame", tip_frame),
        std::make_pair("output.directory", output_directory),
        std::make_pair("output.ut_storage_directory", ut_storage_directory),
        std::make_pair("output.ut_reference_frame", ut_reference_frame)})
    if (kv.second.empty()) fail(kv.first, "must not be empty");
  for (const auto& kv : {std::make_pair("motion.scan_speed_scale", scan_speed_scale),
                         std::make_pair("motion.approach_speed_scale", approach_speed_scale),
                         std::make_pair("motion.free_speed_scale", free_speed_scale),
                         std::make_pair("motion.insertion_speed_scale", insertion_speed_scale)})
    if (!(kv.second > 0.0 && kv.second <= 1.0)) fail(kv.first, "must be in (0, 1]");
  if (!(action_timeout > 0.0)) fail("motion.action_timeout", "must be > 0 s");
  if (!(deploy_distance >= 0.0 && deploy_distance <= 1.0)) fail("motion.deploy_distance", "must be in [0, 1] m");
  if (mount_frame.empty()) fail("motion.mount_frame", "must not be empty");
  for (std::size_t i = 0; i < bag_topics.size(); ++i)
    if (bag_topics[i].empty() || bag_topics[i].find_first_of(" \t\n") != std::string::npos)
      fail("output.bag_topics[" + std::to_string(i) + "]", "must be a topic name (not empty, no blanks)");
  if (!(plan_timeout > 0.0)) fail("motion.plan_timeout", "must be > 0 s");
  if (!(ready_timeout > 0.0)) fail("motion.ready_timeout", "must be > 0 s");
  if (!std::isfinite(nav_x) || !std::isfinite(nav_y) || !std::isfinite(nav_yaw)) fail("navigation", "must be finite");
}

ExecutiveNodeOptions loadExecutiveNodeOptions(const std::string& path) {
  const snake_common::OptionsReader root = snake_common::OptionsReader::fromFile(path, "mission");
  ExecutiveNodeOptions o;
  if (root.hasMap("executive")) o.executive = loadMissionOptions(root.map("executive"));
  if (root.hasMap("names")) {
    const snake_common::OptionsReader n = root.map("names");
    o.move_base_action = n.get<std::string>("move_base", o.move_base_action);
    o.capture_action = n.get<std::string>("capture", o.capture_action);
    o.scan_plan_topic = n.get<std::string>("scan_plan", o.scan_plan_topic);
    o.move_tool_action = n.get<std::string>("move_tool", o.move_tool_action);
    o.acquire_service = n.get<std::string>("acquire", o.acquire_service);
    o.arm_recover_service = n.get<std::string>("arm_recover", o.arm_recover_service);
  }
  if (root.hasMap("navigation")) {
    const snake_common::OptionsReader n = root.map("navigation");
    o.nav_frame = n.get<std::string>("frame", o.nav_frame);
    o.nav_x = n.getInRange("x", -1e3, 1e3, o.nav_x);
    o.nav_y = n.getInRange("y", -1e3, 1e3, o.nav_y);
    o.nav_yaw = n.getInRange("yaw_deg", -360.0, 360.0, o.nav_yaw * 180.0 / M_PI) * M_PI / 180.0;
  }
  if (root.hasMap("motion")) {
    const snake_common::OptionsReader m = root.map("motion");
    o.tip_frame = m.get<std::string>("tip_frame", o.tip_frame);
    o.scan_speed_scale = m.getInRange("scan_speed_scale", 1e-3, 1.0, o.scan_speed_scale);
    o.approach_speed_scale = m.getInRange("approach_speed_scale", 1e-3, 1.0, o.approach_speed_scale);
    o.free_speed_scale = m.getInRange("free_speed_scale", 1e-3, 1.0, o.free_speed_scale);
    o.insertion_speed_scale = m.getInRange("insertion_speed_scale", 1e-3, 1.0, o.insertion_speed_scale);
    o.deploy_distance = m.getInRange("deploy_distance", 0.0, 1.0, o.deploy_distance);
    o.mount_frame = m.get<std::string>("mount_frame", o.mount_frame);
    o.action_timeout = m.getInRange("action_timeout", 1.0, 3600.0, o.action_timeout);
    o.plan_timeout = m.getInRange("plan_timeout", 0.1, 600.0, o.plan_timeout);
    o.ready_timeout = m.getInRange("ready_timeout", 0.1, 3600.0, o.ready_timeout);
  }
  if (root.hasMap("output")) {
    const snake_common::OptionsReader m = root.map("output");
    o.output_directory = m.get<std::string>("directory", o.output_directory);
    o.ut_storage_directory = m.get<std::string>("ut_storage_directory", o.ut_storage_directory);
    o.ut_reference_frame = m.get<std::string>("ut_reference_frame", o.ut_reference_frame);
    if (m.has("bag_topics")) o.bag_topics = m.getList<std::string>("bag_topics");
  }
  root.finish();
  try {
    o.validate();
  } catch (const snake_common::OptionsError& e) {
    throw e.withFile(path);
  }
  return o;
}

const char* toString(Motion m) {
  switch (m) {
    case Motion::kStandoff: return "standoff";
    case Motion::kApproach: return "approach";
    case Motion::kScanStep: return "scan step";
    case Motion::kReapproachLift: return "re-approach lift";
    case Motion::kLiftOff: return "lift off";
  }
  return "?";
}

namespace {

/** The mission's state while it runs. */
class Run {
 public:
  Run(MissionPorts& ports, const MissionOptions& o, ServoCorrection* servo) : ports_(ports), o_(o), servo_(servo) {}

  MissionReport go() {
    if (o_.navigate && !stage("navigating", [&] { return ports_.navigate(); })) return finish();
    if (o_.capture && !stage("capturing", [&] { return ports_.capture(); })) return finish();
    std::vector<MissionPoint> plan;
    if (!stage("planning", [&] { return ports_.plan(&plan); })) return finish();
    for (const MissionPoint& p : plan) {
      PointRecord r;
      r.point = p;
      r.not_reached = true;
      report_.points.push_back(r);
    }
    if (plan.empty()) return fail("the scan plan has no point");
    if (!stage("inserting", [&] { return ports_.insert(standoffPose(plan.front().pose, o_.standoff)); }))
      return finish();
    const auto t_scan = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < plan.size();) {
      // One line: standoff (servo correction), approach, its points, lift off.
      const std::uint32_t line = plan[i].line;
      std::size_t end = i;
      while (end < plan.size() && plan[end].line == line) ++end;
      if (!scanLine(plan, i, end)) {
        report_.timing.emplace_back("scanning", seconds(t_scan));
        return finish();
      }
      i = end;
    }
    report_.timing.emplace_back("scanning", seconds(t_scan));
    if (!stage("retreating", [&] { return ports_.retreat(); })) return finish();
    finish();  // the counts
    if (report_.acquired + report_.uncoupled == 0)
      return fail("no scan point could be reached" + (first_gap_.empty() ? std::string() : ": " + first_gap_));
    report_.success = true;
    report_.message = "inspection done";
    if (report_.not_reached > 0)
      report_.message += "; " + std::to_string(report_.not_reached) + " points not reached (first: " + first_gap_ + ")";
    if (!report_.arm_faults.empty())
      report_.message += "; " + std::to_string(report_.arm_faults.size()) +
                         " arm faults recovered (first: " + report_.arm_faults.front() + ")";
    feedback("done", plan.empty() ? 0 : plan.back().index);
    return report_;
  }

 private:
  static double seconds(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  template <typename F>
  bool stage(const char* name, F&& step) {
    if (cancelledNow()) return false;
    feedback(name, 0);
    const auto t0 = std::chrono::steady_clock::now();
    const StepResult r = step();
    report_.timing.emplace_back(name, seconds(t0));
    if (cancelledNow()) return false;
    if (!r.ok) {
      fail(std::string(name) + ": " + r.message);
      return false;
    }
    return true;
  }

  bool cancelledNow() {
    if (report_.preempted) return true;
    if (!ports_.cancelled()) return false;
    report_.preempted = true;
    report_.message = "cancelled";
    ports_.halt();
    if (in_contact_) {  // lift off to the standoff of the point it was at: out of contact, not moving
      const StepResult lift = ports_.moveProbe(standoffPose(current_, o_.standoff), Motion::kLiftOff);
      in_contact_ = !lift.ok;
      report_.message +=
          lift.ok ? "; arm halted and lifted to the standoff" : "; arm halted, lift off failed: " + lift.message;
    } else {
      report_.message += "; arm halted";
    }
    return true;
  }

  MissionReport fail(const std::string& why) {
    report_.success = false;
    if (report_.message.empty()) report_.message = why;
    return report_;
  }

  MissionReport finish() {
    report_.acquired = report_.uncoupled = report_.not_reached = 0;
    for (const PointRecord& p : report_.points) {
      report_.acquired += p.acquired;
      report_.uncoupled += p.uncoupled;
      report_.not_reached += p.not_reached;
    }
    return report_;
  }

  void feedback(const char* stage, std::uint32_t point) {
    MissionFeedback f;
    f.stage = stage;
    f.point = point;
    f.points_total = static_cast<std::uint32_t>(report_.points.size());
    std::size_t settled = 0;
    for (const PointRecord& p : report_.points) settled += !p.not_reached;
    f.progress = report_.points.empty() ? 0.0 : static_cast<double>(settled) / report_.points.size();
    f.tip_error = tip_error_;
    ports_.feedback(f);
  }

  enum class Moved { kDone, kRefused, kStopped };

  /** One motion; a refusal (the arm did not move) comes back with its reason, any other failure ends the mission. */
  Moved tryMove(const ToolPose& target, Motion kind, std::string* why) {
    if (cancelledNow()) return Moved::kStopped;
    const StepResult r = ports_.moveProbe(target, kind);
    if (cancelledNow()) return Moved::kStopped;
    if (r.ok) {
      current_ = target;
      return Moved::kDone;
    }
    *why = std::string(toString(kind)) + ": " + r.message;
    if (r.refused) return Moved::kRefused;
    if (r.arm_fault && static_cast<int>(report_.arm_faults.size()) < o_.arm_recoveries)
      return recover(target, kind, why);
    fail(*why);
    return Moved::kStopped;
  }

  /** After an arm fault in a motion to @p target: the driver recovered, then off the surface to the target's standoff
   *  (the arm stopped somewhere on the way, maybe in contact), then onto it again for a motion that ends in contact,
   *  or the motion again otherwise. Nothing was acquired at the target yet, so no point is lost or doubled. */
  Moved recover(const ToolPose& target, Motion kind, std::string* why) {
    report_.arm_faults.push_back(*why);
    const StepResult r = ports_.recoverArm();
    if (cancelledNow()) return Moved::kStopped;
    if (!r.ok) {
      fail(*why + "; the arm's recovery failed: " + r.message);
      return Moved::kStopped;
    }
    const bool contact = kind == Motion::kApproach || kind == Motion::kScanStep;
    if (contact) {
      const Moved off = tryMove(standoffPose(target, o_.standoff), Motion::kLiftOff, why);
      if (off != Moved::kDone) {
        if (off == Moved::kRefused) fail(*why);
        return Moved::kStopped;
      }
    }
    return tryMove(target, contact ? Motion::kApproach : kind, why);
  }

  /** A motion the mission cannot go on without (a refusal ends it too). */
  bool move(const ToolPose& target, Motion kind) {
    std::string why;
    const Moved m = tryMove(target, kind, &why);
    if (m == Moved::kRefused) fail(why);
    return m == Moved::kDone;
  }

  /** Points [begin, end) recorded not reached, with the reason. */
  void unreached(std::size_t begin, std::size_t end, const std::string& why) {
    for (std::size_t i = begin; i < end; ++i) {
      report_.points[i].not_reached = true;
      report_.points[i].message = why;
    }
    if (first_gap_.empty()) first_gap_ = why;
  }

  /** One line: standoff and approach (either refused: the line is not reached, the next line is tried), its points
   *  (a scan step refused: that point is not reached, the next is tried from where the probe is), lift off.
   *  @return false when the mission ends here */
  bool scanLine(const std::vector<MissionPoint>& plan, std::size_t begin, std::size_t end) {
    ToolPose start = plan[begin].pose;
    std::string why;
    // A motion towards the line: refused, the whole line is recorded not reached.
    const std::string line = "line " + std::to_string(plan[begin].line) + " ";
    auto toLine = [&](const ToolPose& target, Motion kind) {
      const Moved m = tryMove(target, kind, &why);
      if (m == Moved::kRefused) unreached(begin, end, line + why);
      return m;
    };
    Moved m = toLine(standoffPose(start, o_.standoff), Motion::kStandoff);
    if (m != Moved::kDone) return m == Moved::kRefused;
    std::array<double, 3> offset{{0, 0, 0}};
    if (servo_) {  // the visual servo's correction of the line's start, measured at the standoff
      start = servo_->correct(start, &tip_error_);
      for (int a = 0; a < 3; ++a) offset[a] = start.position[a] - plan[begin].pose.position[a];
      m = toLine(standoffPose(start, o_.standoff), Motion::kStandoff);
      if (m != Moved::kDone) return m == Moved::kRefused;
    }
    for (std::size_t i = begin; i < end; ++i) {  // the line's points shifted as its start was (the servo's offset)
      for (int a = 0; a < 3; ++a) report_.points[i].point.pose.position[a] = plan[i].pose.position[a] + offset[a];
      if (i == begin) report_.points[i].point.pose.orientation = start.orientation;
    }
    press_ = 0.0;  // each line starts on the planned surface
    m = toLine(report_.points[begin].point.pose, Motion::kApproach);
    if (m != Moved::kDone) return m == Moved::kRefused;
    in_contact_ = true;
    for (std::size_t i = begin; i < end; ++i) {
      feedback("scanning", plan[i].index);
      if (i > begin) {
        m = tryMove(standoffPose(report_.points[i].point.pose, -press_), Motion::kScanStep, &why);
        if (m == Moved::kRefused) {
          unreached(i, i + 1, "point " + std::to_string(plan[i].index) + " " + why);
          continue;
        }
        if (m != Moved::kDone) return false;
      }
      if (!acquirePoint(report_.points[i])) return false;
    }
    if (!move(standoffPose(current_, o_.standoff), Motion::kLiftOff)) return false;
    in_contact_ = false;
    return true;
  }

  bool acquirePoint(PointRecord& rec) {
    int retries = 0;
    double press = press_;  // how far past the planned point the probe is pressed now
    while (true) {
      if (cancelledNow()) return false;
      const AcquireResult a = ports_.acquire(rec.point.index);
      rec.message = a.message;
      if (a.status == AcquireStatus::kDisconnected) {
        // The same point again once the instrument is back: nothing was stored for it.
        if (++rec.reconnect_waits > o_.reconnect_attempts) {
          fail("scan point " + std::to_string(rec.point.index) + ": the instrument did not come back: " + a.message);
          return false;
        }
        bool back = false;
        const auto t0 = std::chrono::steady_clock::now();
        while (!back && seconds(t0) < o_.reconnect_timeout) {
          if (cancelledNow()) return false;
          back = ports_.waitInstrument(std::min(1.0, o_.reconnect_timeout));
        }
        continue;
      }
      if (a.status == AcquireStatus::kFailed) {
        fail("scan point " + std::to_string(rec.point.index) + ": " + a.message);
        return false;
      }
      ++rec.acquisitions;
      rec.not_reached = false;
      if (a.status == AcquireStatus::kCoupled) {
        rec.acquired = true;
        rec.uncoupled = false;
        rec.press = press;
        press_ = press;  // the line's next points start from the press that coupled here
        return true;
      }
      if (retries++ >= o_.coupling_retries) {
        rec.uncoupled = true;
        return true;
      }
      // Re-approach: lift a little, press on again at the same point, a little further each time.
      press = std::min(press_ + retries * o_.reapproach_press, std::max(o_.max_press, press_));
      if (!move(standoffPose(rec.point.pose, o_.reapproach_standoff), Motion::kReapproachLift)) return false;
      std::string why;
      const Moved m = tryMove(standoffPose(rec.point.pose, -press), Motion::kApproach, &why);
      if (m == Moved::kRefused) {  // the probe stays lifted there (the next step goes on from it): uncoupled, why
        rec.uncoupled = true;
        rec.message += "; re-approach refused: " + why;
        return true;
      }
      if (m != Moved::kDone) return false;
    }
  }

  MissionPorts& ports_;
  const MissionOptions& o_;
  ServoCorrection* servo_;
  MissionReport report_;
  ToolPose current_;
  bool in_contact_ = false;
  double press_ = 0.0;  // m past the planned points along the probe z: the press that last coupled on this line
  double tip_error_ = 0.0;
  std::string first_gap_;  // why the first point not reached was not
};

}  // namespace

MissionReport runMission(MissionPorts& ports, const MissionOptions& options, ServoCorrection* servo) {
  options.validate();
  return Run(ports, options, servo).go();
}

void writeMissionLog(const std::string& folder, const MissionReport& r, const std::string& plan_frame) {
  YAML::Emitter log;
  log << YAML::BeginMap << YAML::Key << "success" << YAML::Value << r.success << YAML::Key << "preempted" << YAML::Value
      << r.preempted << YAML::Key << "message" << YAML::Value << YAML::DoubleQuoted << r.message << YAML::Key
      << "plan_frame" << YAML::Value << plan_frame << YAML::Key << "arm_faults_recovered" << YAML::Value
      << YAML::BeginSeq;
  for (const std::string& f : r.arm_faults) log << YAML::DoubleQuoted << f;
  log << YAML::EndSeq << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
  for (const PointRecord& p : r.points) {
    log << YAML::Flow << YAML::BeginMap << YAML::Key << "index" << YAML::Value << p.point.index << YAML::Key << "line"
        << YAML::Value << p.point.line;
    const char* axes[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) log << YAML::Key << axes[a] << YAML::Value << p.point.pose.position[a];
    log << YAML::Key << "acquired" << YAML::Value << p.acquired << YAML::Key << "uncoupled" << YAML::Value
        << p.uncoupled << YAML::Key << "not_reached" << YAML::Value << p.not_reached << YAML::Key << "acquisitions"
        << YAML::Value << p.acquisitions << YAML::Key << "reconnect_waits" << YAML::Value << p.reconnect_waits
        << YAML::Key << "press" << YAML::Value << p.press << YAML::Key << "message" << YAML::Value << YAML::DoubleQuoted
        << p.message << YAML::EndMap;
  }
  log << YAML::EndSeq << YAML::EndMap;
  YAML::Emitter timing;
  timing << YAML::BeginMap;
  for (const auto& t : r.timing) timing << YAML::Key << t.first << YAML::Value << t.second;
  timing << YAML::EndMap;
  for (const auto& f : {std::make_pair(std::string("mission_log.yaml"), log.c_str()),
                        std::make_pair(std::string("timing.yaml"), timing.c_str())}) {
    const std::string path = folder + "/" + f.first;
    std::ofstream out(path);
    out << f.second << "\n";
    if (!out) throw std::runtime_error("mission: cannot write " + path);
  }
}

}  // namespace snake_inspection
