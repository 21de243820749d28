#!/usr/bin/env python3
"""rostest of snake_vision's capture node in sim.launch (plate_behind_wall).  Bad viewpoints are refused naming them
before the arm moves; a capture of three views in front of the wall (the start pose and 20 mm to either side; the
camera sees the plate through the wall's hole) succeeds, the merged cloud lies on the true plate face, the files are
written and the part model's scan plan is published.  The merged cloud's frame is the reference view's FK pose (the
arm's open-loop error is a gauge no registration can remove): the test measures the cloud after mapping it by the
reference view's true camera pose (sim/camera_true_pose, ground truth for tests only) times its FK pose^-1.
Decisions come from messages and action states, never from sleeps."""
import math
import os
import time
import unittest

import actionlib
import numpy as np
import rospy
import rostest
import tf2_ros
import yaml
from actionlib_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import PointCloud2
from snake_msgs.msg import CaptureSceneAction, CaptureSceneGoal, CaptureView, ScanPlan
from snake_common.sim_testing import Waiter, cloud_xyz, quat_to_matrix, to_matrix  # noqa: F401
from std_srvs.srv import Trigger

PLATE_FACE_X = 1.80  # plate_behind_wall: the plate's front face (world x), 300 mm along y, 200 mm along z at 1.0 m
WELD_HALF = 0.007    # weld cap half width (world z) around z = 1.0


class Recorder(Waiter):
    def __init__(self):
        super().__init__()
        self.true_poses = []  # (stamp, 4x4)
        self.merged = None
        self.plan = None
        self.views = []  # CaptureView messages
        self.driver_state = ""
        rospy.Subscriber("/sim/camera_true_pose", PoseStamped, self.on_true, queue_size=20)
        rospy.Subscriber("/capture/merged_cloud", PointCloud2, self.on_merged, queue_size=1)
        rospy.Subscriber("/capture/scan_plan", ScanPlan, self.on_plan, queue_size=1)
        rospy.Subscriber("/capture/views", CaptureView, self.on_view, queue_size=10)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=50)

    def on_true(self, msg):
        with self.cond:
            self.true_poses.append((msg.header.stamp, to_matrix(msg.pose.position, msg.pose.orientation)))
            if len(self.true_poses) > 5000:
                del self.true_poses[:2500]

    def on_merged(self, msg):
        with self.cond:
            self.merged = msg
            self.cond.notify_all()

    def on_plan(self, msg):
        with self.cond:
            self.plan = msg
            self.cond.notify_all()

    def on_view(self, msg):
        with self.cond:
            self.views.append(msg)
            self.cond.notify_all()

    def on_diag(self, msg):
        for s in msg.status:
            if s.name.endswith("snake_arm_driver: driver"):
                values = {kv.key: kv.value for kv in s.values}
                with self.cond:
                    self.driver_state = values.get("state", "")
                    self.cond.notify_all()

    def true_pose_after(self, stamp):
        with self.cond:
            for s, m in self.true_poses:
                if s >= stamp:
                    return s, m
        return None


class CaptureTestBase:
    """The capture action client, the recorder, tf and the start camera pose (shared with the pipe test)."""

    @classmethod
    def setUpClass(cls):
        cls.rec = Recorder()
        cls.tf = tf2_ros.Buffer(rospy.Duration(600.0))
        cls.tf_listener = tf2_ros.TransformListener(cls.tf)
        cls.client = actionlib.SimpleActionClient("/capture/capture_scene", CaptureSceneAction)
        assert cls.client.wait_for_server(rospy.Duration(120.0)), "no /capture/capture_scene"
        cls.rec.wait_for(lambda: cls.rec.driver_state == "enabled", "the driver enabled", 120.0)

    def camera_pose(self):
        t = self.tf.lookup_transform("odom", "camera_depth_optical_frame", rospy.Time(0), rospy.Duration(10.0))
        p = PoseStamped()
        p.header.frame_id = "odom"
        p.pose.position.x, p.pose.position.y, p.pose.position.z = (t.transform.translation.x,
                                                                     t.transform.translation.y,
                                                                     t.transform.translation.z)
        p.pose.orientation = t.transform.rotation
        return p

    def start_and_sides(self):
        """The start camera pose and the same 20 mm to either side along world y."""
        viewpoints = []
        for dy in (0.0, 0.02, -0.02):
            p = self.camera_pose()
            p.pose.position.y += dy
            viewpoints.append(p)
        return viewpoints


class VisionCapture(CaptureTestBase, unittest.TestCase):
    def test_1_bad_viewpoints_refused(self):
        good = self.camera_pose()
        bad = self.camera_pose()
        bad.pose.position.y = float("nan")
        self.client.send_goal_and_wait(CaptureSceneGoal(viewpoints=[good, bad]), rospy.Duration(60.0))
        self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
        r = self.client.get_result()
        self.assertFalse(r.success)
        self.assertIn("viewpoints[1].pose.position", r.message)
        unknown = self.camera_pose()
        unknown.header.frame_id = "no_such_frame"
        self.client.send_goal_and_wait(CaptureSceneGoal(viewpoints=[unknown]), rospy.Duration(60.0))
        self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
        self.assertIn("viewpoints[0].header.frame_id", self.client.get_result().message)
        self.assertIn("no_such_frame", self.client.get_result().message)

    def test_2_capture(self):
        viewpoints = self.start_and_sides()
        unreachable = self.camera_pose()
        unreachable.pose.position.x = 8.0  # out of the arm's reach: its move fails, the view is left out
        viewpoints.append(unreachable)
        stages = []
        captured_at = {}  # view -> ros time when its capture stage began (the arm has settled there)

        def on_feedback(fb):
            stages.append((fb.stage, fb.view))
            if fb.stage == "capturing" and fb.view not in captured_at:
                captured_at[fb.view] = rospy.Time.now()

        t0 = time.monotonic()
        self.client.send_goal(CaptureSceneGoal(viewpoints=viewpoints), feedback_cb=on_feedback)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(480.0)), "capture did not finish")
        wall = time.monotonic() - t0
        r = self.client.get_result()
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED, r.message)
        self.assertTrue(r.success)
        rospy.loginfo("vision_capture: %.0f s: %s", wall, r.message)
        self.assertEqual(r.views_used, 3, r.message)
        self.assertIn("view_003: move failed", r.message)
        self.assertGreater(r.fitness_rms, 0.0)
        self.assertLess(r.fitness_rms, 0.005)
        self.assertEqual(r.cloud_topic, "/capture/merged_cloud")
        for stage in ("moving", "settling", "capturing", "registering", "merging"):
            self.assertIn(stage, [s for s, _ in stages])
        # Files: merged.pcd, one PCD per view, poses.txt with a line per view.
        self.assertTrue(os.path.isfile(r.file), r.file)
        folder = os.path.dirname(r.file)
        with open(os.path.join(folder, "poses.txt")) as f:
            view_lines = [line.split() for line in f if line.startswith("view ")]
        self.assertEqual(len(view_lines), 3)
        for v in view_lines:
            self.assertTrue(os.path.isfile(os.path.join(folder, v[2])), v[2])
        reference = next(int(v[1].split("_")[1]) for v in view_lines if v[3] == "1")
        # capture/views: each captured view once (what a bag of the capture holds), its FK pose the one of poses.txt.
        self.rec.wait_for(lambda: len({v.id for v in self.rec.views if v.viewpoints == 4}) == 3, "3 capture/views", 30.0)
        published = {v.id: v for v in self.rec.views if v.viewpoints == 4}
        for v in view_lines:
            m = published[v[1]]
            self.assertEqual(m.header.frame_id, "odom")
            self.assertEqual(m.cloud.header.frame_id, "camera_depth_optical_frame")
            self.assertGreater(m.cloud.width * m.cloud.height, 1000)
            fk = [float(x) for x in v[4:7]]
            self.assertAlmostEqual(m.fk_pose.position.x, fk[0], places=6)
            self.assertAlmostEqual(m.fk_pose.position.y, fk[1], places=6)
            self.assertAlmostEqual(m.fk_pose.position.z, fk[2], places=6)
        # The merged cloud (latched) against the plate face, through the reference view's gauge.
        self.rec.wait_for(lambda: self.rec.merged is not None, "the merged cloud", 30.0)
        self.assertEqual(self.rec.merged.header.frame_id, "odom")
        pts = cloud_xyz(self.rec.merged)
        self.assertGreater(len(pts), 1000)
        truth = self.rec.true_pose_after(captured_at[reference])
        self.assertIsNotNone(truth, "no sim/camera_true_pose after the reference view settled")
        fk_t = self.tf.lookup_transform("odom", "camera_depth_optical_frame", truth[0], rospy.Duration(5.0))
        fk = to_matrix(fk_t.transform.translation, fk_t.transform.rotation)
        gauge = truth[1] @ np.linalg.inv(fk)
        rospy.loginfo("vision_capture: reference view_%03d FK camera error %.1f mm", reference,
                      1e3 * np.linalg.norm(gauge[:3, 3] + gauge[:3, :3] @ fk[:3, 3] - fk[:3, 3]))
        world = pts @ gauge[:3, :3].T + gauge[:3, 3]
        face = world[(np.abs(world[:, 1]) < 0.13) & (np.abs(world[:, 2] - 1.0) > WELD_HALF + 0.005) &
                     (np.abs(world[:, 2] - 1.0) < 0.09) & (np.abs(world[:, 0] - PLATE_FACE_X) < 0.03)]
        self.assertGreater(len(face), 500, "too few merged points on the plate face")
        d = np.abs(face[:, 0] - PLATE_FACE_X)
        rms, p95 = math.sqrt(float(np.mean(d * d))), float(np.percentile(d, 95))
        rospy.loginfo("vision_capture: %d merged points (%d on the plate face): RMS %.2f mm, p95 %.2f mm from the "
                      "true face", len(pts), len(face), 1e3 * rms, 1e3 * p95)
        self.assertLess(rms, 0.002)
        self.assertLess(p95, 0.004)
        # The part model: a scan plan on the plate.
        self.rec.wait_for(lambda: self.rec.plan is not None, "the scan plan", 30.0)
        self.assertGreater(len(self.rec.plan.points), 0)
        rospy.loginfo("vision_capture: scan plan %d points, spacing %.1f mm, step %.2f mm",
                      len(self.rec.plan.points), 1e3 * self.rec.plan.line_spacing, 1e3 * self.rec.plan.step)
        # tf specimen from the fitted part: on the plate face below the weld cap's crest, z into the plate (world +x),
        # x along the weld (world y), like the scene's specimen frame.
        st = self.tf.lookup_transform("odom", "specimen", rospy.Time(0), rospy.Duration(10.0))
        sm = gauge @ to_matrix(st.transform.translation, st.transform.rotation)
        rospy.loginfo("vision_capture: specimen origin (%.4f, %.4f, %.4f), z . x_world %.5f, x . y_world %.5f",
                      sm[0, 3], sm[1, 3], sm[2, 3], sm[0, 2], sm[1, 0])
        self.assertLess(abs(sm[0, 3] - PLATE_FACE_X), 0.0015)
        # Along the face the origin is the region centre given in the model's frame (the gauge shifts it on the part).
        self.assertLess(abs(st.transform.translation.y), 0.005)
        self.assertLess(abs(st.transform.translation.z - 1.0), 0.005)
        self.assertGreater(sm[0, 2], math.cos(math.radians(3.0)))
        self.assertGreater(abs(sm[1, 0]), math.cos(math.radians(3.0)))

    def test_3_default_viewpoints(self):
        """No viewpoints: the default set of config/vision_capture.yaml around the plate (0.48 m, +-2.5 deg)."""
        self.client.send_goal(CaptureSceneGoal())
        self.assertTrue(self.client.wait_for_result(rospy.Duration(480.0)), "capture did not finish")
        r = self.client.get_result()
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED, r.message)
        rospy.loginfo("vision_capture: default viewpoints: %s", r.message)
        self.assertGreaterEqual(r.views_used, 2, r.message)
        self.assertTrue(os.path.isfile(r.file), r.file)
        if r.views_used < 3:
            return
        # The views turn the tool by 2.5 deg: the mounting is estimated and ~save_hand_eye either writes it into the
        # calibration file the node's ~hand_eye_file reads (output_dir/hand_eye.yaml here), a valid one, or refuses an
        # estimate too far from the mounting in use (2.5 deg turns tell it badly), naming why.
        self.assertIn("hand-eye from", r.message)
        rospy.wait_for_service("/capture/save_hand_eye", 10.0)
        answer = rospy.ServiceProxy("/capture/save_hand_eye", Trigger)()
        rospy.loginfo("vision_capture: save_hand_eye: %s", answer.message)
        if not answer.success:
            self.assertIn("not saved", answer.message)
            return
        path = answer.message.split(":")[0]
        self.assertTrue(os.path.isfile(path), path)
        with open(path) as f:
            h = yaml.safe_load(f)["hand_eye"]
        self.assertEqual(h["parent"], "tool0")
        self.assertEqual(h["child"], "camera_depth_optical_frame")
        self.assertEqual(len(h["xyz"]), 3)
        self.assertTrue(all(math.isfinite(v) for v in h["xyz"]))
        self.assertAlmostEqual(float(np.linalg.norm(h["quaternion_xyzw"])), 1.0, places=6)


if __name__ == "__main__":
    rospy.init_node("vision_capture_test")
    rostest.rosrun("snake_vision", "vision_capture", VisionCapture)
