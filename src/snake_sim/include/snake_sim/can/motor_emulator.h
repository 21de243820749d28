/**
 * @file motor_emulator.h
 * @brief Emulated RMD-L V1.61 motors and the brake controller as one endpoint of a CAN bus.
 *
 * One MotorEmulator joins a bus (any snake_can URI, normally the simulator's `sim://`) and answers, for every
 * emulated id, the requests snake_can::rmd decodes, after a jittered firmware latency
 * (EmulatorOptions::reply_latency_min..max), and the brake controller's commands (snake_can::brake).
 * Malformed frames for an emulated id are ignored as the firmware would (counted in Stats::rejected).
 * An engaged brake locks its motor's shaft (MotorModel::advance). Motors are advanced lazily to the wall
 * clock whenever a frame arrives or a snapshot is taken, so an idle emulator sleeps in poll().
 *
 * On the simulator's own bus (`sim://`, snake_can::SimCanBus) the emulator asks for batched delivery: requests come
 * several per record, each with the time it ended on the bus, and the replies to a record go back in one record,
 * each with the time its firmware latency makes it ready from (sim_protocol.h). The bus then starts each reply
 * exactly when the firmware would have had it ready, however late the emulator's thread ran (as long as the reply
 * reaches the server before the bus would have carried it), and the emulator wakes once per record instead of twice
 * per frame. On any other bus it sends each reply itself when it is due.
 *
 * Real time: every reply is timed (handed to the bus minus its due time; 0 when handed over early with its time)
 * and a reply later than kLateReplyThreshold counts as late (EmulatorStats::realtime, takeRealtimeWindow()).
 *
 * The fault API is thread-safe and meant for tests and for the simulator's ROS fault service.
 */
#pragma once

#include <snake_can/can_bus.h>
#include <snake_sim/can/emulator_options.h>
#include <snake_sim/can/loop_runner.h>
#include <snake_sim/can/motor_model.h>
#include <snake_sim/can/realtime_window.h>

#include <memory>

namespace snake_sim {
namespace can {

/** @brief A consistent snapshot of one motor. */
struct MotorSnapshot {
  int id = 0;
  double angle = 0.0;        ///< rad, multi-turn as reported (frozen by an encoder fault)
  double true_angle = 0.0;   ///< rad, the real shaft angle (ground truth)
  double speed = 0.0;        ///< rad/s
  double current = 0.0;      ///< A
  double temperature = 0.0;  ///< degC as reported
  uint16_t encoder = 0;
  uint8_t error_state = 0;  ///< rmd::ErrorBits
  MotorMode mode = MotorMode::kIdle;
  bool brake_holding = true;
  bool silent = false;
};

/** @brief Counters since start. */
struct EmulatorStats {
  uint64_t requests = 0;      ///< frames for an emulated device accepted
  uint64_t replies = 0;       ///< replies sent
  uint64_t rejected = 0;      ///< malformed frames for an emulated device
  uint64_t lost = 0;          ///< requests or replies dropped by the frame-loss fault
  uint64_t unanswered = 0;    ///< requests to a silent motor or during bus-off
  uint64_t write_errors = 0;  ///< replies the bus refused
  uint64_t records = 0;       ///< bus writes of replies (one record carries many replies on a sim:// bus)
  bool batched = false;       ///< the bus delivers and takes frames in batch records (sim://)
  RealtimeWindow realtime;    ///< since start: lateness of every reply; wake_lateness: how late a wake-up came
                              ///< (after a request's end on the bus, or after a reply's due time)
};

/** @brief A reply handed to the bus later than this after its due time counts as late (s). */
constexpr double kLateReplyThreshold = 2e-3;

/** @brief The emulator. */
class MotorEmulator {
 public:
  /**
   * @brief Builds the motors and joins the bus.
   * @param options validated here (snake_common::OptionsError)
   * @param bus the bus to use; nullptr opens options.bus_uri (snake_can::CanError if that fails)
   */
  explicit MotorEmulator(EmulatorOptions options, std::unique_ptr<snake_can::CanBus> bus = nullptr);
  ~MotorEmulator();
  MotorEmulator(const MotorEmulator&) = delete;
  MotorEmulator& operator=(const MotorEmulator&) = delete;

  /** @brief Runs the event loop in the calling thread until stop(). */
  void run();
  /**
   * @brief Runs the event loop in a background thread.
   * @param realtime_priority SCHED_FIFO priority (1..99) of that thread only, as a real motor is never starved by
   *        the host's other work; 0 = the caller's scheduling. The fault API and motor() share a
   *        priority-inheritance mutex with the loop, so a normal-priority reader cannot stall it.
   * @return false where that priority is not permitted (the loop runs anyway with the caller's scheduling)
   * @throws std::invalid_argument for a priority outside 0..99
   */
  bool start(int realtime_priority = 0);
  /** @brief Ends the loop (thread-safe) and joins the background thread. */
  void stop();
  /** @brief Why a background loop ended early, e.g. the bus server went away ("" while it runs). */
  std::string failure() const { return runner_.failure(); }

  /** @brief State of motor @p id now; throws std::out_of_range for an id not emulated. */
  MotorSnapshot motor(int id) const;
  /** @brief Mask of holding brakes now (bit i-1 = motor i). */
  uint32_t brakesHolding() const;
  EmulatorStats stats() const;
  /** @brief The replies' lateness since the previous call (or since start); starts a new window. */
  RealtimeWindow takeRealtimeWindow();

  // ---- fault injection ----
  /** @brief Probability (0..1) that each received request and each reply is lost. */
  void setFrameLossRate(double p);
  /** @brief Motor @p id stops (true) or resumes (false) answering. */
  void setSilent(int id, bool silent);
  /** @brief Motor @p id reads over its temperature threshold (its protection trips) while on. */
  void setOverTemperature(int id, bool on);
  /** @brief Motor @p id's encoder fails (reading frozen, error bit 7, output off) while on. */
  void setEncoderError(int id, bool on);
  /** @brief Motor @p id's supply voltage (V), e.g. below its low-voltage threshold. */
  void setSupplyVoltage(int id, double volts);
  /** @brief External load on motor @p id: its holding current (A). */
  void setLoadCurrent(int id, double amps);
  /** @brief The brake controller loses its supply: all brakes drop in (true) until restored. */
  void setBrakeSupplyFault(bool on);
  /**
   * @brief Puts the whole bus bus-off for @p duration_s, then restarts it (needs a sim:// bus: the error
   *        frames are relayed by the bus server). Nobody can send meanwhile; the emulator stays silent.
   * @throws snake_can::CanError if the bus cannot carry the error frame
   */
  void injectBusOff(double duration_s);
  /** @brief Power-cycles motor @p id (applies a zero written by 0x19). */
  void powerCycle(int id);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LoopRunner runner_;
};

}  // namespace can
}  // namespace snake_sim
