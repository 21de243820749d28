/**
 * @file mission.h
 * @brief The inspection mission's sequence, ROS-free: navigate -> capture -> plan -> insertion -> per line: standoff
 *        (where the visual servo corrects the target), approach, scan stopping at each point, acquire -> retreat ->
 *        results. The node (nodes/inspection_executive.cpp) gives it its ports: the actions and services of the
 *        robot; the tests give it fakes.
 *
 * Per scan point: move to the point, acquire (stored). Not coupled: re-approach (lift to the re-approach standoff
 * and press on again) and acquire again, up to `coupling_retries` times; still not coupled, the point is recorded as
 * uncoupled and the scan goes on. The instrument not connected (dropped): wait for the reconnection (up to
 * `reconnect_timeout`, `reconnect_attempts` times) and acquire the same point again, so no point is lost and none is
 * acquired twice while coupled. Cancel at any time (checked before every step and while waiting): the arm is halted,
 * then lifted to the standoff of the point it was at (out of contact, not moving), and the mission ends preempted.
 */
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <snake_common/options.h>

namespace snake_inspection {

/** @brief A probe pose in the plan's frame: position (m) and orientation (unit quaternion x, y, z, w); probe z
 *  along the inward surface normal. */
struct ToolPose {
  std::array<double, 3> position{{0, 0, 0}};        ///< m
  std::array<double, 4> orientation{{0, 0, 0, 1}};  ///< x, y, z, w
};

/** @brief @p pose moved by @p distance along its own -z (off the surface, towards the probe's back). */
ToolPose standoffPose(const ToolPose& pose, double distance);

/**
 * @brief Where the insertion ends when it deploys short of the work: the straight arm's tip on the feed axis.
 *
 * The arm feeds along its mount's x axis; tool0 is put on that axis, turned as the mount (the straight arm's tip), at
 * the depth where the tip frame lies @p distance before @p first_standoff along the axis. From there the lines'
 * standoffs are reached with the spine kept (the distal joints bend). An insertion straight to an off-axis standoff
 * needs an S-bend of the whole body (0.25 m along the axis for 50 mm sideways at the planner's 0.36 m bend radius),
 * more than the room behind a wall's opening.
 * @param mount the arm mount in the plan frame
 * @param tool_to_tip the tip frame (probe) in tool0
 * @param first_standoff the tip frame's first standoff in the plan frame
 * @param distance m before the standoff's depth along the axis (> 0)
 * @return the tip frame's pose in the plan frame
 */
ToolPose deployPose(const ToolPose& mount, const ToolPose& tool_to_tip, const ToolPose& first_standoff,
                    double distance);

/**
 * @brief Whether (x, y) lies inside the polygon @p corners (an Inspect goal's region of interest, given in the x-y
 *        plane of its frame, e.g. the specimen frame's surface coordinates); a point on an edge counts as inside.
 * @throws std::invalid_argument naming the problem: fewer than 3 corners, a corner not finite, no area
 */
bool insideOutline(const std::vector<std::array<double, 2>>& corners, double x, double y);

/** @brief One point of the scan plan. */
struct MissionPoint {
  std::uint32_t index = 0;  ///< scan point index (stored with its frame)
  std::uint32_t line = 0;   ///< raster line
  ToolPose pose;            ///< probe pose on the surface
};

/** @brief Mission settings (config/inspection_mission.yaml, map `mission:`, its `executive:` part). */
struct MissionOptions {
  double standoff = 0.010;             ///< m off the surface before each line's approach (and after it)
  double reapproach_standoff = 0.003;  ///< m lifted for a re-approach at an uncoupled point
  int coupling_retries = 1;            ///< re-approaches at an uncoupled point before it is recorded uncoupled
  double reapproach_press = 0.001;     ///< m: each re-approach presses this much further along the probe z past the
                                       ///< planned point (the end effector's compliance takes it up), up to max_press;
                                       ///< the press that coupled carries on along the line (an arm error there)
  double max_press = 0.003;            ///< m, the deepest press past the planned point
  double reconnect_timeout = 10.0;     ///< s waited for the instrument per attempt
  int reconnect_attempts = 3;          ///< waits at one point before the mission fails
  int arm_recoveries = 2;  ///< arm driver faults recovered in one mission (recover, off the surface, the motion
                           ///< again) before a fault ends it; 0: the first fault ends it
  bool navigate = true;    ///< drive the base first
  bool capture = true;     ///< capture the scene (model, surface, plan) first

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "mission.executive") const;
};

/** @brief MissionOptions from an `executive:` map (every key optional). @param map reader of the map */
MissionOptions loadMissionOptions(const snake_common::OptionsReader& map);

/** @brief Everything config/inspection_mission.yaml holds for node inspection_executive (map `mission:`). */
struct ExecutiveNodeOptions {
  MissionOptions executive;                                      ///< `executive:`
  std::string move_base_action = "move_base";                    ///< `names.move_base` (move_base_msgs/MoveBase)
  std::string capture_action = "capture/capture_scene";          ///< `names.capture` (snake_msgs/CaptureScene)
  std::string scan_plan_topic = "capture/scan_plan";             ///< `names.scan_plan` (snake_msgs/ScanPlan, latched)
  std::string move_tool_action = "arm_motion/move_tool";         ///< `names.move_tool` (snake_msgs/MoveTool)
  std::string acquire_service = "ut_imaging/acquire";            ///< `names.acquire` (snake_msgs/AcquireFrame)
  std::string arm_recover_service = "snake_arm_driver/recover";  ///< `names.arm_recover` (std_srvs/Trigger)
  std::string nav_frame = "odom";                                ///< `navigation.frame`
  double nav_x = 0.0, nav_y = 0.0, nav_yaw = 0.0;                ///< `navigation.x`, `y` (m), `yaw_deg`: the base goal
  std::string tip_frame = "probe";                               ///< `motion.tip_frame`
  double scan_speed_scale = 0.3;                                 ///< `motion.scan_speed_scale`: along the line
  double approach_speed_scale = 0.1;                             ///< `motion.approach_speed_scale`: onto the surface
  double free_speed_scale = 0.5;                                 ///< `motion.free_speed_scale`: standoffs, lifts
  double insertion_speed_scale = 1.0;  ///< `motion.insertion_speed_scale`: insertion and retrace (feed-bound)
  double deploy_distance = 0.10;       ///< `motion.deploy_distance` (m): the insertion ends on the feed axis this far
                                       ///< before the first standoff (deployPose); 0: at the first standoff itself
  std::string mount_frame = "arm_mount";  ///< `motion.mount_frame`: the frame the arm feeds along (its x axis)
  double action_timeout = 300.0;          ///< `motion.action_timeout` (s) per action
  double plan_timeout = 10.0;             ///< `motion.plan_timeout` (s) for the latched scan plan
  double ready_timeout = 60.0;  ///< `motion.ready_timeout` (s): a goal waits this long for the arm (joint_states)
  std::string output_directory = "/tmp/snake_inspection";  ///< `output.directory`: one folder per inspection
  std::string ut_storage_directory = "/tmp/snake_ut";      ///< `output.ut_storage_directory`: ut_imaging's storage
  std::string ut_reference_frame = "odom";  ///< `output.ut_reference_frame`: the frame ut_imaging stores poses in
  /// `output.bag_topics`: recorded to run.bag in the inspection folder while the mission runs (rosbag record);
  /// empty: no bag
  std::vector<std::string> bag_topics;

  /** @brief Throws snake_common::OptionsError naming the first invalid key. */
  void validate() const;
};

/** @brief Loads and validates config/inspection_mission.yaml (snake_common::OptionsError naming file and key).
 *  @param path file */
ExecutiveNodeOptions loadExecutiveNodeOptions(const std::string& path);

/** @brief Outcome of a motion or a stage. */
struct StepResult {
  bool ok = false;         ///< done
  std::string message;     ///< what happened (why not, when not ok)
  bool refused = false;    ///< not ok, and refused before anything moved (out of reach, in collision, no path): the
                           ///< arm is where it was, so the mission may go on without that motion
  bool arm_fault = false;  ///< not ok: the arm's driver faulted during the motion (the arm stopped, braked, somewhere
                           ///< between where it was and the target); recoverArm() may bring it back
};

/** @brief What one acquisition gave. */
enum class AcquireStatus { kCoupled, kUncoupled, kDisconnected, kFailed };

/** @brief One acquisition's outcome. */
struct AcquireResult {
  AcquireStatus status = AcquireStatus::kFailed;  ///< see AcquireStatus
  std::string message;                            ///< the imaging node's message
};

/** @brief Which motion a moveProbe() call is (the node picks speeds, modes and contact handling by it). */
enum class Motion { kStandoff, kApproach, kScanStep, kReapproachLift, kLiftOff };

/** @brief "standoff", "approach", ... */
const char* toString(Motion m);

/** @brief Progress reported while the mission runs. */
struct MissionFeedback {
  std::string stage;               ///< navigating | capturing | planning | inserting | scanning | retreating | done
  std::uint32_t point = 0;         ///< scan point index being worked on
  std::uint32_t points_total = 0;  ///< planned points
  double progress = 0.0;           ///< 0..1 (points settled / planned)
  double tip_error = 0.0;          ///< m, the latest servo tip error (0 without a servo)
};

/** @brief What the mission drives. Each call blocks until done; cancelled() is polled between steps. */
class MissionPorts {
 public:
  virtual ~MissionPorts() = default;
  /** @brief Drive the base to the inspection position. */
  virtual StepResult navigate() = 0;
  /** @brief Capture the scene (model cloud, surface, specimen frame). */
  virtual StepResult capture() = 0;
  /** @brief The scan plan over the region (points in line order). */
  virtual StepResult plan(std::vector<MissionPoint>* points) = 0;
  /** @brief Insert the arm through the opening to the first line's standoff. @param first_standoff its pose */
  virtual StepResult insert(const ToolPose& first_standoff) = 0;
  /** @brief Move the probe to @p target (plan frame). @param kind which motion */
  virtual StepResult moveProbe(const ToolPose& target, Motion kind) = 0;
  /** @brief Acquire and store one frame at scan point @p index. */
  virtual AcquireResult acquire(std::uint32_t index) = 0;
  /** @brief Wait for the instrument to be connected again. @param timeout s @return connected */
  virtual bool waitInstrument(double timeout) = 0;
  /** @brief After an arm fault: the driver's recover (its checks, then enabled again, holding where it stopped). */
  virtual StepResult recoverArm() = 0;
  /** @brief Back out of the part along the insertion (from the standoff). */
  virtual StepResult retreat() = 0;
  /** @brief Stop every motion now. */
  virtual void halt() = 0;
  /** @brief True once a cancel was asked for. */
  virtual bool cancelled() = 0;
  /** @brief Progress. */
  virtual void feedback(const MissionFeedback& feedback) = 0;
};

/**
 * @brief Where the visual servo plugs in: before each line's approach, at the standoff, the servo measures the tip
 *        against the target and returns the corrected target (and its tip error). The default passes the target
 *        through (open loop on the arm's model).
 */
class ServoCorrection {
 public:
  virtual ~ServoCorrection() = default;
  /** @brief The corrected target for @p target. @param tip_error receives the tip error (m) */
  virtual ToolPose correct(const ToolPose& target, double* tip_error) {
    *tip_error = 0.0;
    return target;
  }
};

/** @brief What happened at one scan point. */
struct PointRecord {
  MissionPoint point;        ///< the plan's point
  bool acquired = false;     ///< a coupled frame was stored
  bool uncoupled = false;    ///< recorded uncoupled after the retries
  bool not_reached = false;  ///< not acquired: the mission ended before it, or the arm could not get there (message)
  int acquisitions = 0;      ///< frames acquired there (coupled or not)
  int reconnect_waits = 0;   ///< waits for the instrument there
  double press = 0.0;        ///< m pressed past the planned point along the probe z when acquired
  std::string message;       ///< last acquisition's message, or why the point was not reached
};

/** @brief The mission's outcome. */
struct MissionReport {
  bool success = false;                                        ///< every stage done (uncoupled points allowed)
  bool preempted = false;                                      ///< ended by a cancel
  std::string message;                                         ///< summary or why it stopped
  std::vector<PointRecord> points;                             ///< per planned point, in plan order
  std::uint32_t acquired = 0, uncoupled = 0, not_reached = 0;  ///< counts
  std::vector<std::string> arm_faults;                         ///< each recovered arm fault: motion and driver's reason
  std::vector<std::pair<std::string, double>> timing;          ///< stage, s (wall)
};

/**
 * @brief Writes the mission's record into @p folder: mission_log.yaml (success, preempted, message, plan frame, one
 *        entry per planned point: index, line, position, acquired / uncoupled / not reached, acquisitions,
 *        reconnect waits, message) and timing.yaml (seconds per stage). @throws std::runtime_error naming the file
 */
void writeMissionLog(const std::string& folder, const MissionReport& report, const std::string& plan_frame);

/** @brief Runs the whole mission through @p ports (see the file comment). @param options validated here
 *  @param servo correction at each line's standoff (nullptr: none) */
MissionReport runMission(MissionPorts& ports, const MissionOptions& options, ServoCorrection* servo = nullptr);

}  // namespace snake_inspection
