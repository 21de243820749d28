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
import actionlib
import rospy
from snake_common.sim_testing import wait_arm_enabled
from snake_msgs.msg import CaptureSceneAction, CaptureSceneGoal
rospy.init_node("screenshot_vision", disable_signals=True)
capture = actionlib.SimpleActionClient("/capture/capture_scene", CaptureSceneAction)
capture.wait_for_server(rospy.Duration(120.0))
wait_arm_enabled()
capture.send_goal_and_wait(CaptureSceneGoal(), rospy.Duration(600.0))
r = capture.get_result()
print("capture:", r.success, r.message)
if not r.success:
    raise SystemExit(1)
PY
# shellcheck disable=SC2086
sim_session_rviz_shots "$out" ${RVIZ_CONFIGS:-src/snake_vision/config/vision.rviz}
echo "screenshot_vision: log $sim_session_log"
