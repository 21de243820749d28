#include "snake_common/joint_state.h"

#include <cmath>

namespace snake_common {

void positionsByName(const sensor_msgs::JointState& msg, const std::vector<std::string>& names, double* out) {
  if (msg.position.size() < msg.name.size())
    throw JointStateError("joint state lists " + std::to_string(msg.name.size()) + " names but only " +
                          std::to_string(msg.position.size()) + " positions");
  for (std::size_t j = 0; j < names.size(); ++j) {
    int found = -1;
    for (std::size_t i = 0; i < msg.name.size(); ++i) {
      if (msg.name[i] != names[j]) continue;
      if (found >= 0) throw JointStateError("joint '" + names[j] + "' is listed twice");
      found = static_cast<int>(i);
    }
    if (found < 0) throw JointStateError("joint '" + names[j] + "' is missing");
    const double v = msg.position[found];
    if (!std::isfinite(v)) throw JointStateError("joint '" + names[j] + "' has a position that is not finite");
    out[j] = v;
  }
}

std::vector<double> positionsByName(const sensor_msgs::JointState& msg, const std::vector<std::string>& names) {
  std::vector<double> q(names.size());
  positionsByName(msg, names, q.data());
  return q;
}

sensor_msgs::JointState makeJointState(const std::vector<std::string>& names, const std::vector<double>& positions,
                                       const std::vector<double>& velocities, const std::vector<double>& efforts) {
  auto check = [&](const std::vector<double>& v, const char* what) {
    if (!v.empty() && v.size() != names.size())
      throw JointStateError(std::string(what) + " has " + std::to_string(v.size()) + " values for " +
                            std::to_string(names.size()) + " joints");
  };
  check(positions, "position");
  check(velocities, "velocity");
  check(efforts, "effort");
  sensor_msgs::JointState js;
  js.name = names;
  js.position = positions;
  js.velocity = velocities;
  js.effort = efforts;
  return js;
}

}  // namespace snake_common
