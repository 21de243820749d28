// Shared fixtures of the snake_ut tests.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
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

/// Exit code and output (stdout and stderr together) of a command.
struct CommandResult {
  int code = -1;  ///< exit status; -1 when the command did not exit normally
  std::string output;
};

// Runs `command` through the shell, its output collected in the file `log` (removed afterwards).
inline CommandResult runCommand(const std::string& command, const std::string& log) {
  const int status = std::system((command + " > " + log + " 2>&1").c_str());
  CommandResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  r.output.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  std::remove(log.c_str());
  return r;
}

#ifdef SNAKE_UT_MFMC_H5PY
// A file in the build tree's test data folder (generated files of the cross-tool MFMC check).
inline std::string dataPath(const std::string& name) { return std::string(SNAKE_UT_TEST_DATA_DIR) + "/" + name; }

// Runs test/mfmc_h5py.py (h5py: an MFMC writer and checker independent of MfmcWriter / MfmcReader).
inline CommandResult runMfmcH5py(const std::string& args) {
  return runCommand(std::string(SNAKE_UT_PYTHON) + " " + SNAKE_UT_MFMC_H5PY + " " + args,
                    dataPath("mfmc_h5py_" + std::to_string(getpid()) + ".log"));
}
#endif

}  // namespace test
}  // namespace snake_ut
