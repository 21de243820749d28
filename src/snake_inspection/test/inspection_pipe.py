#!/usr/bin/env python3
"""rostest of a short inspection mission in sim.launch, pipe_girth_weld.  The goal's region of interest (an outline in
the x-y plane of the capture's specimen frame: 40 mm along the pipe's axis, 16 mm round it) keeps the scan plan's
points round the side-drilled hole under the weld cap.  Once the scan has moved on from its first point the
instrument emulator drops its connection (sim_instrument/drop_connection): the mission waits for ut_imaging's
reconnect (ut_imaging opens a new session) and goes on.  The result: succeeded, every point of the region acquired and coupled, each
once (mission log, and as many frames in the MFMC file as points); a defect of defects.json within 6 mm of the
hole's upper surface (the scene file is the oracle; the arm's open-loop error between the capture and the scan is the
error left, the visual servo is not in the mission); the end effector never bottomed out (sim_instrument's
diagnostics, the simulated truth); inspection_offline on the folder alone writes the same defects.json byte for
byte.  Decisions come from messages, action states and files, never from sleeps."""
import glob
import json
import math
import os
import subprocess
import time
import unittest

import actionlib
import roslib.packages
import rospy
import rostest
import yaml
from actionlib_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Point32
from snake_common.sim_testing import Waiter, wait_arm_enabled
from snake_msgs.msg import InspectAction, InspectGoal
from std_srvs.srv import Trigger

# pipe_girth_weld's side-drilled hole (scene file, specimen frame): axis along x over [-5, 5] mm at y 0, z -78 mm,
# 2 mm across: its upper surface (what the TFM images) is the line z = -79 mm.
HOLE_TOP = ((-0.005, 0.0, -0.079), (0.005, 0.0, -0.079))


def distance_to_segment(p, a, b):
    ab = [b[k] - a[k] for k in range(3)]
    t = sum((p[k] - a[k]) * ab[k] for k in range(3)) / sum(x * x for x in ab)
    t = min(1.0, max(0.0, t))
    return math.sqrt(sum((p[k] - a[k] - t * ab[k]) ** 2 for k in range(3)))


class Recorder(Waiter):
    def __init__(self):
        super().__init__()
        self.points = []  # scan points of the feedback while scanning, in order, without repeats
        self.instrument = {}
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=50)

    def on_feedback(self, fb):
        with self.cond:
            if fb.stage == "scanning" and (not self.points or self.points[-1] != fb.point):
                self.points.append(fb.point)
            self.cond.notify_all()

    def on_diag(self, msg):
        for s in msg.status:
            if s.hardware_id.startswith("sim_instrument"):
                with self.cond:
                    self.instrument = {kv.key: kv.value for kv in s.values}
                    self.cond.notify_all()


class InspectionPipe(unittest.TestCase):
    def test_short_mission(self):
        rospy.init_node("inspection_pipe_test")
        rec = Recorder()
        inspect = actionlib.SimpleActionClient("/inspection_executive/inspect", InspectAction)
        self.assertTrue(inspect.wait_for_server(rospy.Duration(120.0)), "no inspection_executive/inspect")
        wait_arm_enabled()
        rospy.wait_for_service("/sim_instrument/drop_connection", 60.0)
        drop = rospy.ServiceProxy("/sim_instrument/drop_connection", Trigger)

        goal = InspectGoal(scene_id="pipe_girth_weld")
        goal.roi.header.frame_id = "specimen"
        goal.roi.polygon.points = [Point32(x=-0.02, y=-0.008), Point32(x=0.02, y=-0.008),
                                   Point32(x=0.02, y=0.008), Point32(x=-0.02, y=0.008)]
        t0 = time.monotonic()
        inspect.send_goal(goal, feedback_cb=rec.on_feedback)
        # Mid-scan: once the scan has moved on to its second point, the instrument drops the connection.
        rec.wait_for(lambda: len(rec.points) >= 2, "the scan's second point", 600.0)
        rec.wait_for(lambda: "sessions" in rec.instrument, "sim_instrument's diagnostics", 30.0)
        sessions_before = int(rec.instrument["sessions"])
        dropped = drop()
        self.assertTrue(dropped.success, dropped.message)  # ut_imaging was connected
        self.assertTrue(inspect.wait_for_result(rospy.Duration(900.0)), "the mission did not finish")
        wall = time.monotonic() - t0
        r = inspect.get_result()
        self.assertEqual(inspect.get_state(), GoalStatus.SUCCEEDED, r.message)
        rospy.loginfo("inspection_pipe: %.0f s, %d points planned, %d acquired, %d uncoupled: %s", wall,
                      r.points_planned, r.points_acquired, r.points_uncoupled, r.message)
        self.assertGreaterEqual(r.points_planned, 6)
        self.assertLess(r.points_planned, 20)  # the region's points, not the whole plan's 56
        self.assertEqual(r.points_acquired, r.points_planned)
        self.assertEqual(r.points_uncoupled, 0)

        folders = sorted(glob.glob(os.path.join(rospy.get_param("~inspection_dir"), "inspection_*")))
        self.assertTrue(folders, "no inspection folder")
        folder = folders[-1]
        with open(os.path.join(folder, "mission_log.yaml")) as f:
            log = yaml.safe_load(f)
        self.assertTrue(log["success"])
        self.assertEqual(len(log["points"]), r.points_planned)
        for p in log["points"]:
            self.assertTrue(p["acquired"] and not p["uncoupled"], p)
            self.assertEqual(p["acquisitions"], 1, p)  # a dropped acquisition stores nothing; none doubled
        rospy.loginfo("inspection_pipe: after the drop the mission waited for the instrument %d times",
                      sum(p["reconnect_waits"] for p in log["points"]))

        with open(os.path.join(folder, "defects.json")) as f:
            defects = json.load(f)
        self.assertEqual(defects["frame_id"], "specimen")
        self.assertTrue(defects["defects"], "no defect found")
        nearest = min(distance_to_segment(d["position_m"], *HOLE_TOP) for d in defects["defects"])
        rospy.loginfo("inspection_pipe: %d defects, the nearest %.1f mm from the hole's upper surface: %s",
                      len(defects["defects"]), 1e3 * nearest,
                      [[round(1e3 * x, 1) for x in d["position_m"]] + [round(d["peak_db"], 1)]
                       for d in defects["defects"]])
        self.assertLess(nearest, 0.006)

        # The simulated truth: the end effector never bottomed out on the pipe.
        rec.wait_for(lambda: "frames bottomed out" in rec.instrument, "sim_instrument's diagnostics", 30.0)
        self.assertEqual(rec.instrument["frames bottomed out"], "0", rec.instrument)
        # ut_imaging came back in a new session after the drop, and the emulator sent one frame per point.
        self.assertGreater(int(rec.instrument["sessions"]), sessions_before, rec.instrument)
        self.assertEqual(int(rec.instrument["frames sent"]), r.points_planned, rec.instrument)

        # The folder alone: inspection_offline writes the same defect list, and finds one frame per point.
        out = os.path.join(folder, "offline_test")
        found = roslib.packages.find_node("snake_inspection", "inspection_offline")
        self.assertTrue(found, "no inspection_offline built")
        tool = subprocess.run([found[0], folder, "--out", out],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True, timeout=300)
        self.assertEqual(tool.returncode, 0, tool.stdout)
        self.assertIn("%d frames (%d coupled, 0 uncoupled)" % (r.points_planned, r.points_planned), tool.stdout)
        with open(os.path.join(folder, "defects.json")) as a, open(os.path.join(out, "defects.json")) as b:
            self.assertEqual(a.read(), b.read())


if __name__ == "__main__":
    rostest.rosrun("snake_inspection", "inspection_pipe", InspectionPipe)
