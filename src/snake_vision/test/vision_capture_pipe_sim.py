#!/usr/bin/env python3
"""rostest of snake_vision's capture node in sim.launch (pipe_girth_weld).  Three views of the girth weld (the arm's
start camera pose and 20 mm to either side) are captured and registered; the merged cloud is measured against the
true outer wall of the pipe (axis along world y through x 1.75, z 1.0, radius 84 mm) after the reference view's
gauge (its true camera pose from sim/camera_true_pose, ground truth for tests only, times its FK pose^-1), and the
scan plan's probe z axes against the true inward normal.  The helpers are vision_capture_sim.py's (plate test).
Decisions come from messages and action states, never from sleeps."""
import math
import os
import time
import unittest

import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from snake_msgs.msg import CaptureSceneGoal

from vision_capture_sim import CaptureTestBase, cloud_xyz, to_matrix

AXIS_X, AXIS_Z = 1.75, 1.00  # pipe_girth_weld: the pipe's axis runs along world y through (x, z)
RADIUS = 0.084               # outer radius
CAP_HALF = 0.008             # girth weld cap half width (world y) around y = 0
CAP_HEIGHT = 0.003


class VisionCapturePipe(CaptureTestBase, unittest.TestCase):
    def test_capture(self):
        viewpoints = self.start_and_sides()
        captured_at = {}

        def on_feedback(fb):
            if fb.stage == "capturing" and fb.view not in captured_at:
                captured_at[fb.view] = rospy.Time.now()

        t0 = time.monotonic()
        self.client.send_goal(CaptureSceneGoal(viewpoints=viewpoints), feedback_cb=on_feedback)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(480.0)), "capture did not finish")
        r = self.client.get_result()
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED, r.message)
        rospy.loginfo("vision_capture_pipe: %.0f s: %s", time.monotonic() - t0, r.message)
        self.assertEqual(r.views_used, 3, r.message)
        self.assertNotIn("part model failed", r.message)
        self.assertTrue(os.path.isfile(r.file), r.file)
        folder = os.path.dirname(r.file)
        with open(os.path.join(folder, "poses.txt")) as f:
            view_lines = [line.split() for line in f if line.startswith("view ")]
        reference = next(int(v[1].split("_")[1]) for v in view_lines if v[3] == "1")
        self.rec.wait_for(lambda: self.rec.merged is not None, "the merged cloud", 30.0)
        pts = cloud_xyz(self.rec.merged)
        truth = self.rec.true_pose_after(captured_at[reference])
        self.assertIsNotNone(truth, "no sim/camera_true_pose after the reference view settled")
        fk_t = self.tf.lookup_transform("odom", "camera_depth_optical_frame", truth[0], rospy.Duration(5.0))
        gauge = truth[1] @ np.linalg.inv(to_matrix(fk_t.transform.translation, fk_t.transform.rotation))
        world = pts @ gauge[:3, :3].T + gauge[:3, 3]
        radial = np.hypot(world[:, 0] - AXIS_X, world[:, 2] - AXIS_Z) - RADIUS
        wall = (np.abs(world[:, 1]) > CAP_HALF + 0.005) & (np.abs(world[:, 1]) < 0.25) & (np.abs(radial) < 0.02) & (
            world[:, 0] < AXIS_X)
        self.assertGreater(int(np.count_nonzero(wall)), 500, "too few merged points on the pipe's wall")
        d = np.abs(radial[wall])
        rms, p95 = math.sqrt(float(np.mean(d * d))), float(np.percentile(d, 95))
        rospy.loginfo("vision_capture_pipe: %d merged points (%d on the wall): RMS %.2f mm, p95 %.2f mm from the true "
                      "outer wall", len(pts), int(np.count_nonzero(wall)), 1e3 * rms, 1e3 * p95)
        self.assertLess(rms, 0.002)
        self.assertLess(p95, 0.004)
        # The scan plan: probe z (inward normal) against the true inward normal, off the weld cap.
        self.rec.wait_for(lambda: self.rec.plan is not None, "the scan plan", 30.0)
        self.assertGreater(len(self.rec.plan.points), 0)
        worst, n = 0.0, 0
        for sp in self.rec.plan.points:
            m = gauge @ to_matrix(sp.pose.position, sp.pose.orientation)
            p, z = m[:3, 3], m[:3, 2]
            if abs(p[1]) < CAP_HALF + 0.002:
                continue
            inward = -np.array([p[0] - AXIS_X, 0.0, p[2] - AXIS_Z])
            inward /= np.linalg.norm(inward)
            worst = max(worst, math.degrees(math.acos(max(-1.0, min(1.0, float(np.dot(z, inward)))))))
            n += 1
        rospy.loginfo("vision_capture_pipe: scan plan %d points (%d off the cap), probe normal error max %.2f deg",
                      len(self.rec.plan.points), n, worst)
        self.assertGreater(n, 0)
        # The goal is 1 deg: 0.16 deg here with the cap's toes as creases where the data reach the base (11 deg without
        # creases, the cap smoothed over the 20 mm knots; 34 deg with creases at the toes of an arc through the
        # flat-topped cap, 2.3 mm out over the base metal). The bound leaves room for the toes' place against the
        # 10 mm band left out around the cap (the creases lie 1.3-1.7 mm beyond the cap's sides, the plan's lines
        # cross the band at the arm's angle error) and catches both failures.
        self.assertLess(worst, 5.0)


if __name__ == "__main__":
    rospy.init_node("vision_capture_pipe_test")
    rostest.rosrun("snake_vision", "vision_capture_pipe", VisionCapturePipe)
