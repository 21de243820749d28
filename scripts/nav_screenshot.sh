#!/usr/bin/env bash
# rviz screenshot of the navigator at work (docs/images/navigation_rviz.png): sim.launch scene:=plant_room
# navigation:=true headless, rviz with config/navigation.rviz (top view of the map frame: map, lidar scan, global
# plan, robot model, localisation pose) on a virtual X server, the work pose sent as a MoveBase goal, the picture
# taken once the base has passed the doorway (ImageMagick's import of the X root window).
# Usage: xvfb-run -a -s "-screen 0 1000x800x24" scripts/nav_screenshot.sh [OUT.png]
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
# shellcheck source=scripts/sim_session.sh
source scripts/sim_session.sh
sim_session_env devel/setup.bash
out="$(realpath -m "${1:-$root/docs/images/navigation_rviz.png}")"
mkdir -p "$(dirname "$out")"
sim_session_private nav_screenshot shot
sim_session_start scene:=plant_room navigation:=true
rviz_pid=""
cleanup() {
  if [ -n "$rviz_pid" ]; then kill -TERM "$rviz_pid" 2>/dev/null || true; fi
  sim_session_stop
}
trap cleanup EXIT
sim_session_wait_up 0
rviz -d config/navigation.rviz >>"$sim_session_log" 2>&1 &
rviz_pid=$!
python3 - <<'PY'
import actionlib
import rospy
from move_base_msgs.msg import MoveBaseAction
from snake_common.sim_testing import move_base_goal
rospy.init_node("nav_screenshot")
client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
client.wait_for_server()
rospy.sleep(3.0)  # the localisation's first updates
g = move_base_goal(3.0, 4.3, 0.0)
state = {"y": -9.0}
client.send_goal(g, feedback_cb=lambda fb: state.update(y=fb.base_position.pose.position.y))
while not rospy.is_shutdown() and state["y"] < 2.2:
    rospy.sleep(0.1)
PY
sleep 2  # rviz draws the last scan
import -window root "$out"
echo "nav_screenshot: $out (log $sim_session_log)"
