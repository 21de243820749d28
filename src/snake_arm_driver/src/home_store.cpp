#include "snake_arm_driver/home_store.h"

#include <snake_common/options.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace snake_arm_driver {

using snake_common::FaultCode;
using snake_common::OptionsErrorKind;
using snake_common::Status;

namespace {
constexpr const char* kKey = "motor_zero_angles";
}  // namespace

Status HomeStore::load(MotorVector* zero) const {
  if (path_.empty()) return Status::error(FaultCode::kNotReady, "no home_file configured", "home");
  std::error_code ec;
  if (!std::filesystem::exists(path_, ec)) return Status::error(FaultCode::kNotReady, "not homed yet", path_);
  try {
    const snake_common::OptionsReader doc = snake_common::OptionsReader::fromFile(path_);
    const std::vector<double> angles = doc.getList<double>(kKey, kMotors);
    for (int i = 0; i < kMotors; ++i)
      if (!std::isfinite(angles[i]))
        doc.fail(std::string(kKey) + "[" + std::to_string(i) + "]", "must be a finite number");
    doc.finish();
    for (int i = 0; i < kMotors; ++i) (*zero)[i] = angles[i];
    return Status::ok();
  } catch (const snake_common::OptionsError& e) {
    return Status::error(e.kind() == OptionsErrorKind::kFile ? FaultCode::kIo : FaultCode::kInvalidArgument, e.what(),
                         "home file");
  }
}

Status HomeStore::save(const MotorVector& zero) const {
  if (path_.empty()) return Status::ok();
  std::ofstream out(path_);
  if (out) {
    out << "# Motor shaft angles (rad) of the snake arm's zero pose, written by snake_arm_driver ~home.\n";
    out << kKey << ": [";
    out.precision(12);
    for (int i = 0; i < kMotors; ++i) out << (i ? ", " : "") << zero[i];
    out << "]\n";
  }
  if (!out) return Status::error(FaultCode::kIo, "zero pose set, but the file cannot be written", path_);
  return Status::ok();
}

}  // namespace snake_arm_driver
