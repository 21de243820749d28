#!/usr/bin/env bash
# Builds the plant_room map shipped in config/maps/ the way a map is made on the robot: the simulation
# (sim.launch scene:=plant_room) with the ICP-SLAM mapper (mapping:=true, snake_nav slam_mapper on scan + wheel
# odometry), the base driven with cmd_vel through both rooms by snake_nav's drive_route.py --route mapping (steering
# on the mapper's map -> base_link), then the map saved (slam_mapper/save_map: YAML + PGM).  Deterministic apart from
# thread timing (seeded slip and lidar noise).
# Usage: scripts/make_map.sh [OUT.yaml]   (default config/maps/plant_room.yaml; needs a built workspace)
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export PATH="/usr/bin:/bin:$PATH"
# shellcheck disable=SC1091
source devel/setup.bash
set -u
out="$(realpath -m "${1:-$root/config/maps/plant_room.yaml}")"
mkdir -p "$(dirname "$out")"
port="${ROS_PORT:-$((11500 + $$ % 400))}"
export ROS_MASTER_URI="http://localhost:$port"
log="$(mktemp -t make_map.XXXXXX.log)"
roslaunch -p "$port" launch/sim.launch scene:=plant_room mapping:=true map_file:="$out" \
  bus_socket:="/tmp/snake_map_arm_$$.sock" base_bus_socket:="/tmp/snake_map_base_$$.sock" instrument_port:=0 \
  >"$log" 2>&1 &
launch_pid=$!
# TERM, not INT: a background job of a script ignores SIGINT.  roslaunch stops its nodes with SIGINT (the mapper
# saves the map once more on shutdown).
trap 'kill -TERM $launch_pid 2>/dev/null; wait $launch_pid 2>/dev/null || true' EXIT
python3 src/snake_nav/scripts/drive_route.py --route mapping --save-map --frame map
echo "make_map: $out (launch log $log)"
