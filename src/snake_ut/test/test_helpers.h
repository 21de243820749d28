// Shared fixtures of the snake_ut tests.
#pragma once

#include <string>

#include "snake_ut/models.h"

namespace snake_ut {
namespace test {

inline std::string configPath(const std::string& name) { return std::string(SNAKE_UT_CONFIG_DIR) + "/" + name; }

// 5L64 in contact with steel (the library defaults), attenuation as configured.
inline AcousticSetup contactSteel() {
  AcousticSetup s;
  s.couplant.type = CouplingType::kContact;
  return s;
}

// 5L64 on a 10 deg Rexolite wedge, first element 8 mm above steel (as config/tfm.yaml).
inline AcousticSetup wedgeSteel() {
  AcousticSetup s;
  s.couplant.type = CouplingType::kWedge;
  s.couplant.velocity = 2330.0;
  s.couplant.density = 1180.0;
  s.couplant.angle = 10.0 * M_PI / 180.0;
  s.couplant.height = 0.008;
  return s;
}

}  // namespace test
}  // namespace snake_ut
