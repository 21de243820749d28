/**
 * @file brake_sequencer.h
 * @brief The brakes of the 25 motors (SPEC section 7): what the driver commands, what the brake controller reports,
 *        the order of brakes and motors on enabling and halting, and the brake faults.
 *
 * Enabling: the motors run and hold their position for release_delay before the brakes release; the driver is
 * enabled once the controller reports every brake released. Halting: the brakes engage at once and the motors are
 * switched off engage_lead later, and only once every brake reports holding. Until the controller reports the
 * commanded mask, every cycle repeats the command (SET is idempotent); otherwise the cycle only reads.
 *
 * The sequencer writes nothing itself: it hands out the requests, the driver puts them on the bus. Not thread-safe
 * (the control thread owns it).
 */
#pragma once

#include <snake_can/brake.h>
#include <snake_common/status.h>

#include <chrono>
#include <cstdint>

namespace snake_arm_driver {

class BrakeSequencer {
 public:
  using Clock = std::chrono::steady_clock;

  /** @brief A brake that holds against its command for longer than this is a fault (longer than any engage or
   *         release takes). */
  static constexpr double kSettleTime = 0.5;  ///< s

  /**
   * @param release_delay s the motors hold before the brakes release
   * @param engage_lead s the brakes hold before the motors are switched off
   * @param max_missed_cycles cycles without a controller status that make a fault
   */
  BrakeSequencer(double release_delay, double engage_lead, int max_missed_cycles);

  /** @brief A SET of @p engage_mask to write at once (brakes are the safety function: not with the next cycle). */
  snake_can::brake::Request command(uint32_t engage_mask, Clock::time_point now);
  /** @brief The request of this cycle: the commanded SET again until the controller confirms it, else a READ. */
  snake_can::brake::Request cycleRequest();
  /** @brief A status frame of the controller (any valid one is its current state). */
  void onStatus(const snake_can::brake::Status& status);
  /** @brief End of a cycle: whether the controller answered this cycle's request. */
  void endCycle(bool answered);

  /** @brief Halting: the motors may be switched off engage_lead after @p now, once every brake holds. */
  void scheduleMotorsOff(Clock::time_point now);
  /** @brief True once (then the schedule is cleared) when the motors may be switched off. */
  bool motorsOffDue(Clock::time_point now);

  /** @brief What enablingStep() asks for. */
  enum class Enabling {
    kHolding,   ///< the motors hold; the brakes release later
    kRelease,   ///< release every brake now (write command(0, now))
    kReleased,  ///< every brake reports released: enabled
    kFailed,    ///< the controller did not release in time (see enablingFault())
  };
  /** @brief Enabling starts at @p now (a pending motors-off is cancelled). */
  void beginEnabling(Clock::time_point now);
  /** @brief The next step of enabling at @p now. */
  Enabling enablingStep(Clock::time_point now) const;
  /** @brief Why enabling failed (the holding mask). */
  snake_common::Fault enablingFault() const;

  /**
   * @brief A brake fault at @p now, in this order: the controller stopped answering (kNoReply), reports a supply
   *        fault (kDevice), or a brake holds against its command for longer than kSettleTime (kDevice); kNone if
   *        none.
   */
  snake_common::Fault check(Clock::time_point now) const;

  uint32_t holding() const { return holding_; }
  /** @brief Consecutive cycles without the controller's answer. */
  int missedCycles() const { return missed_cycles_; }
  uint32_t commanded() const { return command_; }
  /** @brief Commanded released and reported released. */
  bool released() const { return command_ == 0 && holding_ == 0; }

 private:
  double release_delay_;
  double engage_lead_;
  int max_missed_cycles_;
  uint32_t holding_ = snake_can::brake::kAllBrakes;  ///< as the controller last reported
  uint32_t command_ = snake_can::brake::kAllBrakes;
  Clock::time_point command_since_{};  ///< when command_ last changed
  bool supply_fault_ = false;
  int missed_cycles_ = 0;
  uint8_t sequence_ = 0;
  bool motors_off_pending_ = false;
  Clock::time_point motors_off_at_{};
  Clock::time_point enabling_since_{};
};

}  // namespace snake_arm_driver
