#!/usr/bin/env bash
# Navigation to the work pose from 5 starts in the simulator: sim.launch scene:=plant_room navigation:=true (snake_nav
# localization + navigator on config/maps/plant_room.yaml), snake_nav's bench_nav.py sends each start and then the
# work pose (docking) as MoveBase goals and compares the true base pose (sim/base_pose) with the work pose; the
# lidar's range noise against its model comes from bench_lidar (make bench-lidar) and is merged under "lidar".
# Usage: scripts/bench_nav.sh [OUT.json]   (default bench/results/nav.json; needs a built workspace)
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
# shellcheck source=scripts/sim_session.sh
source scripts/sim_session.sh
sim_session_env devel/setup.bash
out="$(realpath -m "${1:-$root/bench/results/nav.json}")"
mkdir -p "$(dirname "$out")"
lidar="$(mktemp -t bench_nav_lidar.XXXXXX.json)"
devel/lib/snake_world/bench_lidar config/scenes/plant_room.yaml config/sim_lidar.yaml --out "$lidar" >/dev/null
sim_session_private bench_nav nav
sim_session_start scene:=plant_room navigation:=true
cleanup() {
  rm -f "$lidar"
  sim_session_stop
}
trap cleanup EXIT
python3 src/snake_nav/scripts/bench_nav.py --out "$out" --lidar "$lidar"
echo "bench_nav: $out (launch log $sim_session_log)"
