#!/usr/bin/env bash
# Records the docking phase of one navigation run for offline replay (src/snake_nav/test/data/nav_dock.bag):
# sim.launch scene:=plant_room navigation:=true headless, the work pose (3.0, 4.3, 0) sent as a MoveBase goal from
# the start; once the navigator's feedback is within 0.5 m of the work pose, rosbag records (lz4) scan, tf_static,
# sim/base_pose (the truth, at the scans' stamps among others), localization/pose, navigator/plan, cmd_vel and the
# move_base feedback / result / status until the goal's result.  test_dock_replay registers its scans offline.
# Usage: scripts/record_nav_bag.sh [OUT.bag]
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
# shellcheck source=scripts/sim_session.sh
source scripts/sim_session.sh
sim_session_env devel/setup.bash
out="$(realpath -m "${1:-$root/src/snake_nav/test/data/nav_dock.bag}")"
mkdir -p "$(dirname "$out")"
sim_session_private record_nav_bag bag
sim_session_start scene:=plant_room navigation:=true
OUT="$out" python3 - <<'PY'
import math
import os
import signal
import subprocess
import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from move_base_msgs.msg import MoveBaseAction
from snake_common.sim_testing import move_base_goal
rospy.init_node("record_nav_bag")
client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
client.wait_for_server()
rospy.sleep(3.0)  # the localisation's first updates
g = move_base_goal(3.0, 4.3, 0.0)
near = {"d": 99.0}
client.send_goal(g, feedback_cb=lambda fb: near.update(
    d=math.hypot(fb.base_position.pose.position.x - 3.0, fb.base_position.pose.position.y - 4.3)))
while not rospy.is_shutdown() and near["d"] > 0.5:
    rospy.sleep(0.05)
topics = ["/scan", "/tf_static", "/sim/base_pose", "/localization/pose", "/navigator/plan", "/cmd_vel",
          "/move_base/feedback", "/move_base/result", "/move_base/status"]
rec = subprocess.Popen(["rosbag", "record", "--lz4", "-O", os.environ["OUT"]] + topics,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
client.wait_for_result(rospy.Duration(120.0))
print("record_nav_bag: result %d '%s'" % (client.get_state(), client.get_goal_status_text()))
rospy.sleep(1.0)  # the result and a last second standing
rec.send_signal(signal.SIGINT)
rec.wait()
PY
rosbag info "$out" | head -20
echo "record_nav_bag: $out (log $sim_session_log)"
