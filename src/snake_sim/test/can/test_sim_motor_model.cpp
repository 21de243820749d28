// Motor physics and firmware state on simulated time.
#include <snake_can/rmd.h>
#include <snake_common/options.h>
#include <snake_sim/can/motor_model.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace snake_sim::can;
namespace rmd = snake_can::rmd;

namespace {

constexpr double kDeg = M_PI / 180.0;

MotorParams params() {
  MotorParams p;
  p.acceleration = 2000.0 * kDeg;
  p.max_speed = 720.0 * kDeg;
  return p;
}

/** Advances in 1 ms steps until the motor sits on its target; returns the time it took. */
double timeToTarget(MotorModel& m, double limit_s) {
  double t = 0.0;
  while (t < limit_s) {
    m.advance(0.001, false);
    t += 0.001;
    if (std::fabs(m.angle() - (m.target())) < 1e-9 && m.speed() == 0.0) return t;
  }
  return -1.0;
}

}  // namespace

// Trapezoid: 90 deg at a 50 dps limit with 2000 dps^2: ramps take v/a = 0.025 s each and cover
// v^2/a = 1.25 deg together, so T = D/v + v/a = 1.8 + 0.025 = 1.825 s.
TEST(MotorModel, PositionMoveWithSpeedLimitTakesTheTrapezoidTime) {
  MotorModel m(params());
  ASSERT_TRUE(m.commandPosition(90.0 * kDeg, 50.0 * kDeg));
  m.advance(0.5, false);
  EXPECT_NEAR(m.speed(), 50.0 * kDeg, 1e-9);  // cruising at the limit
  const double t = 0.5 + timeToTarget(m, 5.0);
  EXPECT_NEAR(t, 1.825, 0.003);
  EXPECT_NEAR(m.angle(), 90.0 * kDeg, 1e-9);
  // Short move, triangular profile: D = 1 deg < v^2/a, T = 2 sqrt(D/a) = 2 sqrt(1/2000) = 0.0447 s.
  ASSERT_TRUE(m.commandIncrement(1.0 * kDeg, 50.0 * kDeg));
  EXPECT_NEAR(timeToTarget(m, 1.0), 0.0447, 0.003);
  EXPECT_NEAR(m.angle(), 91.0 * kDeg, 1e-9);
}

TEST(MotorModel, FirmwareSpeedCapBoundsTheCommandedLimit) {
  MotorModel m(params());
  m.commandPosition(720.0 * kDeg, 5000.0 * kDeg);
  m.advance(0.6, false);
  EXPECT_NEAR(m.speed(), 720.0 * kDeg, 1e-9);
}

TEST(MotorModel, BrakeHoldsTheShaftAndTheMotorDrawsCurrent) {
  MotorModel m(params());
  m.commandPosition(10.0 * kDeg, 50.0 * kDeg);
  m.advance(1.0, true);
  EXPECT_DOUBLE_EQ(m.angle(), 0.0);
  EXPECT_DOUBLE_EQ(m.speed(), 0.0);
  EXPECT_NEAR(m.current(), std::min(params().max_current, params().stall_gain * 10.0 * kDeg), 1e-9);
  EXPECT_GT(m.current(), 5.0 * params().load_current);
  m.advance(1.0, false);  // released: now it moves and reaches the target
  EXPECT_NEAR(m.angle(), 10.0 * kDeg, 1e-9);
  EXPECT_NEAR(m.current(), params().load_current, 1e-9);  // holding against the cable load
  m.commandSpeed(30.0 * kDeg);
  m.advance(0.1, true);
  EXPECT_DOUBLE_EQ(m.current(), params().max_current);  // the speed loop saturates against the brake
}

// First-order thermal model: at a constant 20 A, P = 0.6 * 400 = 240 W, T_inf = 25 + 2 * 240 = 505 degC,
// T(t) = 505 - 480 exp(-t / 300): T reaches 80 degC at t = -300 ln(1 - 55/480) = 36.5 s.
TEST(MotorModel, TemperatureRisesWithCurrentAndTripsTheProtection) {
  MotorModel m(params());
  m.commandSpeed(30.0 * kDeg);  // against the brake: 20 A
  double t = 0.0;
  while (m.errorState() == 0 && t < 100.0) {
    m.advance(0.1, true);
    t += 0.1;
  }
  EXPECT_NEAR(t, -300.0 * std::log(1.0 - 55.0 / 480.0), 0.2);
  EXPECT_EQ(m.errorState(), rmd::kErrorOverTemperature);
  EXPECT_EQ(m.mode(), MotorMode::kOff);
  EXPECT_FALSE(m.commandPosition(0.0, 1.0));           // refused while latched
  EXPECT_EQ(m.clearErrors(), rmd::kErrorOverTemperature);  // still hot: cannot clear
  m.advance(600.0, true);                              // output off: it cools towards ambient
  EXPECT_LT(m.temperature(), 35.0);
  EXPECT_EQ(m.clearErrors(), 0);
  EXPECT_TRUE(m.commandPosition(0.0, 1.0));
}

TEST(MotorModel, InjectedOverTemperature) {
  MotorModel m(params());
  m.commandPosition(5.0 * kDeg, 50.0 * kDeg);
  m.setOverTemperatureFault(true);
  EXPECT_GE(m.temperature(), params().over_temperature);
  EXPECT_TRUE(m.errorState() & rmd::kErrorOverTemperature);
  m.advance(0.5, false);
  EXPECT_DOUBLE_EQ(m.angle(), 0.0);  // protection: output off, the move was dropped
  m.setOverTemperatureFault(false);
  EXPECT_EQ(m.clearErrors(), 0);
}

TEST(MotorModel, EncoderIs14BitSingleTurnAndMultiTurnAngleIsNot) {
  MotorParams p = params();
  p.initial_angle = 370.0 * kDeg;
  MotorModel m(p);
  EXPECT_NEAR(m.angle(), 370.0 * kDeg, 1e-12);
  EXPECT_EQ(m.encoder(), static_cast<uint16_t>(std::floor(10.0 / 360.0 * 16384)));  // 455
  p.initial_angle = -90.0 * kDeg;
  MotorModel n(p);
  EXPECT_EQ(n.encoder(), 3 * 4096);
}

TEST(MotorModel, EncoderFaultFreezesTheReadingAndStopsTheMotor) {
  MotorModel m(params());
  m.commandSpeed(100.0 * kDeg);
  m.advance(0.2, false);
  const double seen = m.angle();
  const uint16_t enc = m.encoder();
  m.setEncoderFault(true);
  EXPECT_TRUE(m.errorState() & rmd::kErrorEncoder);
  m.advance(0.5, false);
  EXPECT_DOUBLE_EQ(m.angle(), seen);
  EXPECT_EQ(m.encoder(), enc);
  EXPECT_GT(m.trueAngle(), seen);  // it coasted on: the reading no longer follows the shaft
  EXPECT_EQ(m.mode(), MotorMode::kOff);
  EXPECT_EQ(m.clearErrors(), rmd::kErrorEncoder);
  m.setEncoderFault(false);
  EXPECT_EQ(m.clearErrors(), 0);
}

TEST(MotorModel, LowVoltageProtection) {
  MotorModel m(params());
  m.setSupplyVoltage(15.0);
  m.advance(0.001, false);
  EXPECT_TRUE(m.errorState() & rmd::kErrorLowVoltage);
  m.setSupplyVoltage(24.0);
  EXPECT_EQ(m.clearErrors(), 0);
}

TEST(MotorModel, StopRunAndOff) {
  MotorModel m(params());
  m.commandPosition(90.0 * kDeg, 50.0 * kDeg);
  m.advance(0.5, false);
  m.stop();  // decelerates and holds, keeping the command
  m.advance(0.5, false);
  const double held = m.angle();
  EXPECT_DOUBLE_EQ(m.speed(), 0.0);
  EXPECT_LT(held, 30.0 * kDeg);
  m.run();  // resumes the move
  EXPECT_EQ(m.mode(), MotorMode::kPosition);
  m.advance(3.0, false);
  EXPECT_NEAR(m.angle(), 90.0 * kDeg, 1e-9);
  m.commandSpeed(100.0 * kDeg);
  m.advance(0.5, false);
  m.off();  // output off: no current, coasts to rest
  EXPECT_EQ(m.mode(), MotorMode::kOff);
  m.advance(0.5, false);
  EXPECT_DOUBLE_EQ(m.current(), 0.0);
  EXPECT_DOUBLE_EQ(m.speed(), 0.0);
  m.run();  // after off there is nothing to resume: it holds where it is
  const double here = m.angle();
  m.advance(0.5, false);
  EXPECT_NEAR(m.angle(), here, 1e-9);
}

TEST(MotorModel, WriteZeroTakesEffectAfterPowerCycle) {
  MotorParams p = params();
  p.initial_angle = 100.0 * kDeg;
  MotorModel m(p);
  const uint16_t offset = m.writeZeroToRom();
  EXPECT_EQ(offset, static_cast<uint16_t>(std::floor(100.0 / 360.0 * 16384)));
  EXPECT_NEAR(m.angle(), 100.0 * kDeg, 1e-12);  // V1.61: only after a power cycle
  m.powerCycle();
  EXPECT_NEAR(m.angle(), 0.0, 1e-12);
  EXPECT_EQ(m.encoder(), 0);
  m.commandPosition(10.0 * kDeg, 100.0 * kDeg);
  m.advance(1.0, false);
  EXPECT_NEAR(m.angle(), 10.0 * kDeg, 1e-9);
  EXPECT_NEAR(m.trueAngle(), 110.0 * kDeg, 2.0 * M_PI / 16384);
}

TEST(BrakeBank, EngageAndReleaseTakeTheirTime) {
  BrakeBank b(BrakeParams{0.02, 0.03});
  EXPECT_EQ(b.holdingMask(0.0), (1u << 25) - 1);  // power-off brakes: all engaged at power-up
  b.command(3, false, 1.0);
  EXPECT_TRUE(b.holding(3, 1.029));
  EXPECT_TRUE(b.inTransition(1.01));
  EXPECT_FALSE(b.holding(3, 1.03));
  EXPECT_FALSE(b.inTransition(1.03));
  ASSERT_TRUE(b.nextChange(1.0));
  EXPECT_DOUBLE_EQ(*b.nextChange(1.0), 1.03);
  b.command(3, true, 2.0);
  EXPECT_FALSE(b.holding(3, 2.019));
  EXPECT_TRUE(b.holding(3, 2.02));
  b.command(5, false, 3.0);
  b.setSupplyFault(true, 3.1);
  EXPECT_TRUE(b.holding(5, 3.1));
  b.setSupplyFault(false, 4.0);
  EXPECT_TRUE(b.holding(5, 4.01));
  EXPECT_FALSE(b.holding(5, 4.03));
}

TEST(MotorParams, ValidationNamesTheYamlKey) {
  MotorParams p;
  p.max_current = 40.0;
  try {
    p.validate("sim_motors.motor");
    FAIL();
  } catch (const snake_common::OptionsError& e) {
    EXPECT_EQ(e.keyPath(), "sim_motors.motor.max_current_a") << e.what();
    EXPECT_EQ(e.kind(), snake_common::OptionsErrorKind::kOutOfRange);
  }
}
