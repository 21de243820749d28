/**
 * @file driver_core.h
 * @brief The base driver without ROS: the CAN cycle with the two RMD-L wheel drives (speed control 0xA2),
 *        acceleration limiting, the command watchdog, wheel odometry and the safety monitor.
 *
 * One control thread owns the bus; it runs on snake_common::FixedRateLoop (cycle_rate, SCHED_FIFO at
 * realtime_priority where permitted). Every cycle it sends one request to each motor — 0xA2 (speed) while running,
 * 0x9C (status 2) otherwise, or a one-shot 0x81 stop — plus 0x9A (status 1: temperature, voltage, error flags) to one
 * motor in turn; what is unanswered at retry_fraction of the period after sending is resent once, and the cycle
 * stops waiting at reply_timeout_fraction of the period after sending. The multi-turn motor angle is tracked from
 * the 14-bit encoder of every status-2 reply, unwrapped to the turn count nearest to what the reported speed
 * predicts (so a few missed replies at full speed, 0.2 turn per cycle, do not lose turns), and anchored by 0x92 at
 * start-up and recovery. Odometry integrates the measured wheel rotation (WheelOdometry); the twist is that of the
 * reported speeds.
 *
 * States: kStarting (every motor must answer 0x92, status 1 and status 2 without error flags and below
 * max_temperature) -> kRunning; stopMotion() -> kStopped; a fault -> kFault. recover() leaves kStopped and kFault.
 * Velocity commands are accepted in every state but move the wheels only in kRunning.
 *
 * Watchdog: without a valid command for cmd_timeout the target becomes zero and the base ramps to rest at the
 * acceleration limits (one step of max acceleration / cycle_rate per cycle).
 *
 * Safety: a motor missing max_missed_cycles cycles, an error flag, a temperature >= max_temperature, or a bus
 * error sends 0x81 (stop) to both motors with the next cycle, zeroes the ramp, and latches kFault with a Fault
 * naming the motor and the cause, until recover().
 *
 * Thread safety: every public method may be called from any thread. The control thread shares one
 * priority-inheritance mutex with the callers, held only to copy; it never waits for a caller otherwise.
 */
#pragma once

#include <snake_base_driver/diff_drive.h>
#include <snake_base_driver/options.h>
#include <snake_can/can_bus.h>
#include <snake_can/rmd.h>
#include <snake_can/rmd_exchange.h>
#include <snake_common/control_loop.h>
#include <snake_common/status.h>

#include <array>
#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace snake_base_driver {

/** @brief Driver state. */
enum class BaseState { kStarting, kRunning, kStopped, kFault };
/** @brief Name of a state ("running", ...). */
const char* toString(BaseState s);

/** @brief Index of a wheel motor in the arrays below. */
enum Wheel { kLeft = 0, kRight = 1 };
constexpr int kWheels = 2;

/** @brief What the driver knows of one wheel drive: its readings (name "left" / "right") and its health. */
struct WheelMotorStatus : snake_can::rmd::MotorReadings {
  bool status1_seen = false;     ///< a status-1 reply arrived since the last (re)check
  double commanded_speed = 0.0;  ///< rad/s, motor shaft, the last 0xA2
  /// What is wrong with the motor now, by the rules of the safety monitor (kNoReply, kDevice); code kNone when
  /// nothing is. Subject and motor_id name the motor.
  snake_common::Fault fault;
};

/** @brief What became of a velocity command. */
enum class CommandResult { kAccepted, kClamped, kRejected };

/** @brief A velocity command's result and, unless accepted as given, why. */
struct CommandOutcome {
  CommandResult result = CommandResult::kAccepted;
  /// ok when accepted as given; kInvalidArgument when rejected (a non-finite component, named as the subject),
  /// kOutOfRange when clamped (the message names the limit and the value applied).
  snake_common::Status status;
};

/** @brief A consistent picture of the driver after one cycle. */
struct Snapshot {
  using Clock = std::chrono::steady_clock;

  BaseState state = BaseState::kStarting;
  /// Why the driver is not running: the latched fault (kFault), the stop request (kStopped, kNotReady), or what the
  /// start-up check waits for (kStarting); code kNone while running.
  snake_common::Fault fault;
  Clock::time_point time{};  ///< end of the cycle's exchange: the instant of the pose, wheel angles and speeds
  uint64_t cycle = 0;
  Pose2D pose;                                                ///< odometry
  Eigen::Matrix3d pose_covariance = Eigen::Matrix3d::Zero();  ///< (x, y, yaw)
  double distance = 0.0;                                      ///< m, odometry path length
  Twist2D measured;                                           ///< twist of the reported wheel speeds
  Twist2D commanded;                                          ///< after limits and ramp, what the wheels were told
  Twist2D target;                             ///< the latest valid command after limits (zero once the watchdog fired)
  std::array<double, kWheels> wheel_angle{};  ///< rad, since start-up, positive rolling forwards
  std::array<double, kWheels> wheel_speed{};  ///< rad/s, reported
  std::array<WheelMotorStatus, kWheels> motors{};
  bool watchdog_fired = false;  ///< no valid command for cmd_timeout
  double command_age = -1.0;    ///< s since the last valid command at the start of the cycle (< 0: none yet)
  uint64_t commands_rejected = 0;
  uint64_t commands_clamped = 0;
  double cycle_rate = 0.0;       ///< Hz, measured over the last second
  double bus_load = 0.0;         ///< 0..1 over the last second
  double round_trip_p99 = 0.0;   ///< s, over the last second
  uint64_t frames_rejected = 0;  ///< malformed or unexpected frames (late replies among them) since start
  uint64_t replies_missed = 0;   ///< requests whose reply never came, since start
  /// Of replies_missed, those of exchanges the control thread itself ended late (more than kLateExchangeEnd after
  /// their deadline: the driver, not the bus or the motor, was not running in time).
  uint64_t replies_missed_driver_late = 0;
  snake_common::DurationHistogram round_trip;    ///< request -> matched reply, since start
  snake_common::DurationHistogram exchange_end;  ///< how late exchanges that waited to their deadline ended
  bool odometry_valid = false;                   ///< both angles anchored: pose and wheel angles mean something
};

/** @brief An exchange that ends later than this after its deadline counts as ended late by the driver. */
constexpr double kLateExchangeEnd = 1e-3;

/** @brief Cycle rate, bits on the wire and the 99th-percentile round trip over the last second. */
class LastSecondFigures {
 public:
  /** @brief One cycle that ended at @p t (s) and put @p bits on the wire. */
  void addCycle(double t, uint64_t bits);
  /** @brief One request -> reply round trip (s) completed at @p t (s). */
  void addRoundTrip(double t, double rtt) { round_trips_.emplace_back(t, rtt); }
  double cycleRate() const { return static_cast<double>(cycles_.size()); }  ///< Hz
  double bitRate() const { return static_cast<double>(bits_); }             ///< bit/s
  double roundTripP99() const;                                              ///< s (0 without replies)

 private:
  std::deque<std::pair<double, uint64_t>> cycles_;
  std::deque<std::pair<double, double>> round_trips_;
  uint64_t bits_ = 0;
};

/** @brief The driver. */
class BaseDriverCore {
 public:
  using Clock = std::chrono::steady_clock;

  /**
   * @param options validated here
   * @param bus an open bus; the core owns it
   * @throws OptionsError for invalid options
   */
  BaseDriverCore(const BaseDriverOptions& options, std::unique_ptr<snake_can::CanBus> bus);
  ~BaseDriverCore();

  /** @brief Starts the control thread (start-up check, then running). A stopped core does not start again. */
  void start();
  /** @brief Stops both motors (0x81) and the control thread. */
  void stop();

  /**
   * @brief A velocity command (cmd_vel): clamped to the limits, applied through the acceleration ramp.
   *        A rejected command (non-finite) is ignored and the watchdog keeps counting.
   */
  CommandOutcome setVelocity(double v, double omega);

  /**
   * @brief Stops both motors and latches kStopped until recover().
   * @return ok once the control thread has done it; kNotReady when it is not running, kTimeout when it did not
   *         answer within 1 s
   */
  snake_common::Status stopMotion();
  /**
   * @brief Clears the motors' error flags and the latched fault, re-checks both motors (waits up to 1 s) and runs.
   * @return ok when both motors pass (or nothing was to recover); otherwise the Fault of the motor that does not
   *         (kNoReply, kDevice; subject and motor_id name it), kNotReady when the control thread is not running,
   *         kTimeout when it did not answer
   */
  snake_common::Status recover();

  /** @brief The latest snapshot. */
  Snapshot snapshot() const;
  /** @brief The control loop's statistics: period, busy time and wake-up lateness histograms, overruns. */
  snake_common::CycleStatistics loopStatistics() const;
  /**
   * @brief Called from the control thread after every cycle with the new snapshot. It runs at the control thread's
   *        priority inside the cycle: it must not block (no ROS calls, no locks a normal thread holds for long).
   */
  void setCycleCallback(std::function<void(const Snapshot&)> cb);

  const BaseDriverOptions& options() const { return options_; }

 private:
  using Mutex = snake_common::PriorityInheritanceMutex;
  using Lock = std::lock_guard<Mutex>;

  void cycle();
  void leaveStanding();
  /// Runs @p ex; false, with both wheels stopped and a fault, on a bus failure.
  bool exchange(snake_can::rmd::Exchange& ex, Clock::time_point retry_at, Clock::time_point deadline);
  void handleReply(int i, const snake_can::rmd::Reply& reply, double round_trip, Clock::time_point now);
  void trackEncoder(int i, const snake_can::rmd::Status2& s2, Clock::time_point now);
  void updateOdometry();
  snake_common::Fault motorFault(int i) const;
  void monitor();
  void checkStartup(Clock::time_point now);
  void finishRecover(const snake_common::Status& result);
  void stopNow(BaseState state, const snake_common::Fault& why);
  std::string motorLabel(int i) const;
  double seconds(Clock::time_point t) const;
  int motorId(int i) const { return i == kLeft ? options_.left.id : options_.right.id; }
  double wheelSign(int i) const { return (i == kLeft ? options_.left.mirrored : options_.right.mirrored) ? -1.0 : 1.0; }
  /// Waits (polling) until @p done() or @p timeout; false on timeout.
  bool waitForControlThread(const std::function<bool()>& done, double timeout) const;

  BaseDriverOptions options_;
  std::unique_ptr<snake_can::CanBus> bus_;
  DiffDriveKinematics kinematics_;
  Clock::time_point t0_;

  // Owned by the control thread.
  std::array<WheelMotorStatus, kWheels> motors_{};
  std::array<Clock::time_point, kWheels> encoder_time_{};
  std::array<bool, kWheels> encoder_seen_{};     ///< an encoder reading since the last anchor
  std::array<bool, kWheels> encoder_updated_{};  ///< a new encoder reading this cycle
  std::array<double, kWheels> odom_angle_{};     ///< motor angles the odometry has integrated up to
  std::array<double, kWheels> start_angle_{};    ///< motor angles at the first anchor (wheel angle zero)
  bool odometry_valid_ = false;
  WheelOdometry odometry_;
  BaseState state_ = BaseState::kStarting;
  snake_common::Fault fault_;
  bool clear_errors_ = false;      ///< send 0x9B with the next check
  bool stop_pending_ = false;      ///< send 0x81 in place of the next requests
  bool recovering_ = false;        ///< the current check answers a recover()
  bool stop_answered_ = false;     ///< a stopMotion() is done: answered with this cycle's snapshot
  bool recover_answered_ = false;  ///< a recover() is done (recover_answer_): answered with this cycle's snapshot
  snake_common::Status recover_answer_;
  Clock::time_point recover_deadline_{};
  Twist2D commanded_;
  int status1_next_ = 0;
  uint64_t cycle_count_ = 0;
  LastSecondFigures figures_;
  uint64_t frames_rejected_ = 0;
  uint64_t replies_missed_ = 0;
  uint64_t replies_missed_driver_late_ = 0;
  snake_common::DurationHistogram round_trip_;
  snake_common::DurationHistogram exchange_end_;

  // Shared with other threads (mutex_).
  mutable Mutex mutex_;
  Snapshot snapshot_;
  Twist2D target_;
  Clock::time_point last_command_{};
  bool have_command_ = false;
  uint64_t commands_rejected_ = 0;
  uint64_t commands_clamped_ = 0;
  bool stop_request_ = false;
  uint64_t stops_done_ = 0;
  bool recover_request_ = false;
  uint64_t recovers_done_ = 0;  ///< finished recoveries (success or refusal)
  snake_common::Status recover_result_;
  std::function<void(const Snapshot&)> callback_;

  std::unique_ptr<snake_common::FixedRateLoop> loop_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace snake_base_driver
