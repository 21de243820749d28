#include "snake_arm_driver/encoder_tracker.h"

#include <snake_can/rmd.h>

namespace snake_arm_driver {

namespace {
constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
constexpr int kEncoderCounts = snake_can::rmd::kEncoderMax + 1;
}  // namespace

void MultiTurnTracker::onEncoder(uint16_t encoder, snake_can::rmd::MotorReadings& m) {
  if (m.angle_known && baseline_) {
    int delta = static_cast<int>(encoder) - static_cast<int>(m.encoder);
    if (delta >= kEncoderCounts / 2) delta -= kEncoderCounts;
    if (delta < -kEncoderCounts / 2) delta += kEncoderCounts;
    m.angle += delta * kTwoPi / kEncoderCounts;
  }
  m.encoder = encoder;
  baseline_ = true;
}

void MultiTurnTracker::onMultiTurnAngle(double angle, snake_can::rmd::MotorReadings& m) {
  m.angle = angle;
  m.angle_known = true;
  baseline_ = false;
}

}  // namespace snake_arm_driver
