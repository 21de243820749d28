#!/usr/bin/env bash
# Builds the catkin workspace from the repository root with Debian's ROS and /usr/bin/python3.
# Extra arguments go to catkin_make (e.g. `scripts/build.sh run_tests`).
# Environment: BUILD_TYPE (default Release), JOBS (default: number of cores),
#              PACKAGES (";"-separated whitelist; default empty = every package; not sticky between runs),
#              SNAKE_WERROR=1 or CI=true: warnings are errors on every target that calls snake_common_warnings()
#              (passed as -DSNAKE_WERROR=ON, else OFF, so it is not sticky between runs either).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export PATH="/usr/bin:/bin:$PATH"   # ROS tools need Debian's python3, not a pyenv one
launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$root"   # relative paths in the hash: clean clones elsewhere share the cache
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
# This workspace's own devel and install spaces are not parents of itself: with devel/setup.bash sourced, CMake
# would record them in the install space's setup files, and an install space would then pull in the source tree.
if [ -n "${CMAKE_PREFIX_PATH:-}" ]; then
  CMAKE_PREFIX_PATH="$(echo "$CMAKE_PREFIX_PATH" | tr ':' '\n' | grep -v -x -F -e "$root/devel" -e "$root/install" |
    paste -s -d ':' || true)"
  export CMAKE_PREFIX_PATH
fi
# Source paths in __FILE__ (ROS log locations, assertions) and debug info relative to the repository root: no
# installed binary carries the path of the tree it was built in (scripts/test_install.sh checks it).
prefix_map="-ffile-prefix-map=$root/="
jobs="${JOBS:-$(nproc)}"
werror=OFF
if [ "${CI:-}" = "true" ] || [ "${SNAKE_WERROR:-0}" = "1" ]; then werror=ON; fi
# catkin writes the environment its tests run in (build/catkin_generated/setup_cached.sh) when it configures, and
# puts only the folders that exist then on PYTHONPATH: on a clean clone the devel space's Python folder (the
# generated snake_msgs modules) comes later, and a Python rostest would not find snake_msgs. It exists from the start.
mkdir -p "$root/devel/lib/python3/dist-packages"
exec catkin_make --source . -j"$jobs" \
  -DPYTHON_EXECUTABLE=/usr/bin/python3 \
  -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" \
  -DCMAKE_C_FLAGS="$prefix_map" -DCMAKE_CXX_FLAGS="$prefix_map" \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
  -DCATKIN_WHITELIST_PACKAGES="${PACKAGES:-}" \
  -DSNAKE_WERROR="$werror" \
  "${launcher[@]}" "$@"
