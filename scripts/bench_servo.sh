#!/usr/bin/env bash
# Figures of the visual servo (issue 15) -> bench/results/servo.json: sim.launch (plate_behind_wall, vision:=true,
# servo:=true) runs a capture (the part model and scan plan), inserts the arm through the wall's hole to the plan's
# standoff, then brings the probe to TARGETS scan plan points (the first one REPEATS times) open loop (move_tool) and
# closed loop (visual_servo/servo_to), each against the simulated truth sim/probe_pose at contact
# (src/snake_vision/bench/bench_servo_sim.py).
# Usage: scripts/bench_servo.sh [OUT.json]   (TARGETS=n, REPEATS=n, AT=contact|standoff; needs a built workspace)
# AT=standoff compares at the measuring standoff (servo_to stay_at_standoff): in plate_behind_wall arm_motion
# reaches no pose forward of the inserted standoff (IK NO_PROGRESS; INSERTION refuses a goal touching the plate).
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
# shellcheck source=scripts/sim_session.sh
source scripts/sim_session.sh
sim_session_env devel/setup.bash
out="$(realpath -m "${1:-$root/bench/results/servo.json}")"
mkdir -p "$(dirname "$out")"
tmp="$(mktemp -d -t bench_servo.XXXXXX)"
sim_session_log="$tmp/launch.log"
sim_session_private bench_servo servo
sim_session_start scene:=plate_behind_wall vision:=true servo:=true motion:=true lidar:=false output_dir:="$tmp/sim"
python3 src/snake_vision/bench/bench_servo_sim.py --out "$out" --targets "${TARGETS:-20}" --repeats "${REPEATS:-5}" \
  --at "${AT:-contact}"
echo "bench_servo: $out (logs in $tmp)"
