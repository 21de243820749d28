#!/usr/bin/env bash
# Figures of the arm motion server (issue 13) -> bench/results/motion.json:
#  1. insertion planning in the model: snake_motion_planning's bench_insertion, 10 start poses (base +-100 mm,
#     +-5 deg) in plate_behind_wall against the world model sampled from the scene (planning time, success,
#     clearance, contacts with the perceived world and with the scene's solids);
#  2. tool paths in the model: snake_ik's bench_tool_path, a 100 mm line and a 100 mm arc on pipe_girth_weld;
#  3. the simulator (sim.launch collision_monitor:=true): SolveIk round trip over 1,000 calls, a 30 mm free tool move
#     (error against FK and against sim/tool_pose) and INSERTIONS (default 1: one insertion + retrace takes ~250 s at
#     the feed motor's 2.4 mm/s) through the hole and back with the contacts from sim/collisions.
# Usage: scripts/bench_motion.sh [OUT.json]   (INSERTIONS=n to run more in the simulator; needs a built workspace)
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
# shellcheck source=scripts/sim_session.sh
source scripts/sim_session.sh
sim_session_env devel/setup.bash
out="$(realpath -m "${1:-$root/bench/results/motion.json}")"
mkdir -p "$(dirname "$out")"
tmp="$(mktemp -d -t bench_motion.XXXXXX)"
devel/lib/snake_motion_planning/bench_insertion --scenes config/scenes --arm config/arm.yaml \
  --options src/snake_motion_planning/config/motion_planning.yaml >"$tmp/insertion.json"
devel/lib/snake_ik/bench_tool_path --arm config/arm.yaml >"$tmp/tool_path.json"
sim_session_log="$tmp/launch.log"
sim_session_private bench_motion motion
sim_session_start collision_monitor:=true lidar:=false
python3 src/snake_ik/bench/bench_motion_sim.py --out "$tmp/sim.json" --insertions "${INSERTIONS:-1}"
python3 - "$tmp" "$out" <<'PY'
import json, sys
tmp, out = sys.argv[1], sys.argv[2]
ins = json.load(open(tmp + "/insertion.json"))
path = json.load(open(tmp + "/tool_path.json"))
sim = json.load(open(tmp + "/sim.json"))
result = {
    "insertion_trials": ins["insertion_trials"],
    "insertion_success": ins["insertion_success"],
    "planning_time_median_s": ins["planning_time_median_s"],
    "planning_time_max_s": ins["planning_time_max_s"],
    "min_clearance_m": ins["min_clearance_m"],
    "contacts": sim["sim_contacts"],
    "ik_service_median_ms": sim["ik_service_median_ms"],
    "ik_service_p99_ms": sim["ik_service_p99_ms"],
    "tool_path_deviation_max_m": path["tool_path_deviation_max_m"],
    "tool_move_error_fk_m": sim["tool_move_error_fk_m"],
    "tool_move_error_truth_m": sim["tool_move_error_truth_m"],
    "notes": "insertion_* / planning_time_* / min_clearance_m: 10 trials in the model (bench_insertion, world model "
             "sampled from the scene); contacts: sim/collisions over sim_insertion_trials insertions + retraces in "
             "sim.launch (world model from the camera); tool_path_*: model (bench_tool_path)",
    "model_insertion": ins,
    "tool_path": path,
    "sim": sim,
}
json.dump(result, open(out, "w"), indent=2)
print(json.dumps({k: v for k, v in result.items() if not isinstance(v, dict)}, indent=2))
PY
echo "bench_motion: $out (logs in $tmp)"
