#include "snake_arm_driver/brake_sequencer.h"

#include <sstream>

namespace snake_arm_driver {

namespace brake = snake_can::brake;
using snake_common::Fault;
using snake_common::FaultCode;

namespace {
double secondsBetween(BrakeSequencer::Clock::time_point a, BrakeSequencer::Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string hexMask(uint32_t mask) {
  std::ostringstream o;
  o << "0x" << std::hex << mask;
  return o.str();
}
}  // namespace

BrakeSequencer::BrakeSequencer(double release_delay, double engage_lead, int max_missed_cycles)
    : release_delay_(release_delay), engage_lead_(engage_lead), max_missed_cycles_(max_missed_cycles) {}

brake::Request BrakeSequencer::command(uint32_t engage_mask, Clock::time_point now) {
  if (engage_mask != command_) command_since_ = now;
  command_ = engage_mask;
  brake::Request r;
  r.command = brake::Command::kSet;
  r.engage_mask = engage_mask;
  r.sequence = ++sequence_;
  return r;
}

brake::Request BrakeSequencer::cycleRequest() {
  brake::Request r;
  r.command = holding_ == command_ ? brake::Command::kRead : brake::Command::kSet;
  r.engage_mask = r.command == brake::Command::kSet ? command_ : 0;
  r.sequence = ++sequence_;
  return r;
}

void BrakeSequencer::onStatus(const brake::Status& status) {
  holding_ = status.holding_mask;
  supply_fault_ = status.supplyFault();
}

void BrakeSequencer::endCycle(bool answered) { missed_cycles_ = answered ? 0 : missed_cycles_ + 1; }

void BrakeSequencer::scheduleMotorsOff(Clock::time_point now) {
  motors_off_pending_ = true;
  motors_off_at_ = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(engage_lead_));
}

bool BrakeSequencer::motorsOffDue(Clock::time_point now) {
  if (!motors_off_pending_ || now < motors_off_at_ || holding_ != brake::kAllBrakes) return false;
  motors_off_pending_ = false;
  return true;
}

void BrakeSequencer::beginEnabling(Clock::time_point now) {
  enabling_since_ = now;
  motors_off_pending_ = false;
}

BrakeSequencer::Enabling BrakeSequencer::enablingStep(Clock::time_point now) const {
  const double since = secondsBetween(enabling_since_, now);
  if (since >= release_delay_ && command_ != 0) return Enabling::kRelease;
  if (released()) return Enabling::kReleased;
  if (since > release_delay_ + 1.0) return Enabling::kFailed;
  return Enabling::kHolding;
}

Fault BrakeSequencer::enablingFault() const {
  return Fault{FaultCode::kDevice, "did not release the brakes (holding mask " + hexMask(holding_) + ")",
               "the brake controller"};
}

Fault BrakeSequencer::check(Clock::time_point now) const {
  if (missed_cycles_ >= max_missed_cycles_)
    return Fault{FaultCode::kNoReply, "stopped answering (" + std::to_string(missed_cycles_) + " cycles)",
                 "the brake controller"};
  if (supply_fault_)
    return Fault{FaultCode::kDevice, "reports a supply fault (all brakes dropped in)", "the brake controller"};
  // A brake that holds although it was told to release (a dropped-in brake, a stuck one): the motors would drive
  // against it.
  const uint32_t stray = holding_ & ~command_;
  if (stray != 0 && secondsBetween(command_since_, now) > kSettleTime)
    return Fault{FaultCode::kDevice, "hold against their command (mask " + hexMask(stray) + ")", "brakes"};
  return Fault{};
}

}  // namespace snake_arm_driver
