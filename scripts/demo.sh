#!/usr/bin/env bash
# The main job: brings up the simulated robot (launch/sim.launch) headless, reports what is running and where
# the outputs go, moves the arm through a trajectory (driver -> simulated CAN bus -> emulated motors), records the
# run to a bag, and shuts down after DURATION more seconds (0 = until Ctrl-C).
# Environment: DURATION (default 20; after the move), OUTPUT_DIR (default output/demo-<UTC stamp>), MOVE=false to
# skip the trajectory, RVIZ=true to watch it (needs a display), ROS_MASTER_URI (default http://127.0.0.1:11311).
# Runs from the source tree (scripts/demo.sh, devel space, outputs under the repository's output/) or from an install
# space (<prefix>/lib/snake_bringup/demo.sh, outputs under ./output/).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)"
if [ -d "$here/../../share/snake_bringup/launch" ]; then
  prefix="$(cd "$here/../.." && pwd)"   # installed as <prefix>/lib/snake_bringup/demo.sh
  setup="$prefix/setup.bash"; launch_file="$prefix/share/snake_bringup/launch/sim.launch"; tools="$here"
  out_root="$PWD/output"
else
  root="$(cd "$here/.." && pwd)"
  cd "$root"
  setup="$root/devel/setup.bash"; launch_file="launch/sim.launch"; tools="scripts"
  out_root="$root/output"
fi
# shellcheck source=scripts/sim_session.sh
source "$here/sim_session.sh"
sim_session_env "$setup"
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://127.0.0.1:11311}"
export ROS_IP="${ROS_IP:-127.0.0.1}"
duration="${DURATION:-20}"
out="${OUTPUT_DIR:-$out_root/demo-$(date -u +%Y%m%dT%H%M%SZ)}"
mkdir -p "$out"

headless=true; rviz=false
if [ "${RVIZ:-false}" = "true" ]; then headless=false; rviz=true; fi

echo "demo: starting $launch_file (headless=$headless) on $ROS_MASTER_URI; log in $out/launch.log"
# The demo shows the collision monitor too (sim/collisions in the bag and in rviz); sim.launch leaves it off.
# On the master of $ROS_MASTER_URI with the launch's own bus sockets and instrument port.
sim_session_launch="$launch_file"; sim_session_log="$out/launch.log"; sim_session_signal=INT
sim_session_start headless:=$headless rviz:=$rviz output_dir:="$out" collision_monitor:=true
cleanup() {
  if [ -n "${bag_pid:-}" ]; then kill -INT "$bag_pid" 2>/dev/null || true; wait "$bag_pid" 2>/dev/null || true; fi
  bag_pid=""
  sim_session_stop || true
}
trap cleanup EXIT INT TERM

if ! /usr/bin/python3 "$tools/sim_status.py" --timeout 30 | tee "$out/summary.txt"; then
  echo "demo: the simulated robot did not come up; last lines of $out/launch.log:"
  tail -n 30 "$out/launch.log"
  exit 1
fi
rosbag record -q -O "$out/sim.bag" /tf /tf_static /joint_states /odom /diagnostics /snake_arm_driver/motor_states \
  /camera/depth/camera_info /scan /sim/collisions /ut_imaging/info /ut_imaging/image_db >"$out/rosbag.log" 2>&1 &
bag_pid=$!

# Drive the arm through a short trajectory with the real driver over the simulated CAN bus.
if [ "${MOVE:-true}" = "true" ]; then
  /usr/bin/python3 "$tools/demo_move.py" | tee -a "$out/summary.txt" || { echo "demo: the trajectory failed"; exit 1; }
fi

# One FMC/TFM acquisition through ut_imaging and the simulated instrument (stored under $out/ut).
/usr/bin/python3 "$tools/demo_acquire.py" | tee -a "$out/summary.txt" || { echo "demo: the ultrasonic acquisition failed"; exit 1; }

echo "demo: outputs in $out (summary.txt, sim.bag, launch.log, ut/)"
if [ "$duration" = "0" ]; then
  echo "demo: running until Ctrl-C"; wait "$sim_session_pid"
else
  echo "demo: running for $duration s"; sleep "$duration"
fi
cleanup
trap - EXIT
[ -f "$out/sim.bag" ] && rosbag info "$out/sim.bag" | sed -n '/^duration/p;/^messages/p;/^topics/,$p' | tee -a "$out/summary.txt"
echo "demo: done; outputs in $out"
