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
# shellcheck source=scripts/sim_session.sh
source scripts/sim_session.sh
sim_session_env devel/setup.bash
out="$(realpath -m "${1:-$root/config/maps/plant_room.yaml}")"
mkdir -p "$(dirname "$out")"
sim_session_private make_map map
# Stopped with SIGTERM on exit; roslaunch stops its nodes with SIGINT (the mapper saves the map once more on shutdown).
sim_session_start scene:=plant_room mapping:=true map_file:="$out"
python3 src/snake_nav/scripts/drive_route.py --route mapping --save-map --frame map
echo "make_map: $out (launch log $sim_session_log)"
