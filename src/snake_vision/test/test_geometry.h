// Small geometry helpers of snake_vision's tests.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace snake_vision {
namespace test {

inline double deg(double rad) { return rad * 180.0 / M_PI; }

/** @brief Angle between two vectors (rad). */
inline double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

}  // namespace test
}  // namespace snake_vision
