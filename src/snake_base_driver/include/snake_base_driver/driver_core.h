/**
 * @file driver_core.h
 * @brief The base driver without ROS: the CAN cycle with the two RMD-L wheel drives (speed control 0xA2),
 *        acceleration limiting, the command watchdog, wheel odometry and the safety monitor.
 *
 * One control thread owns the bus. Every cycle (cycle_rate) it sends one request to each motor — 0xA2 (speed) while
 * running, 0x9C (status 2) otherwise, or a one-shot 0x81 stop — plus 0x9A (status 1: temperature, voltage, error
 * flags) to one motor in turn; what is unanswered at retry_fraction of the period is resent once, and the cycle
 * stops waiting at reply_timeout_fraction. The multi-turn motor angle is tracked from the 14-bit encoder of every
 * status-2 reply, unwrapped to the turn count nearest to what the reported speed predicts (so a few missed
 * replies at full speed, 0.2 turn per cycle, do not lose turns), and anchored by 0x92 at start-up and recovery.
 * Odometry integrates the measured wheel rotation (WheelOdometry); the twist is that of the reported speeds.
 *
 * States: kStarting (every motor must answer 0x92, status 1 and status 2 without error flags and below
 * max_temperature) -> kRunning; stopMotion() -> kStopped; a fault -> kFault. recover() leaves kStopped and kFault.
 * Velocity commands are accepted in every state but move the wheels only in kRunning.
 *
 * Watchdog: without a valid command for cmd_timeout the target becomes zero and the base ramps to rest at the
 * acceleration limits.
 *
 * Safety: a motor missing max_missed_cycles cycles, an error flag, a temperature >= max_temperature, or a bus
 * error sends 0x81 (stop) to both motors at once, zeroes the ramp, and latches kFault with a message naming the
 * motor and the cause, until recover().
 *
 * Thread safety: every public method may be called from any thread.
 */
#pragma once

#include <snake_base_driver/diff_drive.h>
#include <snake_base_driver/options.h>
#include <snake_can/can_bus.h>
#include <snake_can/rmd.h>
#include <snake_can/rmd_exchange.h>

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

namespace snake_base_driver {

/** @brief Driver state. */
enum class BaseState { kStarting, kRunning, kStopped, kFault };
/** @brief Name of a state ("running", ...). */
const char* toString(BaseState s);

/** @brief Index of a wheel motor in the arrays below. */
enum Wheel { kLeft = 0, kRight = 1 };
constexpr int kWheels = 2;

/** @brief What the driver knows of one wheel drive: its readings (name "left" / "right"). */
struct WheelMotorStatus : snake_can::rmd::MotorReadings {
  bool status1_seen = false;     ///< a status-1 reply arrived since the last (re)check
  double commanded_speed = 0.0;  ///< rad/s, motor shaft, the last 0xA2
};

/** @brief Outcome of a velocity command. */
enum class CommandResult { kAccepted, kClamped, kRejected };

/** @brief A consistent picture of the driver after one cycle. */
struct Snapshot {
  BaseState state = BaseState::kStarting;
  std::string fault;          ///< why kFault / kStopped, or what kStarting waits for; empty otherwise
  double stamp = 0.0;         ///< s, steady clock, end of the cycle
  uint64_t cycle = 0;
  Pose2D pose;                ///< odometry
  Eigen::Matrix3d pose_covariance = Eigen::Matrix3d::Zero();  ///< (x, y, yaw)
  double distance = 0.0;      ///< m, odometry path length
  Twist2D measured;           ///< twist of the reported wheel speeds
  Twist2D commanded;          ///< after limits and ramp, what the wheels were told
  Twist2D target;             ///< the latest valid command after limits (zero once the watchdog fired)
  std::array<double, kWheels> wheel_angle{};  ///< rad, since start-up, positive rolling forwards
  std::array<double, kWheels> wheel_speed{};  ///< rad/s, reported
  std::array<WheelMotorStatus, kWheels> motors{};
  bool watchdog_fired = false;   ///< no valid command for cmd_timeout
  double command_age = -1.0;     ///< s since the last valid command (< 0: none yet)
  uint64_t commands_rejected = 0;
  uint64_t commands_clamped = 0;
  double cycle_rate = 0.0;       ///< Hz, measured over the last second
  double bus_load = 0.0;         ///< 0..1 over the last second
  double round_trip_p99 = 0.0;   ///< s, over the last second
  uint64_t frames_rejected = 0;  ///< malformed or unexpected frames since start
  uint64_t replies_missed = 0;   ///< requests whose reply never came, since start
  bool realtime = false;         ///< the control thread runs under SCHED_FIFO
  bool odometry_valid = false;   ///< both angles anchored: pose and wheel angles mean something
};

/** @brief Cycle rate, bits on the wire and the 99th-percentile round trip over the last second. */
class LastSecondFigures {
 public:
  /** @brief One cycle that ended at @p t (s) and put @p bits on the wire. */
  void addCycle(double t, uint64_t bits);
  /** @brief One request -> reply round trip (s) completed at @p t (s). */
  void addRoundTrip(double t, double rtt) { round_trips_.emplace_back(t, rtt); }
  double cycleRate() const { return static_cast<double>(cycles_.size()); }  ///< Hz
  double bitRate() const { return static_cast<double>(bits_); }              ///< bit/s
  double roundTripP99() const;                                               ///< s (0 without replies)

 private:
  std::deque<std::pair<double, uint64_t>> cycles_;
  std::deque<std::pair<double, double>> round_trips_;
  uint64_t bits_ = 0;
};

/** @brief The driver. */
class BaseDriverCore {
 public:
  /**
   * @param options validated here (OptionsError)
   * @param bus an open bus; the core owns it
   */
  BaseDriverCore(const BaseDriverOptions& options, std::unique_ptr<snake_can::CanBus> bus);
  ~BaseDriverCore();

  /** @brief Starts the control thread (start-up check, then running). */
  void start();
  /** @brief Stops both motors (0x81) and the control thread. */
  void stop();

  /**
   * @brief A velocity command (cmd_vel): clamped to the limits, applied through the acceleration ramp.
   * @param[out] message why it was rejected or clamped (names the component and the value)
   * @return kRejected (non-finite: ignored, the watchdog keeps counting), kClamped or kAccepted
   */
  CommandResult setVelocity(double v, double omega, std::string* message);

  /** @brief Stops both motors and latches kStopped until recover(). */
  bool stopMotion(std::string* message);
  /**
   * @brief Clears the motors' error flags and the latched fault, re-checks both motors (waits up to 1 s).
   * @param[out] message what it did, or why it refused (names the motor)
   */
  bool recover(std::string* message);

  /** @brief The latest snapshot. */
  Snapshot snapshot() const;
  /** @brief Called from the control thread after every cycle (keep it short). */
  void setCycleCallback(std::function<void(const Snapshot&)> cb);

  const BaseDriverOptions& options() const { return options_; }

 private:
  using Clock = std::chrono::steady_clock;

  void run();
  void cycle();
  /// Runs @p ex; false, with both wheels stopped and a fault, on a bus failure.
  bool exchange(snake_can::rmd::Exchange& ex, Clock::time_point retry_at, Clock::time_point deadline);
  void handleReply(int i, const snake_can::rmd::Reply& reply, double round_trip, Clock::time_point now);
  void trackEncoder(int i, const snake_can::rmd::Status2& s2, Clock::time_point now);
  void updateOdometry();
  void monitor();
  void checkStartup(Clock::time_point now);
  void stopNow(BaseState state, const std::string& why);
  std::string motorLabel(int i) const;
  double seconds(Clock::time_point t) const;
  int motorId(int i) const { return i == kLeft ? options_.left.id : options_.right.id; }
  double wheelSign(int i) const { return (i == kLeft ? options_.left.mirrored : options_.right.mirrored) ? -1.0 : 1.0; }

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
  std::string fault_;
  bool clear_errors_ = false;    ///< send 0x9B with the next check
  bool stop_pending_ = false;    ///< send 0x81 in place of the next requests
  Twist2D commanded_;
  int status1_next_ = 0;
  uint64_t cycle_count_ = 0;
  LastSecondFigures figures_;
  uint64_t frames_rejected_ = 0;
  uint64_t replies_missed_ = 0;
  bool realtime_ = false;

  // Shared with other threads (mutex_).
  mutable std::mutex mutex_;
  std::condition_variable state_cv_;
  Snapshot snapshot_;
  Twist2D target_;
  Clock::time_point last_command_{};
  bool have_command_ = false;
  uint64_t commands_rejected_ = 0;
  uint64_t commands_clamped_ = 0;
  bool stop_request_ = false;
  bool recover_request_ = false;
  bool recovering_ = false;            ///< control thread: the current check answers a recover()
  Clock::time_point recover_deadline_{};
  uint64_t recover_done_ = 0;          ///< finished recoveries (success or refusal)
  bool recover_ok_ = false;
  std::string recover_message_;
  std::function<void(const Snapshot&)> callback_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace snake_base_driver
