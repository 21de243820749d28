#!/usr/bin/env bash
# Figures of the arm motion server (issue 13) -> bench/results/motion.json:
#  1. insertion planning in the model: snake_motion_planning's bench_insertion, 10 start poses (base +-100 mm,
#     +-5 deg) in plate_behind_wall against the world model sampled from the scene (planning time, success,
#     clearance, contacts with the perceived world and with the scene's solids);
#  2. tool paths in the model: snake_ik's bench_tool_path, a 100 mm line and a 100 mm arc on pipe_girth_weld;
#  3. the simulator (sim.launch collision_monitor:=true), one session per start pose of the base (INSERTIONS, default
#     10, base displaced up to 100 mm and 5 deg through sim.launch base_start_pose; the product is not told): the
#     world captured by ~capture_world, the goal found in the occupied cells, one insertion through the hole (and the
#     retrace out in the first RETRACES, default 1), contacts from sim/collisions; in the first session also the
#     SolveIk round trip over 1,000 calls and a 30 mm free tool move (error against FK and against sim/tool_pose).
# Usage: scripts/bench_motion.sh [OUT.json]   (INSERTIONS=n RETRACES=m; SCREENSHOT=PNG: the rviz picture of
#        scripts/screenshot_motion.sh taken in the last session, the arm in the hole; needs a built workspace)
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
# Start poses of the base (true odom: dx dy yaw_deg), none ahead of the nominal one (the probe's end stands 23 mm
# before the wall there: further forward it would start inside the wall beside the hole).  The product is not told:
# its odometry starts at 0 and the goal is found in its own world model.
poses=("0 0 0" "0 0.10 5" "0 -0.10 -5" "-0.05 0.10 -5" "-0.10 -0.10 5" "-0.05 -0.05 5" "-0.05 0.05 -5" "0 0.10 0"
  "0 -0.10 0" "-0.10 0 5")
trials="${INSERTIONS:-10}"
# merge: motion.json from the sessions so far (written after every trial, so a stopped bench leaves its figures).
merge() {
  python3 - "$tmp" "$out" <<'PY'
import json, sys
tmp, out = sys.argv[1], sys.argv[2]
ins = json.load(open(tmp + "/insertion.json"))
path = json.load(open(tmp + "/tool_path.json"))
import glob, os, statistics
runs, ks = [], []
for k in range(1000):
    f = "%s/sim_%d.json" % (tmp, k)
    if os.path.exists(f):
        runs.append(json.load(open(f)))
        ks.append(k)
sim = next((r for r in runs if "ik_service_median_ms" in r), {})


def fault_message(k):
    try:
        return json.load(open("%s/fault_%d.json" % (tmp, k)))["sim_trials"][0]["message"]
    except Exception:
        return "no result (the session ended early)" if os.path.exists("%s/launch_%d_2.log" % (tmp, k)) else None


trials = []
for k, r in zip(ks, runs):
    for t in r["sim_trials"]:
        t = dict(t, retried_after=fault_message(k))
        t = dict(t, base_start_pose=r["base_start_pose"], rim_sectors_with_cells=r["rim_sectors_with_cells"],
                 capture_world_s=r["capture_world_s"], contacts=r["sim_contacts"],
                 min_true_distance_m=r["sim_min_distance_m"])
        trials.append(t)
ok = [t for t in trials if t["insertion"] == 0 and t.get("retrace", 0) == 0]
times = [t["planning_time_s"] for t in trials if t.get("planning_time_s") is not None]
result = {
    "insertion_trials": len(trials),
    "insertion_success": len(ok),
    "planning_time_median_s": statistics.median(times) if times else None,
    "planning_time_max_s": max(times) if times else None,
    "min_clearance_m": min(t["min_clearance_m"] for t in ok) if ok else None,
    "contacts": sum(r["sim_contacts"] for r in runs),
    "min_true_distance_m": min(r["sim_min_distance_m"] for r in runs),
    "rim_sectors_with_cells_min": min(r["rim_sectors_with_cells"] for r in runs),
    "ik_service_median_ms": sim.get("ik_service_median_ms"),
    "ik_service_p99_ms": sim.get("ik_service_p99_ms"),
    "tool_path_deviation_max_m": path["tool_path_deviation_max_m"],
    "tool_move_error_fk_m": sim.get("tool_move_error_fk_m"),
    "tool_move_error_truth_m": sim.get("tool_move_error_truth_m"),
    "notes": "insertion_* / planning_time_* / min_clearance_m / contacts: sim.launch (plate_behind_wall, collision "
             "monitor on the TRUE arm), one insertion per start pose of the base (displaced, not told to the product), "
             "world model from ~capture_world (start pose + views), goal found in the occupied cells; min_clearance_m: "
             "the planner's, to the perceived world along the planned motion; min_true_distance_m: the collision "
             "monitor's, true arm to the scene; retrace in the first RETRACES trials; tool_path_*: model "
             "(bench_tool_path); model_insertion: the same 10 displacements in the model (bench_insertion)",
    "sim_trials": trials,
    "model_insertion": ins,
    "tool_path": path,
    "sim_first_session": sim,
}
json.dump(result, open(out, "w"), indent=2)
print(json.dumps({k: v for k, v in result.items() if not isinstance(v, dict)}, indent=2))
PY
}
for ((k = 0; k < trials; k++)); do
  base="${poses[$((k % ${#poses[@]}))]}"
  extra=(--no-ik)
  if [ "$k" -eq 0 ]; then extra=(); fi
  retrace=()
  if [ "$k" -lt "${RETRACES:-1}" ]; then retrace=(--retrace); fi
  # A CAN "stopped answering" fault of the driver (the machine's load: the simulated bus cannot keep real time) during
  # the capture or the motion ends the session's trial; it is run once more in a fresh session and the retry is counted (retried_after).
  for attempt in 1 2; do
    sim_session_log="$tmp/launch_${k}_$attempt.log"
    sim_session_private bench_motion "motion$k$attempt"
    sim_session_start collision_monitor:=true lidar:=false "base_start_pose:=$base"
    echo "bench_motion: trial $((k + 1))/$trials, base start $base, attempt $attempt" >&2
    python3 src/snake_ik/bench/bench_motion_sim.py --out "$tmp/sim_$k.json" --insertions 1 --base "$base" \
      "${extra[@]}" "${retrace[@]}" || true
    if [ -n "${SCREENSHOT:-}" ] && [ "$k" -eq $((trials - 1)) ]; then
      # The arm of the last trial stands in the hole (no retrace): the rviz picture of scripts/screenshot_motion.sh.
      xvfb-run -a -s "-screen 0 1280x800x24" bash -c "rviz -d src/snake_ik/config/arm_motion.rviz >>'$sim_session_log' 2>&1 &
        sleep 20; import -window root '$SCREENSHOT'; kill %1" || true
    fi
    sim_session_stop || true
    sleep 2
    fault="$(python3 -c 'import json, sys
try:
    r = json.load(open(sys.argv[1]))
    t = r["sim_trials"][0]
    text = r.get("capture_world", "") + t.get("message", "") + t.get("retrace_message", "")
    print("yes" if "stopped answering" in text else "no")
except Exception:
    print("yes")' "$tmp/sim_$k.json")"
    if [ "$fault" = "no" ] || [ "$attempt" -eq 2 ]; then break; fi
    if [ -f "$tmp/sim_$k.json" ]; then mv "$tmp/sim_$k.json" "$tmp/fault_$k.json"; fi
  done
  merge
done
echo "bench_motion: $out (logs in $tmp)"
