/**
 * @file motor_status.h
 * @brief What the driver knows of one motor, and the one rule that says what is wrong with it.
 */
#pragma once

#include <snake_arm_driver/options.h>
#include <snake_can/rmd_exchange.h>
#include <snake_common/status.h>

#include <string>

namespace snake_arm_driver {

/** @brief What the driver knows of one motor: its readings (name cable_<segment>_<cable>, 1-based, or feed). */
struct MotorStatus : snake_can::rmd::MotorReadings {
  bool brake_holding = true;
  snake_common::Fault fault;  ///< what is wrong with it after the last cycle (motorFault()); kNone when healthy
};

/** @brief Name of motor index @p index: "cable_<segment>_<cable>" (1-based) for 0..23, "feed" for 24. */
std::string motorName(int index);

/** @brief "motor <id> (<name>)", the subject of a motor's faults. */
std::string motorSubject(const MotorStatus& m);

/**
 * @brief What is wrong with a motor now, in the order the safety monitor checks it: kNoReply after
 *        max_missed_cycles cycles without a reply, kDevice for an error flag or a temperature at or above
 *        max_temperature; code kNone for a healthy motor.
 * @param m the motor  @param options the limits
 */
snake_common::Fault motorFault(const MotorStatus& m, const DriverOptions& options);

/** @brief As motorFault() without the missed-cycles rule (for a check that counts answers itself). */
snake_common::Fault deviceFault(const MotorStatus& m, const DriverOptions& options);

}  // namespace snake_arm_driver
