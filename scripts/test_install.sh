#!/usr/bin/env bash
# The install-space test: `catkin_make install` (scripts/build.sh install, staged with DESTDIR), the tree moved to a
# temporary prefix (an install space must not depend on where it was built or installed), then, in a clean
# environment that sources only that prefix's setup.bash, test/check_install.py: no source-tree path anywhere in
# it, every launch file passes roslaunch-check, robot.launch names only hardware nodes, and sim.launch comes up
# headless from it (nodes alive, joint_states, the arm driver OK).
# Writes build/test_results/snake_install/install_space.xml (counted by catkin_test_results; scripts/test.sh runs
# this after the other tests). Exits non-zero on any failure.
# Environment: KEEP=1 keeps the temporary directory (printed) for a look after a failure.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export PATH="/usr/bin:/bin:$PATH"
results="$root/build/test_results/snake_install"
junit="$results/install_space.xml"
start=$(date +%s)
tmp="$(mktemp -d /tmp/snake_install.XXXXXX)"
cleanup() { if [ "${KEEP:-0}" = "1" ]; then echo "test_install: kept $tmp"; else rm -rf "$tmp"; fi; }
trap cleanup EXIT

# A failure before the checks ran still gives a result file, so that the summary counts it.
fail_early() {
  mkdir -p "$results"
  cat >"$junit" <<EOF
<?xml version="1.0" encoding="utf-8"?>
<testsuite name="snake_install" tests="1" failures="1" errors="0" skipped="0" time="0">
  <testcase classname="snake_install.InstallSpace" name="install"><failure message="$1">$1; see the output of scripts/test_install.sh</failure></testcase>
</testsuite>
EOF
  echo "test_install: $1"
  exit 1
}

echo "test_install: installing (scripts/build.sh install, DESTDIR staging)"
if ! DESTDIR="$tmp/stage" scripts/build.sh install >"$tmp/install.log" 2>&1; then
  tail -n 40 "$tmp/install.log"
  fail_early "catkin_make install failed"
fi
# The configured prefix is the workspace's install/ (catkin_make's default); move the staged tree elsewhere.
staged="$(find "$tmp/stage" -path '*/install/setup.bash' -print -quit)"
[ -n "$staged" ] || fail_early "catkin_make install staged no install/setup.bash under $tmp/stage"
staged="$(dirname "$staged")"
mv "$staged" "$tmp/install"
rm -rf "$tmp/stage"
mkdir -p "$tmp/home" "$tmp/work"

# Clean environment: no devel space, nothing of this shell; only the install space's setup.bash.
env -i HOME="$tmp/home" PATH=/usr/bin:/bin LANG=C.UTF-8 ROS_HOME="$tmp/home/.ros" ROS_IP=127.0.0.1 \
  bash -c 'set -e; source "$1/setup.bash"; shift; exec /usr/bin/python3 "$@"' _ "$tmp/install" \
  "$root/test/check_install.py" --prefix "$tmp/install" --source-root "$root" --work "$tmp/work" --junit "$junit"
rc=$?
[ -f "$junit" ] || fail_early "test/check_install.py exited with $rc and wrote no result"
echo "test_install: finished in $(( $(date +%s) - start )) s with exit status $rc"
exit $rc
