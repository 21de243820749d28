#!/usr/bin/env bash
# Soak test: launch/sim.launch (headless) beside CPU hogs, with an ut_imaging acquisition every 2 s and an arm
# trajectory every 20 s, for a duration; prints the figures of scripts/soak.py as JSON (faults, trajectories,
# acquisitions, max true joint, each node's CPU share and RSS at start and end) and exits non-zero when a criterion
# fails.  Runs on its own master port, bus sockets and instrument port, so it may run beside other launches.
#
#   scripts/soak.sh [--duration S] [--hogs N] [--junit FILE] [--json FILE] [--out DIR] [-- SIM.LAUNCH ARGS...]
#
# Defaults: --duration $DURATION or 1800, --hogs 2 (busy loops `sh -c 'while :; do :; done'`, always killed on
# exit), --out output/soak-<UTC stamp> (launch log, ROS logs, result.json).  CI runs the short version:
#   scripts/soak.sh --duration 120 --junit build/test_results/soak/soak.xml
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export PATH="/usr/bin:/bin:$PATH"

duration="${DURATION:-1800}"
hogs=2
junit=""
json=""
out=""
launch_args=()
usage() { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --duration) duration="${2:?--duration needs a value}"; shift 2 ;;
    --hogs) hogs="${2:?--hogs needs a value}"; shift 2 ;;
    --junit) junit="${2:?--junit needs a value}"; shift 2 ;;
    --json) json="${2:?--json needs a value}"; shift 2 ;;
    --out) out="${2:?--out needs a value}"; shift 2 ;;
    --) shift; launch_args=("$@"); break ;;
    -h|--help) usage; exit 0 ;;
    *) echo "soak: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
if ! [[ "$duration" =~ ^[0-9]+([.][0-9]+)?$ ]]; then echo "soak: --duration '$duration' is not a number of seconds" >&2; exit 2; fi
if ! [[ "$hogs" =~ ^[0-9]+$ ]]; then echo "soak: --hogs '$hogs' is not a count" >&2; exit 2; fi
out="${out:-$root/output/soak-$(date -u +%Y%m%dT%H%M%SZ)}"
mkdir -p "$out"
[ -n "$json" ] || json="$out/result.json"

# shellcheck source=scripts/sim_session.sh
source scripts/sim_session.sh
sim_session_env devel/setup.bash

# Free ports for the master and the instrument, private sockets for the two buses.
read -r master_port instrument_port < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
tag="soak-$$"
sim_session_master "$master_port" 127.0.0.1
export ROS_IP=127.0.0.1 ROS_LOG_DIR="$out/ros_log"
sim_session_bus "/tmp/$tag-arm.sock" "/tmp/$tag-base.sock" "$instrument_port"
sim_session_log="$out/launch.log"; sim_session_signal=INT

hog_pids=()
# shellcheck disable=SC2317  # run by the EXIT trap
cleanup() {
  for p in "${hog_pids[@]}"; do kill "$p" 2>/dev/null || true; done
  sim_session_stop || true
}
trap 'exit 130' INT TERM

echo "soak: sim.launch on $ROS_MASTER_URI for $duration s with $hogs CPU hogs; outputs in $out" >&2
sim_session_start headless:=true output_dir:="$out/sim" "${launch_args[@]}"
trap cleanup EXIT  # in place of sim_session_start's: the hogs too
for _ in $(seq 1 "$hogs"); do
  # Spins, and stops by itself once this script is gone (even after a SIGKILL that skips the cleanup).
  sh -c 'while kill -0 "$1" 2>/dev/null; do i=0; while [ $i -lt 20000 ]; do i=$((i + 1)); done; done' hog "$$" &
  hog_pids+=($!)
done

rc=0
soak_args=(--duration "$duration" --launch-pid "$sim_session_pid" --json "$json")
[ -z "$junit" ] || soak_args+=(--junit "$junit")
/usr/bin/python3 scripts/soak.py "${soak_args[@]}" || rc=$?
if [ "$rc" -ne 0 ]; then
  echo "soak: FAILED (see $json; last lines of $out/launch.log:)" >&2
  tail -n 15 "$out/launch.log" >&2
fi
exit "$rc"
