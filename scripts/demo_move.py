#!/usr/bin/env python3
"""Moves the simulated arm through a short trajectory with the driver's FollowJointTrajectory action and reports
the outcome: result code, the largest tracking error seen in the feedback, and the final joint values.

Used by scripts/demo.sh after the system is up; exits 1 when the goal does not succeed.
"""
import math
import sys

import actionlib
import rospy
from snake_msgs.msg import FollowJointTrajectoryAction, FollowJointTrajectoryGoal
from trajectory_msgs.msg import JointTrajectoryPoint

JOINTS = ["feed_joint", "snake_joint_2", "snake_joint_5", "snake_joint_9", "snake_joint_13", "snake_joint_16"]
# Waypoints (feed in m, joints in deg) and their times (s): a gentle bend and back, within the 50 deg/s motor cap.
WAYPOINTS = [(4.0, [0.004, 1.5, -2.0, 2.0, -2.5, 3.0]),
             (8.0, [0.008, 3.0, -3.0, 3.5, -4.0, 5.0]),
             (14.0, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0])]


def main():
    rospy.init_node("demo_move", anonymous=True)
    client = actionlib.SimpleActionClient("snake_arm_driver/follow_joint_trajectory", FollowJointTrajectoryAction)
    if not client.wait_for_server(rospy.Duration(20.0)):
        print("demo_move: the driver's trajectory action is not available")
        return 1
    goal = FollowJointTrajectoryGoal()
    goal.trajectory.joint_names = JOINTS
    for t, values in WAYPOINTS:
        p = JointTrajectoryPoint()
        p.time_from_start = rospy.Duration(t)
        p.positions = [values[0]] + [math.radians(v) for v in values[1:]]
        goal.trajectory.points.append(p)
    worst = [0.0]

    def on_feedback(fb):
        for name, e in zip(fb.joint_names, fb.error.positions):
            if name != "feed_joint":
                worst[0] = max(worst[0], abs(e))

    print("demo_move: %d joints through %d waypoints in %.0f s" % (len(JOINTS), len(WAYPOINTS), WAYPOINTS[-1][0]))
    client.send_goal(goal, feedback_cb=on_feedback)
    if not client.wait_for_result(rospy.Duration(WAYPOINTS[-1][0] + 20.0)):
        print("demo_move: no result in time")
        return 1
    result = client.get_result()
    print("demo_move: result %d (%s), largest joint tracking error %.4f deg"
          % (result.error_code, result.error_string or "ok", math.degrees(worst[0])))
    return 0 if result.error_code == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
