/**
 * @file encoder_tracker.h
 * @brief Multi-turn motor angles from the RMD-L's 14-bit single-turn encoder, anchored by the 0x92 multi-turn reads.
 *
 * The motors move far less than half a turn between two status-2 replies (one cycle), so the shortest wrap-around
 * step between two encoder readings is the shaft's motion. A 0x92 read sets the angle outright (the firmware's own
 * multi-turn count); the encoder reading after it re-baselines the tracking against that angle.
 */
#pragma once

#include <snake_can/rmd_exchange.h>

#include <cstdint>

namespace snake_arm_driver {

/** @brief Tracking of one motor (one per motor; not thread-safe). */
class MultiTurnTracker {
 public:
  /**
   * @brief A status-2 encoder reading: once an anchor is known, advances @p m.angle by the shortest step from the
   *        previous reading; always stores the reading in @p m.encoder.
   */
  void onEncoder(uint16_t encoder, snake_can::rmd::MotorReadings& m);
  /** @brief A 0x92 multi-turn angle (rad): @p m.angle = @p angle, angle_known; the next reading re-baselines. */
  void onMultiTurnAngle(double angle, snake_can::rmd::MotorReadings& m);

 private:
  bool baseline_ = false;  ///< m.encoder belongs to the current anchor
};

}  // namespace snake_arm_driver
