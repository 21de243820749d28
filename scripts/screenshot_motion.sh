#!/usr/bin/env bash
# rviz screenshot of the arm motion server under Xvfb -> docs/images/arm_motion_rviz.png: sim.launch
# (plate_behind_wall), ~capture_world (the start pose and its views) into the world model, the goal found in the
# occupied cells, an insertion through the 150 mm hole; once the arm is in the hole rviz
# (src/snake_ik/config/arm_motion.rviz: robot at half alpha, scene, current and planned spine with committed / virtual
# parts, planned tip path, occupied cells) is started on a virtual screen and captured (`make screenshot-motion`).
# Usage: scripts/screenshot_motion.sh [OUT.png]   (needs a built workspace, xvfb-run, rviz, ImageMagick's import;
#        RVIZ_CONFIGS="a.rviz b.rviz" for more than one view of the same scene)
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
# shellcheck source=scripts/sim_session.sh
source scripts/sim_session.sh
sim_session_env devel/setup.bash
out="$(realpath -m "${1:-$root/docs/images/arm_motion_rviz.png}")"
mkdir -p "$(dirname "$out")"
sim_session_private screenshot_motion shot
sim_session_start lidar:=false
python3 - <<'PY'
import actionlib
import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import PointCloud2
from snake_common import perceived_world as world
from snake_common.sim_testing import wait_arm_enabled
from snake_msgs.msg import MoveToolAction, MoveToolGoal
from std_srvs.srv import Trigger
rospy.init_node("screenshot_motion", disable_signals=True)
rospy.wait_for_service("/arm_motion/capture_world", 120.0)
move = actionlib.SimpleActionClient("/arm_motion/move_tool", MoveToolAction)
move.wait_for_server(rospy.Duration(60.0))
wait_arm_enabled()
print(rospy.ServiceProxy("/arm_motion/capture_world", Trigger)().message)
cells = world.cells_array(rospy.wait_for_message("/arm_motion/occupied_cells", PointCloud2, 20.0))
position, q, hole = world.insertion_goal(cells)
goal = PoseStamped()
goal.header.frame_id = "odom"
goal.pose.position.x, goal.pose.position.y, goal.pose.position.z = position
goal.pose.orientation.x, goal.pose.orientation.y, goal.pose.orientation.z, goal.pose.orientation.w = q
move.send_goal_and_wait(MoveToolGoal(target=goal, mode=MoveToolGoal.INSERTION), rospy.Duration(900.0))
print("insertion:", move.get_result().error_code, move.get_result().message)
PY
# RVIZ_CONFIGS (space-separated, default the package's view): one picture per config, OUT for the first, OUT_2.png ...
# shellcheck disable=SC2086
sim_session_rviz_shots "$out" ${RVIZ_CONFIGS:-src/snake_ik/config/arm_motion.rviz}
echo "screenshot_motion: log $sim_session_log"
