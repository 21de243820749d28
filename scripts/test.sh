#!/usr/bin/env bash
# Installs what is missing, builds, runs every test (gtest + rostest) and prints the closing line
# "N passed, N failed, N skipped" from catkin_test_results.  Exits non-zero on any failure or when no test ran.
# After the package tests: the install-space test (scripts/test_install.sh) and the short soak (scripts/soak.sh).
# SNAKE_STRICT_CHECKS=1 adds the source checks (scripts/check_format.sh, scripts/check_lint.sh) as one test each,
# written as JUnit files under build/test_results/snake_checks/ so the summary counts them.
set -o pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export PATH="/usr/bin:/bin:$PATH"

scripts/setup.sh || { echo "test: setup failed"; echo "0 passed, 1 failed"; exit 1; }
scripts/build.sh || { echo "test: build failed"; echo "0 passed, 1 failed"; exit 1; }
# shellcheck disable=SC1091
source devel/setup.bash
rm -rf build/test_results
# Test executables build in parallel; the tests themselves run one at a time (rostests start their own master,
# and timing-sensitive tests should not compete for the two cores).
scripts/build.sh tests || { echo "test: building tests failed"; echo "0 passed, 1 failed"; exit 1; }
JOBS=1 scripts/build.sh run_tests
run_rc=$?
if [ "${SNAKE_STRICT_CHECKS:-0}" = "1" ]; then
  # A folder no package owns: run_tests empties each package's own result folder before its tests.
  checks=build/test_results/snake_checks
  scripts/junit_check.py clang_format "$checks/clang_format.xml" -- scripts/check_format.sh
  scripts/junit_check.py catkin_lint "$checks/catkin_lint.xml" -- scripts/check_lint.sh
fi
# The install space: installed into a temporary prefix and brought up from a clean environment (its JUnit result
# goes to build/test_results/snake_install/, counted below).
scripts/test_install.sh
install_rc=$?
# The short soak: sim.launch with an acquisition every 2 s, a trajectory every 20 s and CPU hogs beside it, for
# SNAKE_SOAK_SECONDS (default 120; 0 leaves it out); zero unprompted faults, every trajectory and acquisition done,
# RSS flat (scripts/soak.sh; `make soak` is the 30 min version). JUnit in build/test_results/snake_soak/.
soak_rc=0
if [ "${SNAKE_SOAK_SECONDS:-120}" != "0" ]; then
  scripts/soak.sh --duration "${SNAKE_SOAK_SECONDS:-120}" --hogs "${SNAKE_SOAK_HOGS:-2}" \
    --junit build/test_results/snake_soak/soak.xml --out build/soak
  soak_rc=$?
fi

# --verbose names every failed test case; result files with skips are listed (their XML says why).
summary="$(catkin_test_results --verbose build/test_results 2>&1)"
echo "$summary"
line="$(echo "$summary" | grep -E '^Summary: ' | tail -n 1)"
read -r total errors failures skipped < <(echo "$line" |
  sed -E 's/^Summary: ([0-9]+) tests, ([0-9]+) errors, ([0-9]+) failures, ([0-9]+) skipped.*/\1 \2 \3 \4/')
total=${total:-0}; errors=${errors:-0}; failures=${failures:-0}; skipped=${skipped:-0}
failed=$((errors + failures))
passed=$((total - failed - skipped))
rc=0
if [ "$run_rc" -ne 0 ]; then echo "test: run_tests exited with $run_rc"; rc=1; fi
if [ "$install_rc" -ne 0 ]; then echo "test: the install-space test exited with $install_rc"; rc=1; fi
if [ "$soak_rc" -ne 0 ]; then echo "test: the short soak exited with $soak_rc"; rc=1; fi
if [ "$failed" -ne 0 ]; then rc=1; fi
if [ "$total" -eq 0 ]; then echo "test: no test ran"; rc=1; fi
echo "$passed passed, $failed failed, $skipped skipped"
exit $rc
