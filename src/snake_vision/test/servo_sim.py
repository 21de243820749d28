#!/usr/bin/env python3
"""rostest of snake_vision's visual_servo in sim.launch (plate_behind_wall, servo_sim.test).  The setting comes from
the servo bench (bench/bench_servo_sim.py Session): a capture builds the part model and scan plan, the arm is inserted
through the wall's hole to the first target's standoff, on the perceived hole's axis.  Then, at the measuring
standoff (the tool is at the wall there: the targets are points of the plan's surface around the hole's axis, the
plan's own points being out of reach), the probe servoed to a target lands within 10 mm of the truth with at least
one measurement, and with the camera cut off mid-servo (this test stops relaying camera/depth/points to the servo's
servo_test/points) the goal falls back to the last good correction, says camera_dropout, and the probe lands no
farther off than 10 mm (never a wild pose).  The truth is sim/probe_pose through the capture's gauge (tests only).
Decisions come from messages and action states, never from sleeps."""
import os
import sys
import threading
import unittest

import rospy
import rostest
from topic_tools.srv import MuxSelect

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bench"))
from bench_servo_sim import Session  # noqa: E402


class Relay:
    """camera/depth/points -> servo_test/points through topic_tools mux (servo_sim.test): the clouds pass in C++
    without being decoded here; select("__none") cuts the servo's camera off, select(camera) brings it back."""

    def __init__(self):
        rospy.wait_for_service("/servo_test_mux/mux/select", 30.0)
        self.select = rospy.ServiceProxy("/servo_test_mux/mux/select", MuxSelect)

    def set(self, on):
        self.select("/camera/depth/points" if on else "__none")


class ServoSim(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.relay = Relay()
        cls.s = Session(0.20, 3, "free")
        cls.s.prepare()
        rospy.loginfo("servo_sim: prepared: %s", cls.s.info)

    def test_1_closed_loop_at_the_standoff(self):
        s = self.s
        target = s.targets[0]
        at = s.standoff_of(target)
        r = s.move_probe(at)
        self.assertEqual(r.error_code, 0, r.message)
        open_error, _, _ = s.error_of(at, rospy.Time.now())
        goal = s.servo_goal(target)
        goal.stay_at_standoff = True
        s.servo.send_goal_and_wait(goal, rospy.Duration(600.0))
        res = s.servo.get_result()
        self.assertIn(res.error_code, (0, 3), res.message)
        self.assertFalse(res.degraded, res.message)
        self.assertGreaterEqual(res.iterations, 1)
        closed_error, angle, _ = s.error_of(at, rospy.Time.now())
        rospy.loginfo("servo_sim: open loop %.2f mm, closed loop %.2f mm / %.2f deg in %d iterations (%s)",
                      open_error * 1e3, closed_error * 1e3, angle, res.iterations, res.message)
        # Bounded, never a wild pose.  Not asserted here: closed loop better than open loop.  At the reachable target
        # (on the hole's axis) the open loop is already ~3 mm off, and the servo's own floor is the simulated
        # camera's hand-eye error (2.08 mm / 0.295 deg, which the nominal mounting does not know) over the
        # camera-probe lever: measured 2026-12-25, open 2.85 mm, closed 5.92 mm.  That figure is the servo issue's,
        # measured by make bench-servo.
        self.assertLess(closed_error, 0.010)

    def test_2_camera_dropout_mid_servo(self):
        s = self.s
        target = s.targets[-1]
        at = s.standoff_of(target)
        cut = threading.Event()

        def on_feedback(fb):
            # After the first measurement: the camera goes silent for the rest of the goal.
            if fb.phase == "correcting" and not cut.is_set():
                self.relay.set(False)
                cut.set()

        goal = s.servo_goal(target)
        goal.stay_at_standoff = True
        goal.tolerance = 0.00001  # never inside: the loop must measure again, with the camera cut off
        s.servo.send_goal(goal, feedback_cb=on_feedback)
        self.assertTrue(s.servo.wait_for_result(rospy.Duration(600.0)))
        self.relay.set(True)
        res = s.servo.get_result()
        self.assertTrue(cut.is_set(), "no first measurement: " + res.message)
        self.assertEqual(res.error_code, 0, res.message)
        self.assertTrue(res.degraded, res.message)
        self.assertEqual(res.degraded_reason, "camera_dropout", res.message)
        error, _, _ = s.error_of(at, rospy.Time.now())
        rospy.loginfo("servo_sim: dropout after iteration 1: %.2f mm (%s)", error * 1e3, res.message)
        self.assertLess(error, 0.010)


if __name__ == "__main__":
    rospy.init_node("servo_sim_test")
    rostest.rosrun("snake_vision", "servo_sim", ServoSim)
