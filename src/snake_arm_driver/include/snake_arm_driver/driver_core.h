/**
 * @file driver_core.h
 * @brief The arm driver without ROS: the CAN cycle with the 25 RMD-L motors and the brake controller, the state
 *        machine, brake sequencing, trajectory execution, streaming and the safety monitor.
 *
 * One control thread owns the bus. Every cycle (cycle_rate) it sends one request to every motor — 0xA4 (absolute
 * position with speed limit) while enabled, 0x9C (status 2) otherwise — plus 0x9A (status 1, error flags) to
 * `status1_per_cycle` motors in turn and 0x92 (multi-turn angle) to one, resends what is still unanswered at
 * `retry_fraction` of the period, and stops waiting at `reply_timeout_fraction`. Multi-turn motor angles are
 * tracked from the 14-bit encoder in every status-2 reply (the motors move far less than half a turn per cycle)
 * and re-anchored by the 0x92 reads.
 *
 * States: kUninitialized -> init() -> kEnabling -> kEnabled; halt() -> kDisabled; a fault -> kFault; recover() or
 * init() leave kDisabled / kFault. Motion (trajectories, streaming) is accepted only in kEnabled.
 *
 * Zero pose: from the home file, ~home, or (setHomeAtFirstInit()) the first init. Without one the first init's pose
 * is the joints' reference, kept through faults and recover, and motion is limited to a jog (kUnhomedJogJoint,
 * kUnhomedJogFeed) around it: the start-up pose of an un-homed arm is not its true zero.
 *
 * Brakes (SPEC section 7): on enabling, every motor runs and holds its position for brake_release_delay before the
 * brakes release; on halting, the brakes engage at once and the motors are switched off brake_engage_lead later.
 *
 * Bus faults: when a motor reaches max_missed_cycles while more than half the motors missed the cycle too, the bus
 * itself is at fault (an overload such as a flood of high-priority frames, a disconnected cable), not one motor:
 * the fault says so, and until a device answers again each cycle sends only the brake request and one motor probe,
 * so that the driver does not queue a backlog of requests that would drain for seconds after the bus recovers.
 * recover() first drops frames still queued from before.
 *
 * Safety: a motor that misses max_missed_cycles cycles, reports an error flag or reaches max_temperature, a bus
 * error, or a gap in the streaming commands longer than command_timeout, halts every motor and engages every brake
 * in the same cycle, and latches kFault with a message naming the cause, until recover().
 *
 * Thread safety: every public method may be called from any thread.
 */
#pragma once

#include <snake_arm_driver/brake_sequencer.h>
#include <snake_arm_driver/bus_statistics.h>
#include <snake_arm_driver/encoder_tracker.h>
#include <snake_arm_driver/home_store.h>
#include <snake_arm_driver/motor_status.h>
#include <snake_arm_driver/options.h>
#include <snake_arm_driver/trajectory.h>
#include <snake_arm_driver/trajectory_follower.h>
#include <snake_arm_driver/transmission.h>
#include <snake_can/brake.h>
#include <snake_can/can_bus.h>
#include <snake_can/rmd.h>
#include <snake_can/rmd_exchange.h>
#include <snake_common/control_loop.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace snake_arm_driver {

/** @brief Driver state. */
enum class DriverState { kUninitialized, kEnabling, kEnabled, kDisabled, kFault };
/** @brief Name of a state ("enabled", ...). */
const char* toString(DriverState s);

/** @brief A consistent picture of the driver after one cycle. */
struct Snapshot {
  DriverState state = DriverState::kUninitialized;
  std::string fault;   ///< why kFault (or why init() refused), empty otherwise
  double stamp = 0.0;  ///< s, steady clock, end of the cycle
  uint64_t cycle = 0;
  DofVector joints = DofVector::Zero();  ///< feed m, joints rad
  DofVector joint_velocities = DofVector::Zero();
  std::array<MotorStatus, kMotors> motors{};
  uint32_t brake_holding_mask = 0;
  bool homed = false;            ///< a zero pose was loaded from or written to the home file
  std::string home_error;        ///< why the home file was refused (names file and key); empty when read or absent
  double cycle_rate = 0.0;       ///< Hz, measured over the last second
  double bus_load = 0.0;         ///< 0..1, bits on the wire over the last second / bitrate
  double round_trip_p99 = 0.0;   ///< s, over the last second
  uint64_t frames_rejected = 0;  ///< malformed or unexpected frames since start
  uint64_t replies_missed = 0;   ///< requests whose reply never came, since start
  bool trajectory_active = false;
  bool streaming = false;
  bool realtime = false;               ///< the control thread runs under SCHED_FIFO
  snake_common::CycleStatistics loop;  ///< the control loop since start: periods, busy times, lateness, overruns
  std::string bus_fault;               ///< the bus itself failed (overload, bus-off, write errors): why; empty when not
  uint64_t stale_frames_dropped = 0;   ///< frames left queued from before a recover, dropped unread, since start
};

/** @brief Progress of the current (or last) trajectory. */
struct TrajectoryStatus {
  uint64_t id = 0;
  TrajectoryOutcome outcome = TrajectoryOutcome::kRunning;
  std::string message;
  double time = 0.0;  ///< s since the start
  DofVector desired = DofVector::Zero();
  DofVector desired_velocity = DofVector::Zero();
  DofVector actual = DofVector::Zero();
};

/** @brief The driver. */
class DriverCore {
 public:
  /**
   * @param options validated options
   * @param model arm model (limits)
   * @param transmission joint <-> motor map (relative to the zero pose)
   * @param bus an open bus; the core owns it
   */
  DriverCore(const DriverOptions& options, const snake_kinematics::ArmModel& model,
             std::unique_ptr<Transmission> transmission, std::unique_ptr<snake_can::CanBus> bus);
  ~DriverCore();

  /** @brief Starts the control thread (reads the motors; nothing moves before init()). */
  void start();
  /** @brief Halts, engages the brakes and stops the control thread. */
  void stop();

  /**
   * @brief Start-up check and enable: every motor must answer without errors; then motors hold, brakes release.
   *
   * Returns once the arm is ready for motion (kEnabled) or enabling failed.
   * @param[out] message why it refused (names the motor), or what it did
   * @return true when the arm is enabled
   */
  bool init(std::string* message);
  /** @brief Stops motion, holds, engages the brakes, switches the motors off; state kDisabled. */
  bool halt(std::string* message);
  /** @brief Clears motor errors and the latched fault, re-checks every motor, and enables again. */
  bool recover(std::string* message);
  /** @brief Stores the current motor angles as the zero pose (and in the home file). */
  bool home(std::string* message);
  /**
   * @brief Engages or releases brakes by hand (only while no motion is commanded; releasing needs kEnabled).
   * @param engage engage or release  @param motor_ids empty = all
   */
  bool setBrakes(bool engage, const std::vector<int>& motor_ids, std::string* message);

  /**
   * @brief Starts a trajectory (replaces a running one, which ends kPreempted).
   * @return the trajectory id, or 0 when refused (then @p status says why)
   */
  uint64_t startTrajectory(const std::vector<std::string>& names, const std::vector<RawPoint>& points,
                           const Tolerances& tolerances, TrajectoryStatus* status);
  /** @brief Status of trajectory @p id (the latest one if it is no longer current). */
  TrajectoryStatus trajectoryStatus(uint64_t id) const;
  /** @brief Cancels trajectory @p id: the arm holds where it is. */
  void cancelTrajectory(uint64_t id);

  /**
   * @brief Streaming position command (e.g. from a servo loop). Starts the command-stream watchdog.
   * @return false (and why) when not enabled, a trajectory runs, or the target is invalid
   */
  bool streamCommand(const std::vector<std::string>& names, const std::vector<double>& positions, std::string* message);

  /** @brief The latest snapshot. */
  Snapshot snapshot() const;
  /** @brief Called from the control thread after every cycle (keep it short). */
  void setCycleCallback(std::function<void(const Snapshot&)> cb);

  const DriverOptions& options() const { return options_; }

  /**
   * @brief For an arm known to be at its zero pose when the driver first enables (the simulator's arm starts
   *        straight): the first successful init() takes the current pose as the zero pose, as ~home would, without
   *        writing the home file. Call before start().
   */
  void setHomeAtFirstInit(bool on) { home_at_first_init_ = on; }

  /** @brief Without a valid zero pose (not homed) targets stay within this of the start-up pose: rad per joint. */
  static constexpr double kUnhomedJogJoint = 5.0 * 3.14159265358979323846 / 180.0;
  /** @brief The same for the feed, m. */
  static constexpr double kUnhomedJogFeed = 0.005;

 private:
  using Clock = std::chrono::steady_clock;

  bool startEnabling(std::string* message);
  std::string checkMotorSpeeds(const Trajectory& t) const;
  /** @brief "" when every tolerance is a number (NaN would silently disable the check), else why not. */
  std::string checkTolerances(const Tolerances& tolerances) const;
  std::string motionRefusal() const;
  /// "" when homed or @p q is within the jog of the start-up pose, else why not (names the DOF).
  std::string jogRefusal(const DofVector& q) const;
  /// Sets the zero pose to the motors' angles now.
  void zeroHere();
  static constexpr double kMaxTrajectoryDuration = 3600.0;  ///< s
  static constexpr double kSlowestStreamPeriod = 0.02;      ///< s: ~command is documented at >= 50 Hz
  void run();
  /// One cycle: the requests, the exchange, what the replies say, the safety monitor, enabling, the snapshot.
  void cycle();
  /// A mode command every motor gets with the next cycle instead of its position/status request.
  enum class OneShot { kNone, kRun, kStop, kOff };
  /// The cycle's requests (trajectory step, motor commands, status-1 and multi-turn reads); the one-shot it sent.
  OneShot addRequests(snake_can::rmd::Exchange& ex, Clock::time_point now);
  /// Replies and misses per motor, the brake controller's answer, one-shot repeats and the motors-off step.
  void accountReplies(const snake_can::rmd::Exchange& ex, OneShot sent_oneshot);
  /// Enabling: hold, then release the brakes, enabled once all have released.
  void stepEnabling(Clock::time_point now);
  /// The snapshot, and the cycle callback.
  void publish(Clock::time_point end);
  /// A new exchange for the 25 motors (motor index i has motorId(i)).
  snake_can::rmd::Exchange newExchange() const;
  /// Runs @p ex (the brake request as its extra frame, if set); false, with the driver halted, on a bus failure.
  bool exchange(snake_can::rmd::Exchange& ex, Clock::time_point retry_at, Clock::time_point deadline,
                const snake_can::brake::Request* brake_request = nullptr);
  void handleReply(int index, const snake_can::rmd::Reply& reply, double round_trip, Clock::time_point now);
  /// Brake controller status frames (any valid one is its current state); true when @p frame was one.
  bool handleBrakeFrame(snake_can::rmd::Exchange& ex, const snake_can::Frame& frame,
                        const snake_can::brake::Request* sent);
  bool checkMotors(bool clear_errors, std::string* message);
  void haltNow(const std::string& fault);
  /// "" unless a motor went silent while most others missed the cycle too: then the bus fault, in words.
  std::string busSilence() const;
  /// Reads and drops what the bus still holds (replies to requests from before); the number dropped.
  uint64_t dropStaleFrames();
  void sendBrakes(uint32_t engage_mask);
  void updateJoints();
  void monitorSafety(Clock::time_point now);
  void stepTrajectory(Clock::time_point now);
  bool runOnThread(const std::function<bool(std::string*)>& fn, std::string* message);
  void loadHome();
  bool saveHome(std::string* message);
  double seconds(Clock::time_point t) const;

  DriverOptions options_;
  snake_kinematics::ArmModel model_;
  std::vector<std::string> dof_names_;  ///< model_.jointNames(): the names in messages and refusals
  std::unique_ptr<Transmission> transmission_;
  std::unique_ptr<snake_can::CanBus> bus_;
  HomeStore home_store_;
  Clock::time_point t0_;

  // Owned by the control thread.
  std::array<MotorStatus, kMotors> motors_{};
  std::array<MultiTurnTracker, kMotors> trackers_{};  ///< multi-turn angles from the encoder readings
  BrakeSequencer brakes_;
  BusStatistics bus_stats_;
  MotorVector zero_ = MotorVector::Zero();    ///< motor angles of the zero pose
  MotorVector target_ = MotorVector::Zero();  ///< commanded motor angles (absolute)
  bool homed_ = false;
  /// zero_ is the reference of the joint angles (home file, ~home, or the first init's pose while not homed); it
  /// is taken once and kept through faults and recover: the multi-turn tracking carries it.
  bool zero_set_ = false;
  bool home_at_first_init_ = false;
  std::string home_error_;
  DriverState state_ = DriverState::kUninitialized;
  std::string fault_;
  OneShot oneshot_ = OneShot::kNone;
  int status1_next_ = 0;
  int angle_next_ = 0;
  uint64_t cycle_count_ = 0;
  DofVector joints_ = DofVector::Zero();
  DofVector joint_velocities_ = DofVector::Zero();
  TrajectoryFollower follower_;  ///< the running trajectory, its resolved tolerances and the verdict
  Clock::time_point trajectory_start_{};
  bool trajectory_running_ = false;
  bool streaming_ = false;
  Clock::time_point last_stream_{};
  DofVector stream_target_ = DofVector::Zero();
  uint64_t frames_rejected_ = 0;
  uint64_t replies_missed_ = 0;
  std::string bus_error_;    ///< the last bus failure of an exchange
  std::string bus_fault_;    ///< the bus is at fault (Snapshot::bus_fault)
  bool bus_silent_ = false;  ///< no device answered in the last cycle while bus_fault_: probe only
  int probe_next_ = 0;
  uint64_t stale_dropped_ = 0;

  // Shared with other threads.
  mutable std::mutex mutex_;
  Snapshot snapshot_;
  TrajectoryStatus traj_status_;
  uint64_t next_traj_id_ = 1;
  std::function<void(const Snapshot&)> callback_;
  std::deque<std::function<void()>> tasks_;
  std::atomic<bool> running_{false};
  std::unique_ptr<snake_common::FixedRateLoop> loop_;  ///< made by start(), run by the control thread
  std::thread thread_;
};

}  // namespace snake_arm_driver
