#!/usr/bin/env bash
# rviz screenshot of perception under Xvfb -> docs/images/vision_rviz.png: sim.launch (plate_behind_wall,
# vision:=true), one capture (capture/capture_scene: views, registration, merged cloud, part model, B-spline surface,
# scan plan), then rviz (src/snake_vision/config/vision.rviz: robot at half alpha, merged cloud, surface mesh, scan
# arrows) on a virtual screen, captured (`make screenshot-vision`).
# Usage: scripts/screenshot_vision.sh [OUT.png]   (needs a built workspace, xvfb-run, rviz, ImageMagick's import;
#        SIM_ARGS="scene:=pipe_girth_weld vision_capture_config:=... vision_config:=..." for another scene,
#        RVIZ_CONFIGS="a.rviz b.rviz" for more than one view)
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
# shellcheck source=scripts/sim_session.sh
source scripts/sim_session.sh
sim_session_env devel/setup.bash
out="$(realpath -m "${1:-$root/docs/images/vision_rviz.png}")"
mkdir -p "$(dirname "$out")"
sim_session_private screenshot_vision shotv
# shellcheck disable=SC2086
sim_session_start lidar:=false vision:=true ${SIM_ARGS:-}
python3 - <<'PY'
import time
import actionlib
import rospy
from diagnostic_msgs.msg import DiagnosticArray
from snake_msgs.msg import CaptureSceneAction, CaptureSceneGoal
rospy.init_node("screenshot_vision", disable_signals=True)
state = {"driver": ""}
def on_diag(msg):
    for s in msg.status:
        if s.name.endswith("snake_arm_driver: driver"):
            state["driver"] = {kv.key: kv.value for kv in s.values}.get("state", "")
rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag)
capture = actionlib.SimpleActionClient("/capture/capture_scene", CaptureSceneAction)
capture.wait_for_server(rospy.Duration(120.0))
while state["driver"] != "enabled":
    time.sleep(0.1)
capture.send_goal_and_wait(CaptureSceneGoal(), rospy.Duration(600.0))
r = capture.get_result()
print("capture:", r.success, r.message)
if not r.success:
    raise SystemExit(1)
PY
# shellcheck disable=SC2086
sim_session_rviz_shots "$out" ${RVIZ_CONFIGS:-src/snake_vision/config/vision.rviz}
echo "screenshot_vision: log $sim_session_log"
