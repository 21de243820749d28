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
# shellcheck source=scripts/sim_session.sh
source scripts/sim_session.sh
sim_session_env devel/setup.bash
out="$(realpath -m "${1:-$root/bench/results/localization.json}")"
mkdir -p "$(dirname "$out")"
map="$(realpath -m "${2:-$root/config/maps/plant_room.yaml}")"
sim_session_private bench_localization loc
sim_session_start scene:=plant_room navigation:=true map:="$map"
python3 src/snake_nav/scripts/drive_route.py --route loop --frame map --truth sim/base_pose --out "$out"
echo "bench_localization: $out (launch log $sim_session_log)"
