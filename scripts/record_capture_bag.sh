#!/usr/bin/env bash
# Records one capture of the capture node for offline replay (src/snake_vision/test/data/capture_plate.bag):
# sim.launch scene:=plate_behind_wall vision:=true headless with the simulated camera at 160 x 90
# (camera_decimation:=8, so the bag stays small), then a CaptureScene goal with no viewpoints (the default set of
# config/vision_capture.yaml); rosbag records (lz4) capture/views (each view's averaged cloud and FK pose),
# capture/merged_cloud, capture/scan_plan and capture/surface_marker from before the goal until its result.
# test_capture_bag registers and models it again and compares.  Run it from the repository root after a build when
# the registration or the part model is meant to change what they give; commit the bag with the change.
# Usage: scripts/record_capture_bag.sh [OUT.bag]
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
# shellcheck source=scripts/sim_session.sh
source scripts/sim_session.sh
sim_session_env devel/setup.bash
out="$(realpath -m "${1:-$root/src/snake_vision/test/data/capture_plate.bag}")"
mkdir -p "$(dirname "$out")"
sim_session_private record_capture_bag cbag
sim_session_start lidar:=false vision:=true camera_decimation:=8
OUT="$out" python3 - <<'PY'
import os
import signal
import subprocess
import actionlib
import rosgraph
import rospy
from snake_common.sim_testing import wait_arm_enabled
from snake_msgs.msg import CaptureSceneAction, CaptureSceneGoal
rospy.init_node("record_capture_bag", disable_signals=True)
capture = actionlib.SimpleActionClient("/capture/capture_scene", CaptureSceneAction)
capture.wait_for_server(rospy.Duration(120.0))
wait_arm_enabled()
topics = ["/capture/views", "/capture/merged_cloud", "/capture/scan_plan", "/capture/surface_marker"]
rec = subprocess.Popen(["rosbag", "record", "--lz4", "-O", os.environ["OUT"]] + topics,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
# rosbag subscribes to every topic before the capture's first view: wait for its subscription to capture/views.
master = rosgraph.Master("/record_capture_bag")
while not rospy.is_shutdown():
    subs = dict(master.getSystemState()[1])
    if any("record" in n for n in subs.get("/capture/views", [])):
        break
    rospy.sleep(0.1)
capture.send_goal_and_wait(CaptureSceneGoal(), rospy.Duration(600.0))
r = capture.get_result()
print("record_capture_bag: capture %s: %s" % ("succeeded" if r and r.success else "FAILED", r.message if r else "-"))
rospy.sleep(2.0)  # the latched model messages reach the recorder
rec.send_signal(signal.SIGINT)
rec.wait()
if not (r and r.success):
    raise SystemExit(1)
PY
rosbag info "$out" | head -20
echo "record_capture_bag: $out (log $sim_session_log)"
