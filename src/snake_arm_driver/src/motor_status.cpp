#include "snake_arm_driver/motor_status.h"

#include <snake_can/rmd.h>

#include <sstream>

namespace snake_arm_driver {

using snake_common::Fault;
using snake_common::FaultCode;

std::string motorName(int index) {
  if (index == kCableMotors) return "feed";
  return "cable_" + std::to_string(index / 3 + 1) + "_" + std::to_string(index % 3 + 1);
}

std::string motorSubject(const MotorStatus& m) { return "motor " + std::to_string(m.id) + " (" + m.name + ")"; }

Fault deviceFault(const MotorStatus& m, const DriverOptions& options) {
  if (m.error_flags != 0)
    return Fault{FaultCode::kDevice, "reports error flags " + snake_can::rmd::describeErrorFlags(m.error_flags),
                 motorSubject(m), m.id};
  if (m.temperature >= options.max_temperature) {
    std::ostringstream o;
    o << "over-temperature: " << m.temperature << " degC >= " << options.max_temperature;
    return Fault{FaultCode::kDevice, o.str(), motorSubject(m), m.id};
  }
  return Fault{};
}

Fault motorFault(const MotorStatus& m, const DriverOptions& options) {
  if (m.missed_cycles >= options.max_missed_cycles)
    return Fault{FaultCode::kNoReply, "stopped answering (" + std::to_string(m.missed_cycles) + " cycles)",
                 motorSubject(m), m.id};
  return deviceFault(m, options);
}

}  // namespace snake_arm_driver
