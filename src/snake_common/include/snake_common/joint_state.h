/**
 * @file joint_state.h
 * @brief sensor_msgs/JointState <-> joint vectors, by joint name. The names come from the caller's model (the arm
 *        model's feed and D-H joints, the base's wheel joints), never from a list written here.
 *        Needs sensor_msgs' message headers only (no roscpp); link snake_common_ros.
 */
#pragma once

#include <sensor_msgs/JointState.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace snake_common {

/** @brief A JointState that cannot give the joints asked for; what() names the joint or field. */
class JointStateError : public std::invalid_argument {
 public:
  explicit JointStateError(const std::string& what) : std::invalid_argument(what) {}
};

/**
 * @brief Positions of @p names from @p msg, in the order of @p names; the message may list them in any order and
 *        carry other joints too.
 * @throws JointStateError when a joint is missing or listed twice, a position is not finite, or the position
 *         array is shorter than the name array
 */
std::vector<double> positionsByName(const sensor_msgs::JointState& msg, const std::vector<std::string>& names);

/** @brief As positionsByName(), writing into @p out (names.size() values). */
void positionsByName(const sensor_msgs::JointState& msg, const std::vector<std::string>& names, double* out);

/**
 * @brief A JointState of @p names with @p positions (and, where not empty, velocities and efforts of the same
 *        length). The header is left to the caller.
 * @throws JointStateError when a non-empty array's length differs from names'
 */
sensor_msgs::JointState makeJointState(const std::vector<std::string>& names, const std::vector<double>& positions,
                                       const std::vector<double>& velocities = {},
                                       const std::vector<double>& efforts = {});

}  // namespace snake_common
