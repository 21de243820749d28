#!/usr/bin/env bash
# Navigation to the work pose from 5 starts in the simulator: sim.launch scene:=plant_room navigation:=true (snake_nav
# localization + navigator on config/maps/plant_room.yaml), snake_nav's bench_nav.py sends each start and then the
# work pose (docking) as MoveBase goals and compares the true base pose (sim/base_pose) with the work pose; the
# lidar's range noise against its model comes from bench_lidar (make bench-lidar) and is merged under "lidar".
# Usage: scripts/bench_nav.sh [OUT.json]   (default bench/results/nav.json; needs a built workspace)
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export PATH="/usr/bin:/bin:$PATH"
# shellcheck disable=SC1091
source devel/setup.bash
set -u
out="$(realpath -m "${1:-$root/bench/results/nav.json}")"
mkdir -p "$(dirname "$out")"
lidar="$(mktemp -t bench_nav_lidar.XXXXXX.json)"
devel/lib/snake_world/bench_lidar config/scenes/plant_room.yaml config/sim_lidar.yaml --out "$lidar" >/dev/null
port="${ROS_PORT:-$((11500 + $$ % 400))}"
export ROS_MASTER_URI="http://localhost:$port"
log="$(mktemp -t bench_nav.XXXXXX.log)"
roslaunch -p "$port" launch/sim.launch scene:=plant_room navigation:=true \
  bus_socket:="/tmp/snake_nav_arm_$$.sock" base_bus_socket:="/tmp/snake_nav_base_$$.sock" instrument_port:=0 \
  >"$log" 2>&1 &
launch_pid=$!
# TERM, not INT: a background job of a script ignores SIGINT.
trap 'kill -TERM $launch_pid 2>/dev/null; wait $launch_pid 2>/dev/null || true; rm -f "$lidar"' EXIT
python3 src/snake_nav/scripts/bench_nav.py --out "$out" --lidar "$lidar"
echo "bench_nav: $out (launch log $log)"
