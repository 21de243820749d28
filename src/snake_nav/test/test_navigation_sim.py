#!/usr/bin/env python3
"""rostests of snake_nav's navigator in the simulation (sim.launch scene:=plant_room navigation:=true); the simulator's
TRUE base pose (sim/base_pose) is the oracle, the product nodes never read sim/.  Decided by messages and the
simulator's state, never by sleeps.  ~mode picks the test:

- goal: a goal inside the part's wall and one off the map are aborted with their reason; a MoveBase goal at the work
  pose is reached through the doorway and docked: the true pose within ~max_position_m / ~max_heading_deg of the work
  pose; the plan was published, feedback carried the pose; the navigator subscribes to nothing under /sim/.
- lidar_loss: while the base drives to the work pose the lidar is lost (sim_lidar/fail): the goal is aborted with
  'lidar', the navigator's diagnostics go ERROR and the true base comes to a standstill.
- blocked: a goal across the south room; once the plan is published and the base moves, a box appears on the path
  (sim_lidar/obstacle: the scene config/scenes/plant_room_obstacle.yaml, not in the map); the navigator re-plans
  (replans >= 1 on its diagnostics), reaches the goal, and the true base centre never comes within ~box_clearance_m
  of the box.
"""
import math
import sys
import unittest

import actionlib
import rosgraph
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from move_base_msgs.msg import MoveBaseAction
from snake_common.sim_testing import Waiter, move_base_goal, yaw_of
from std_srvs.srv import SetBool

WORK_POSE = (3.0, 4.3, 0.0)


class NavigationSim(unittest.TestCase):
    def setUp(self):
        self.waiter = Waiter()
        self.cond = self.waiter.cond
        self.truth = None
        self.truth_history = []
        self.diag = None
        self.diag_levels = []
        self.plans = 0
        self.feedbacks = 0
        self.box = None  # (x, y, half x, half y) once placed
        self.box_distance = float("inf")
        rospy.Subscriber("sim/base_pose", PoseStamped, self.on_truth, queue_size=50)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=20)
        rospy.Subscriber("navigator/plan", rospy.AnyMsg, self.on_plan, queue_size=5)  # nav_msgs/Path
        self.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        self.assertTrue(self.client.wait_for_server(rospy.Duration(60.0)), "no move_base action server")

    def on_truth(self, msg):
        with self.cond:
            self.truth = msg
            self.truth_history.append((msg.header.stamp.to_sec(), msg.pose.position.x, msg.pose.position.y,
                                       yaw_of(msg.pose.orientation)))
            if self.box is not None:
                bx, by, hx, hy = self.box
                dx = max(0.0, abs(msg.pose.position.x - bx) - hx)
                dy = max(0.0, abs(msg.pose.position.y - by) - hy)
                self.box_distance = min(self.box_distance, math.hypot(dx, dy))
            if len(self.truth_history) > 400:
                del self.truth_history[:200]
            self.cond.notify_all()

    def on_diag(self, msg):
        for s in msg.status:
            if s.name.endswith("navigator: navigator"):
                with self.cond:
                    self.diag = s
                    self.diag_levels.append(ord(s.level) if isinstance(s.level, bytes) else s.level)
                    self.cond.notify_all()

    def on_plan(self, _msg):
        with self.cond:
            self.plans += 1
            self.cond.notify_all()

    def on_feedback(self, _fb):
        with self.cond:
            self.feedbacks += 1

    def wait_for(self, predicate, what, timeout=120.0):
        self.waiter.wait_for(predicate, what, timeout)

    def diag_value(self, key):
        for kv in self.diag.values:
            if kv.key == key:
                return kv.value
        return None

    def wait_localised(self):
        # The navigator's diagnostics OK: a scan, the map, a fresh localisation within its spread limit.
        self.wait_for(lambda: self.diag is not None and self.diag_levels[-1] == 0 and self.truth is not None,
                      "navigator diagnostics OK", timeout=90.0)

    def run_goal(self, x, y, yaw, timeout):
        self.client.send_goal(move_base_goal(x, y, yaw), feedback_cb=self.on_feedback)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(timeout)), "no result in %.0f s" % timeout)
        return self.client.get_state(), self.client.get_goal_status_text()

    def truth_error(self, x, y, yaw):
        with self.cond:
            t = self.truth
        return (math.hypot(t.pose.position.x - x, t.pose.position.y - y),
                abs(math.degrees(math.atan2(math.sin(yaw_of(t.pose.orientation) - yaw),
                                            math.cos(yaw_of(t.pose.orientation) - yaw)))))

    def standstill(self, span=0.5, eps=0.001):
        h = self.truth_history
        if not h or h[-1][0] - h[0][0] < span:
            return False
        recent = [p for p in h if p[0] >= h[-1][0] - span]
        return max(math.hypot(p[1] - recent[0][1], p[2] - recent[0][2]) for p in recent) < eps

    def test_navigation(self):
        mode = rospy.get_param("~mode")
        self.wait_localised()
        getattr(self, "check_" + mode)()

    def check_goal(self):
        # Refusals with their reason.
        state, text = self.run_goal(4.45, 4.3, 0.0, 30.0)
        rospy.loginfo("navigation_sim: goal in the wall: %s '%s'", state, text)
        self.assertEqual(state, GoalStatus.ABORTED)
        self.assertIn("obstacle", text)
        state, text = self.run_goal(30.0, 30.0, 0.0, 30.0)
        self.assertEqual(state, GoalStatus.ABORTED)
        self.assertIn("off the map", text)
        # The work pose, docked.
        t0 = rospy.Time.now()
        state, text = self.run_goal(*WORK_POSE, timeout=rospy.get_param("~goal_time_s"))
        seconds = (rospy.Time.now() - t0).to_sec()
        self.assertEqual(state, GoalStatus.SUCCEEDED, text)
        self.wait_for(self.standstill, "the base standing")
        pos, yaw = self.truth_error(*WORK_POSE)
        rospy.loginfo("navigation_sim: work pose reached in %.1f s: %.2f mm %.3f deg against the truth (%s)",
                      seconds, 1e3 * pos, yaw, text)
        self.assertLess(pos, rospy.get_param("~max_position_m"))
        self.assertLess(yaw, rospy.get_param("~max_heading_deg"))
        self.assertGreaterEqual(self.plans, 1)
        self.assertGreater(self.feedbacks, 0)
        # The navigator reads no simulator truth.
        _, subscribers, _ = rosgraph.Master("/navigation_sim").getSystemState()
        for topic, nodes in subscribers:
            if topic.startswith("/sim/"):
                self.assertNotIn("/navigator", nodes, topic)

    def check_lidar_loss(self):
        self.client.send_goal(move_base_goal(*WORK_POSE))
        with self.cond:
            start = self.truth.pose.position
        self.wait_for(lambda: math.hypot(self.truth.pose.position.x - start.x,
                                         self.truth.pose.position.y - start.y) > 0.3, "the base moving", 60.0)
        fail = rospy.ServiceProxy("sim_lidar/fail", SetBool)
        fail.wait_for_service(10.0)
        self.assertTrue(fail(True).success)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(20.0)), "goal still active after lidar loss")
        self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
        self.assertIn("lidar", self.client.get_goal_status_text())
        with self.cond:
            del self.truth_history[:]
        self.wait_for(self.standstill, "the base standing after the lidar loss", 20.0)
        self.wait_for(lambda: self.diag_levels[-1] == 2, "navigator diagnostics ERROR", 20.0)
        rospy.loginfo("navigation_sim: lidar loss: '%s', diagnostics '%s'", self.client.get_goal_status_text(),
                      self.diag.message)

    def check_blocked(self):
        goal = (4.5, -1.0, 0.0)
        self.client.send_goal(move_base_goal(*goal))
        with self.cond:
            start = self.truth.pose.position
        self.wait_for(lambda: self.plans >= 1 and math.hypot(self.truth.pose.position.x - start.x,
                                                             self.truth.pose.position.y - start.y) > 0.2,
                      "the plan and the base moving", 60.0)
        with self.cond:
            self.box = (2.0, -0.45, 0.25, 0.25)  # plant_room_obstacle.yaml late_box
        place = rospy.ServiceProxy("sim_lidar/obstacle", SetBool)
        place.wait_for_service(10.0)
        r = place(True)
        self.assertTrue(r.success, r.message)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(120.0)), "goal not finished")
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED, self.client.get_goal_status_text())
        n = len(self.diag_levels)
        self.wait_for(lambda: len(self.diag_levels) > n + 1, "fresh navigator diagnostics", 10.0)
        replans = int(self.diag_value("replans"))
        self.wait_for(self.standstill, "the base standing")
        pos, _ = self.truth_error(*goal)
        rospy.loginfo("navigation_sim: blocked path: %d re-plans, %d plans published, goal reached %.3f m from the "
                      "truth, closest approach of the base centre to the box %.3f m", replans, self.plans, pos,
                      self.box_distance)
        self.assertGreaterEqual(replans, 1)
        self.assertGreaterEqual(self.plans, 2)
        self.assertLess(pos, rospy.get_param("~goal_position_m"))
        self.assertGreater(self.box_distance, rospy.get_param("~box_clearance_m"))


if __name__ == "__main__":
    rospy.init_node("navigation_sim")
    rostest.rosrun("snake_nav", "navigation_sim", NavigationSim, sys.argv)
