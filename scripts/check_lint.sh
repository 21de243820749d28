#!/usr/bin/env bash
# Runs Debian's catkin_lint over every catkin package of the workspace (src/ and the system tests in test/):
# package.xml must declare what CMakeLists.txt uses.  Errors and warnings fail the check (--strict -W1); notices
# (style hints such as "use ${PROJECT_NAME}") are not shown.  Offline: without a rosdep database (Debian's
# python3-rosdep2 plus `rosdep update`) catkin_lint cannot classify system dependencies and skips those checks.
# Usage: scripts/check_lint.sh [catkin_lint options]   (e.g. -W2 to see the notices too)
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export PATH="/usr/bin:/bin:$PATH"

if ! command -v catkin_lint >/dev/null 2>&1; then
  echo "check_lint: catkin_lint not found (Debian package catkin-lint; scripts/setup.sh installs it)"
  exit 2
fi
# external_interface_path is not checked: catkin exports no CMake targets (other packages and the install space get
# include paths from catkin_package()), so a PUBLIC include path only reaches targets of the same package, and the
# core libraries give external paths PUBLIC where their own headers include those libraries (Eigen, yaml-cpp, FFTW).
catkin_lint --offline --strict -W1 --color never --ignore external_interface_path "$@" src test
rc=$?
if [ "$rc" -eq 0 ]; then echo "check_lint: clean"; else echo "check_lint: catkin_lint found problems (exit $rc)"; fi
exit "$rc"
