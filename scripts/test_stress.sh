#!/usr/bin/env bash
# The whole suite (scripts/test.sh) with busy CPU hogs beside it: a test that passes only on an idle machine fails
# here.  The hogs are shell loops at the tests' own priority (nice 0), started once the workspace is built (so the
# load falls on the tests, not on the compiler) and always stopped on exit, Ctrl-C or kill.
# Prints test.sh's output and repeats its closing line "N passed, N failed, N skipped" last; exits with test.sh's
# status.  Environment: HOGS (default 2), and whatever test.sh and build.sh read (PACKAGES, SNAKE_STRICT_CHECKS...).
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export PATH="/usr/bin:/bin:$PATH"
hogs="${HOGS:-2}"

scripts/setup.sh || { echo "test-stress: setup failed"; echo "0 passed, 1 failed"; exit 1; }
{ scripts/build.sh && scripts/build.sh tests; } ||
  { echo "test-stress: build failed"; echo "0 passed, 1 failed"; exit 1; }

pids=()
stop_hogs() {
  [ "${#pids[@]}" -eq 0 ] && return
  kill "${pids[@]}" 2>/dev/null
  wait "${pids[@]}" 2>/dev/null
  echo "test-stress: stopped the CPU hogs (pids ${pids[*]})"
  pids=()
}
log="$(mktemp)"
trap 'stop_hogs; rm -f "$log"' EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
# Each hog spins and, every ~0.1 s, checks that this script still runs: even a SIGKILL here leaves no hog behind.
for _ in $(seq 1 "$hogs"); do
  nice -n 0 /bin/sh -c 'while kill -0 "$1" 2>/dev/null; do i=0; while [ $i -lt 20000 ]; do i=$((i + 1)); done; done' \
    hog "$$" &
  pids+=("$!")
done
echo "test-stress: $hogs CPU hogs running beside the tests (pids ${pids[*]}, $(nproc) cores)"

start=$(date +%s)
# The suite's short soak brings two hogs of its own unless told otherwise: these are already running.
export SNAKE_SOAK_HOGS="${SNAKE_SOAK_HOGS:-0}"
scripts/test.sh 2>&1 | tee "$log"
rc=${PIPESTATUS[0]}
stop_hogs
echo "test-stress: scripts/test.sh finished in $(( $(date +%s) - start )) s with exit status $rc"
closing="$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$log" | tail -n 1)"
echo "${closing:-0 passed, 1 failed}"
exit "$rc"
