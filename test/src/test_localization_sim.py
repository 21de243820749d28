#!/usr/bin/env python3
"""rostest of snake_nav's localisation in the simulation (localization_sim.test): convergence at the start and the
error against the true base pose (sim/base_pose) while driving the loop route of snake_nav's drive_route.py."""
import math
import os
import sys
import threading
import unittest

import rosgraph
import rospkg
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped

sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("snake_nav"), "scripts"))
import drive_route  # noqa: E402  (snake_nav/scripts)


class LocalizationSim(unittest.TestCase):
    def setUp(self):
        self.cond = threading.Condition()
        self.diag = None
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=20)
        self.recorder = drive_route.ErrorRecorder("sim/base_pose", "localization/pose")
        self.poses = 0
        rospy.Subscriber("localization/pose", PoseWithCovarianceStamped, self.on_pose, queue_size=20)

    def on_diag(self, msg):
        for s in msg.status:
            if s.name.endswith("localization: localization") or s.name == "localization: localization":
                with self.cond:
                    self.diag = s
                    self.cond.notify_all()

    def on_pose(self, _msg):
        with self.cond:
            self.poses += 1
            self.cond.notify_all()

    def wait_for(self, predicate, what, timeout=120.0):
        end = rospy.Time.now() + rospy.Duration(timeout)
        with self.cond:
            while not predicate():
                self.assertFalse(rospy.is_shutdown(), "shut down while waiting for " + what)
                self.assertLess(rospy.Time.now(), end, "timed out waiting for " + what)
                self.cond.wait(0.2)

    def test_converges_and_tracks_the_loop(self):
        p = lambda name: rospy.get_param("~" + name)  # noqa: E731
        # Convergence at the start: the forced updates after the initial pose (update.initial = 10) and a few more.
        self.wait_for(lambda: self.poses >= 20 and self.recorder.first_error is not None, "20 localisation poses")
        pos, yaw = self.recorder.last
        rospy.loginfo("localization_sim: at the start error %.1f mm %.2f deg", 1e3 * pos, math.degrees(yaw))
        self.assertLess(pos, p("converged_position_m"))
        self.assertLess(math.degrees(yaw), p("converged_heading_deg"))

        ok, metres = drive_route.drive("loop", speed=0.4, recorder=self.recorder, frame="map")
        self.assertTrue(ok, "the loop's waypoints were not reached")
        self.assertGreater(metres, 9.0)
        s = self.recorder.summary()
        rospy.loginfo("localization_sim: loop %.1f m: %s", metres, s)
        print("[ figures  ] localisation on the %.1f m loop: %s" % (metres, s))
        self.assertGreater(s["samples"], 100)
        self.assertLess(s["localisation_error_max_m"], p("max_position_m"))
        self.assertLess(s["heading_error_max_deg"], p("max_heading_deg"))
        self.assertLess(s["localisation_error_mean_m"], p("mean_position_m"))

        # Diagnostics: OK, with the quality values.
        self.wait_for(lambda: self.diag is not None, "the localisation's diagnostics")
        with self.cond:
            diag = self.diag
        values = {kv.key: kv.value for kv in diag.values}
        self.assertEqual(diag.level, DiagnosticStatus.OK, "%s: %s" % (diag.message, values))
        for key in ("std_xy_m", "std_yaw_deg", "fitness", "particles", "ess"):
            self.assertIn(key, values)
        self.assertGreater(float(values["fitness"]), 0.6)

        # rviz's 2D Pose Estimate: initialpose 0.1 m / 3 deg off the true pose restarts the filter, which converges
        # again with the base standing (the forced updates after an initial pose).
        truth = rospy.wait_for_message("sim/base_pose", PoseStamped, 10.0)
        yaw = drive_route.yaw_of(truth.pose.orientation) + math.radians(3.0)
        init = PoseWithCovarianceStamped()
        init.header.frame_id = "map"
        init.header.stamp = rospy.Time.now()
        init.pose.pose.position.x = truth.pose.position.x + 0.1
        init.pose.pose.position.y = truth.pose.position.y
        init.pose.pose.orientation.z = math.sin(0.5 * yaw)
        init.pose.pose.orientation.w = math.cos(0.5 * yaw)
        init.pose.covariance[0] = init.pose.covariance[7] = 0.1 ** 2
        init.pose.covariance[35] = math.radians(3.0) ** 2
        pub = rospy.Publisher("initialpose", PoseWithCovarianceStamped, queue_size=1, latch=True)
        pub.publish(init)
        initial = lambda: self.diag is not None and int(  # noqa: E731
            {kv.key: kv.value for kv in self.diag.values}.get("initial_poses", "0")) >= 1
        self.wait_for(initial, "the localisation to take the initial pose")
        with self.cond:
            seen = self.poses
        self.wait_for(lambda: self.poses >= seen + 20, "20 poses after the initial pose")
        pos, yaw_err = self.recorder.last
        rospy.loginfo("localization_sim: after initialpose error %.1f mm %.2f deg", 1e3 * pos, math.degrees(yaw_err))
        print("[ figures  ] after an initialpose 100 mm / 3 deg off: %.1f mm %.2f deg" % (1e3 * pos,
                                                                                       math.degrees(yaw_err)))
        self.assertLess(pos, p("converged_position_m"))
        self.assertLess(math.degrees(yaw_err), p("converged_heading_deg"))

        # The product node reads no ground truth.
        _, subscribers, _ = rosgraph.Master("/localization_sim").getSystemState()
        for topic, nodes in subscribers:
            if topic.startswith("/sim/"):
                self.assertNotIn("/localization", nodes, "localization subscribes to " + topic)


if __name__ == "__main__":
    rospy.init_node("localization_sim")
    rostest.rosrun("snake_system_tests", "localization_sim", LocalizationSim)
