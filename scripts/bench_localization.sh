#!/usr/bin/env bash
# Localisation error against the simulator's true base pose while driving a loop: sim.launch scene:=plant_room
# navigation:=true (snake_nav localization on config/maps/plant_room.yaml), the base driven with cmd_vel around the
# 11 m loop of snake_nav's drive_route.py (steering on the localisation's map -> base_link), the error of
# localization/pose against sim/base_pose at equal stamps (mean and max, position and heading) printed as JSON.
# Usage: scripts/bench_localization.sh [OUT.json] [MAP.yaml]   (defaults bench/results/localization.json and
#        config/maps/plant_room.yaml; needs a built workspace)
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export PATH="/usr/bin:/bin:$PATH"
# shellcheck disable=SC1091
source devel/setup.bash
set -u
out="$(realpath -m "${1:-$root/bench/results/localization.json}")"
mkdir -p "$(dirname "$out")"
map="$(realpath -m "${2:-$root/config/maps/plant_room.yaml}")"
port="${ROS_PORT:-$((11500 + $$ % 400))}"
export ROS_MASTER_URI="http://localhost:$port"
log="$(mktemp -t bench_localization.XXXXXX.log)"
roslaunch -p "$port" launch/sim.launch scene:=plant_room navigation:=true map:="$map" \
  bus_socket:="/tmp/snake_loc_arm_$$.sock" base_bus_socket:="/tmp/snake_loc_base_$$.sock" instrument_port:=0 \
  >"$log" 2>&1 &
launch_pid=$!
# TERM, not INT: a background job of a script ignores SIGINT.
trap 'kill -TERM $launch_pid 2>/dev/null; wait $launch_pid 2>/dev/null || true' EXIT
python3 src/snake_nav/scripts/drive_route.py --route loop --frame map --truth sim/base_pose --out "$out"
echo "bench_localization: $out (launch log $log)"
