#!/usr/bin/env python3
"""rostest of the inspection mission (inspection_executive) in sim.launch, plate_behind_wall.  A goal that asks for
the visual servo is refused naming it, and so are a region of interest of two corners and a line spacing or step of
the goal's own.  A mission is cancelled once its insertion moves the TRUE arm
(sim/joint_states): the result comes back preempted ("arm halted"), the true arm stands still within 0.3 s of the
cancel, and the mission's folder holds mission_log.yaml (preempted), model/ (the capture, part.pcd, surface.ply,
surface.yaml), scan_plan.yaml and run.bag (closed, with tf and the mission's feedback).  Decisions come from
messages and action states, never from sleeps."""
import glob
import os
import time
import unittest

import actionlib
import rosbag
import rospy
import rostest
import yaml
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import Point32
from snake_common.sim_testing import TrueJointsRecorder, max_joint_change_deg, wait_arm_enabled
from snake_msgs.msg import InspectAction, InspectGoal


class Recorder(TrueJointsRecorder):
    """sim/joint_states (the true arm) and the mission's feedback."""

    def __init__(self):
        super().__init__()
        self.stages = []  # (receive time, stage)

    def on_feedback(self, fb):
        with self.cond:
            if not self.stages or self.stages[-1][1] != fb.stage:
                self.stages.append((time.monotonic(), fb.stage))
            self.cond.notify_all()


class InspectionSim(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("inspection_sim_test")
        cls.rec = Recorder()
        cls.inspect = actionlib.SimpleActionClient("/inspection_executive/inspect", InspectAction)
        assert cls.inspect.wait_for_server(rospy.Duration(120.0)), "no inspection_executive/inspect"
        wait_arm_enabled()

    def test_case(self):
        # The servo is not connected to the mission yet: refused, not ignored.
        self.inspect.send_goal_and_wait(InspectGoal(scene_id="plate_behind_wall", visual_servo=True),
                                        rospy.Duration(30.0))
        self.assertEqual(self.inspect.get_state(), GoalStatus.ABORTED)
        self.assertIn("visual_servo", self.inspect.get_result().message)
        # A region of interest that is no outline, a line spacing or step of the goal's own: refused naming them.
        two = InspectGoal(scene_id="plate_behind_wall")
        two.roi.polygon.points = [Point32(x=0.0, y=0.0), Point32(x=0.01, y=0.0)]
        for goal, field in ((two, "roi.polygon: the outline needs at least 3 corners (2 given)"),
                            (InspectGoal(scene_id="plate_behind_wall", line_spacing=0.01), "line_spacing: must be 0"),
                            (InspectGoal(scene_id="plate_behind_wall", step=0.002), "step: must be 0")):
            self.inspect.send_goal_and_wait(goal, rospy.Duration(30.0))
            self.assertEqual(self.inspect.get_state(), GoalStatus.ABORTED, field)
            self.assertIn(field, self.inspect.get_result().message)

        # A mission cancelled while the insertion moves the true arm.
        self.inspect.send_goal(InspectGoal(scene_id="plate_behind_wall"), feedback_cb=self.rec.on_feedback)
        self.rec.wait_for(lambda: any(s == "inserting" for _, s in self.rec.stages), "the stage 'inserting'", 300.0)
        t_insert = [t for t, s in self.rec.stages if s == "inserting"][0]
        self.rec.wait_for(lambda: self.rec.sim and self.rec.sim[-1][0] >= t_insert, "sim/joint_states", 10.0)
        with self.rec.cond:
            start = [s for s in self.rec.sim if s[0] >= t_insert][0][1]
        self.rec.wait_for(lambda: max_joint_change_deg(self.rec.sim[-1][1], start) > 0.5,
                          "the true arm moving 0.5 deg into the insertion", 120.0)
        t_cancel = time.monotonic()
        self.inspect.cancel_goal()
        self.assertTrue(self.inspect.wait_for_result(rospy.Duration(60.0)))
        self.assertEqual(self.inspect.get_state(), GoalStatus.PREEMPTED)
        r = self.inspect.get_result()
        self.assertIn("cancelled", r.message)
        self.assertIn("arm halted", r.message)
        self.assertEqual(r.points_acquired, 0)
        self.assertGreater(r.points_planned, 0)
        # One second of true joint states after the cancel: when did the arm come to rest?
        _, t_stop = self.rec.rest_after(t_cancel)
        rospy.loginfo("inspection_sim: cancel during the insertion -> the true arm within 0.002 deg of its rest "
                      "%.1f ms after the cancel", 1e3 * t_stop)
        self.assertLess(t_stop, 0.3)

        # The folder of that inspection.
        folders = sorted(glob.glob(os.path.join(rospy.get_param("~inspection_dir"), "inspection_*")))
        self.assertTrue(folders, "no inspection folder")
        folder = folders[-1]
        with open(os.path.join(folder, "mission_log.yaml")) as f:
            log = yaml.safe_load(f)
        self.assertTrue(log["preempted"])
        self.assertFalse(log["success"])
        self.assertEqual(len(log["points"]), r.points_planned)
        self.assertTrue(all(p["not_reached"] for p in log["points"]))
        for name in ["model/merged.pcd", "model/poses.txt", "model/part.pcd", "model/surface.ply",
                     "model/surface.yaml", "scan_plan.yaml", "timing.yaml", "run.bag"]:
            self.assertTrue(os.path.isfile(os.path.join(folder, name)), name)
        with open(os.path.join(folder, "scan_plan.yaml")) as f:
            plan = yaml.safe_load(f)
        self.assertEqual(len(plan["points"]), r.points_planned)
        with open(os.path.join(folder, "model/surface.yaml")) as f:
            surface = yaml.safe_load(f)
        self.assertEqual(surface["base"]["shape"], "plane")
        self.assertLess(surface["fit"]["rms_m"], 0.002)
        with rosbag.Bag(os.path.join(folder, "run.bag")) as bag:
            topics = bag.get_type_and_topic_info().topics
        self.assertIn("/tf", topics)
        self.assertIn("/inspection_executive/inspect/feedback", topics)
        self.assertGreater(topics["/joint_states"].message_count, 100)


if __name__ == "__main__":
    rostest.rosrun("snake_inspection", "inspection_sim", InspectionSim)
