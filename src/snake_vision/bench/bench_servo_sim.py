#!/usr/bin/env python3
"""Figures of the visual servo in the running simulator (sim.launch vision:=true servo:=true), for
scripts/bench_servo.sh.  A capture with the default viewpoints builds the part model and the scan plan; the arm is
inserted through the wall's hole to the plan's standoff; then for each of --targets scan plan points (the first one
--repeats times) the probe goes to the target open loop (move_tool, KEEP_SPINE) and closed loop (visual_servo/servo_to),
each time against the simulated truth sim/probe_pose at contact.  The target lives on the model, whose frame is the
capture's reference view's FK pose: the truth is compared with the target mapped by that view's gauge (its true camera
pose sim/camera_true_pose times its FK pose^-1), as the capture test does.  sim/ is read here only (a bench).
Writes JSON to --out."""
import argparse
import json
import math
import os
import time

import actionlib
import numpy as np
import rospy
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from snake_msgs.msg import (CaptureSceneAction, CaptureSceneGoal, MoveToolAction, MoveToolGoal, ScanPlan,
                            ServoToAction, ServoToGoal)
from std_srvs.srv import Trigger
from sensor_msgs.msg import PointCloud2
from snake_common import perceived_world as world
from snake_common.sim_testing import Waiter, quat_to_matrix, to_matrix  # noqa: F401


def tf_matrix(t):
    return to_matrix(t.transform.translation, t.transform.rotation)


def matrix_to_pose(m, frame):
    p = PoseStamped()
    p.header.frame_id = frame
    p.pose.position.x, p.pose.position.y, p.pose.position.z = m[:3, 3]
    r = m[:3, :3]
    w = math.sqrt(max(0.0, 1.0 + r[0, 0] + r[1, 1] + r[2, 2])) / 2.0
    if w > 1e-6:
        x, y, z = (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), (r[1, 0] - r[0, 1]) / (4 * w)
    else:  # 180 deg turn
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = math.sqrt(max(0.0, 1.0 + r[i, i] - r[j, j] - r[k, k])) * 2
        q = [0.0, 0.0, 0.0]
        q[i] = s / 4
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
        w = (r[k, j] - r[j, k]) / s
        x, y, z = q
    p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z, p.pose.orientation.w = x, y, z, w
    return p


def angle_of(r):
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1.0) / 2.0))))


class Truth(Waiter):
    """sim/probe_pose and sim/camera_true_pose (ground truth), the servo's diagnostics."""

    def __init__(self):
        super().__init__()
        self.probe = []  # (stamp, msg)
        self.cameras = []
        self.driver_state = ""
        self.tracking = {}
        rospy.Subscriber("/sim/probe_pose", PoseStamped, self.on_probe, queue_size=50)
        rospy.Subscriber("/sim/camera_true_pose", PoseStamped, self.on_camera, queue_size=20)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=50)

    def on_probe(self, msg):
        with self.cond:
            self.probe.append(msg)
            del self.probe[:-400]
            self.cond.notify_all()

    def on_camera(self, msg):
        with self.cond:
            self.cameras.append(msg)
            del self.cameras[:-3000]

    def on_diag(self, msg):
        for s in msg.status:
            values = {kv.key: kv.value for kv in s.values}
            with self.cond:
                if s.name.endswith("snake_arm_driver: driver"):
                    self.driver_state = values.get("state", "")
                elif s.name.endswith("pose tracking"):
                    self.tracking = values
                self.cond.notify_all()

    def settled_probe(self, after, timeout=60.0):
        """The true probe once its last 20 samples after @p after span less than 0.02 mm."""
        def still():
            s = [m for m in self.probe if m.header.stamp >= after]
            if len(s) < 20:
                return False
            pts = np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in s[-20:]])
            return float(np.max(np.ptp(pts, axis=0))) < 2e-5
        self.wait_for(still, "the true probe to settle", timeout)
        with self.cond:
            return self.probe[-1]

    def camera_after(self, stamp):
        with self.cond:
            for m in self.cameras:
                if m.header.stamp >= stamp:
                    return m
        return None


class Session:
    """The servo's setting in a running sim.launch: clients, the truth, the part model with its gauge, the scan plan's
    targets, the arm inserted to the first target's standoff (the bench and the rostest share it)."""

    def __init__(self, standoff, targets, mode):
        self.standoff = standoff
        self.mode = MoveToolGoal.FREE if mode == "free" else MoveToolGoal.KEEP_SPINE
        self.truth = Truth()
        self.tf = tf2_ros.Buffer(rospy.Duration(1200.0))
        self.listener = tf2_ros.TransformListener(self.tf)
        self.capture = actionlib.SimpleActionClient("/capture/capture_scene", CaptureSceneAction)
        self.move = actionlib.SimpleActionClient("/arm_motion/move_tool", MoveToolAction)
        self.servo = actionlib.SimpleActionClient("/visual_servo/servo_to", ServoToAction)
        for c, n in ((self.capture, "capture"), (self.move, "move_tool"), (self.servo, "servo_to")):
            if not c.wait_for_server(rospy.Duration(180.0)):
                raise RuntimeError("no " + n + " server")
        self.truth.wait_for(lambda: self.truth.driver_state == "enabled", "the driver enabled", 180.0)
        self.info = {}
        self.n_targets = targets

    def prepare(self):
        """Capture (default viewpoints), gauge of the reference view, scan plan targets, insertion."""
        truth, tf = self.truth, self.tf
        captured_at = {}

        def on_capture_fb(fb):
            if fb.stage == "capturing" and fb.view not in captured_at:
                captured_at[fb.view] = rospy.Time.now()

        plans = []
        sub = rospy.Subscriber("/capture/scan_plan", ScanPlan, plans.append, queue_size=1)
        self.capture.send_goal(CaptureSceneGoal(), feedback_cb=on_capture_fb)
        self.capture.wait_for_result(rospy.Duration(900.0))
        cr = self.capture.get_result()
        if self.capture.get_state() != GoalStatus.SUCCEEDED:
            raise RuntimeError("capture failed: " + (cr.message if cr else "no result"))
        self.info["capture"] = {"views_used": cr.views_used, "fitness_rms_m": cr.fitness_rms, "message": cr.message}
        with open(os.path.join(os.path.dirname(cr.file), "poses.txt")) as f:
            lines = [line.split() for line in f if line.startswith("view ")]
        reference = next(int(v[1].split("_")[1]) for v in lines if v[3] == "1")
        cam = truth.camera_after(captured_at[reference])
        fk = tf_matrix(tf.lookup_transform("odom", "camera_depth_optical_frame", cam.header.stamp,
                                           rospy.Duration(5.0)))
        self.gauge = to_matrix(cam.pose.position, cam.pose.orientation) @ np.linalg.inv(fk)
        self.info["gauge_translation_m"] = float(
            np.linalg.norm(self.gauge[:3, 3] + self.gauge[:3, :3] @ fk[:3, 3] - fk[:3, 3]))
        truth.wait_for(lambda: bool(plans), "the scan plan", 30.0)
        sub.unregister()
        points = plans[-1].points
        plan = [to_matrix(p.pose.position, p.pose.orientation) for p in points]
        self.info["plan_points"] = len(points)
        # The hole FOUND in the arm motion server's perceived world.  (The arm's own axis is where the hole truly is;
        # the perceived hole sits some mm off it, by the camera's open-loop FK error, and the 90 mm arm with its
        # 10 mm margin has only ~13 mm to spare in the perceived 150 mm hole.)
        r = rospy.ServiceProxy("/arm_motion/capture_world", Trigger)()
        if not r.success:
            raise RuntimeError("capture_world failed: " + r.message)
        cells = world.cells_array(rospy.wait_for_message("/arm_motion/occupied_cells", PointCloud2, 20.0))
        hole = world.find_hole(cells)
        if hole is None:
            raise RuntimeError("no hole found in the %d occupied cells of the perceived world" % len(cells))
        n, c = hole["normal"], hole["centre"]
        tool_rotation = world.axis_frame(n)  # x along the hole's axis, z up
        # At the measuring standoff the tool is still at the wall (about one link beyond it): the hole lets it move
        # only ~15 mm sideways and not roll.  The plan's points lie on the weld, tens of mm off the hole's axis
        # (scene a: 45 mm below it), out of that reach.  So the targets are points of the plan's surface (the plane
        # of its points and normals, on the model) around the hole's axis, 5 mm apart, probe z into the part and x
        # as the inserted probe's.
        pts = np.array([t[:3, 3] for t in plan])
        m = np.mean([t[:3, 2] for t in plan], axis=0)
        m /= np.linalg.norm(m)
        d = float(np.mean(pts @ m))
        on_axis = c + n * ((d - c @ m) / (n @ m))
        probe_tool = tf_matrix(tf.lookup_transform("tool0", "probe", rospy.Time(0), rospy.Duration(5.0)))
        px = tool_rotation @ probe_tool[:3, 0]
        px -= (px @ m) * m
        px /= np.linalg.norm(px)
        rotation = np.stack([px, np.cross(m, px), m], axis=1)
        grid = sorted(((u, v) for u in range(-3, 4) for v in range(-3, 4)), key=lambda g: (g[0] ** 2 + g[1] ** 2, g))
        self.targets = []
        for u, v in grid[:self.n_targets]:
            t = np.eye(4)
            t[:3, :3] = rotation
            t[:3, 3] = on_axis + 0.005 * (u * rotation[:, 0] + v * rotation[:, 1])
            self.targets.append(t)
        self.target_index = np.arange(len(self.targets))
        lateral = [float(np.linalg.norm((p - c) - ((p - c) @ n) * n)) for p in pts]
        self.info["plan_points_off_the_hole_axis_m"] = [round(min(lateral), 4), round(max(lateral), 4)]
        self.info["targets_on_the_surface_at_m"] = [round(float(v), 4) for v in on_axis]
        # Into the hole: tool0 on the hole's axis at the first target's standoff, x along the axis.
        tool_goal = self.standoff_of(self.targets[0]) @ np.linalg.inv(probe_tool)
        tool_goal[:3, :3] = tool_rotation
        tool_goal[:3, 3] = c + n * ((tool_goal[:3, 3] - c) @ n)
        self.info["hole"] = {"centre_m": [float(v) for v in c], "radius_m": float(hole["radius"]),
                             "cells": len(cells)}
        self.move.send_goal_and_wait(MoveToolGoal(target=matrix_to_pose(tool_goal, "odom"),
                                                  mode=MoveToolGoal.INSERTION), rospy.Duration(900.0))
        ins = self.move.get_result()
        self.info["insertion"] = {"code": ins.error_code, "message": ins.message, "duration_s": ins.duration}
        if ins.error_code != 0:
            raise RuntimeError("insertion failed: " + ins.message)

    def standoff_of(self, target):
        s = target.copy()
        s[:3, 3] = target[:3, 3] - self.standoff * target[:3, 2]
        return s

    def error_of(self, target, after):
        """Position (m) and angle (deg) of the settled true probe against the target on the part, the true probe."""
        m = self.truth.settled_probe(after)
        t = self.tf.lookup_transform("odom", m.header.frame_id, m.header.stamp, rospy.Duration(5.0))
        true_probe = tf_matrix(t) @ to_matrix(m.pose.position, m.pose.orientation)
        on_part = self.gauge @ target
        d = np.linalg.inv(on_part) @ true_probe
        return float(np.linalg.norm(true_probe[:3, 3] - on_part[:3, 3])), angle_of(d[:3, :3]), true_probe

    def move_probe(self, pose):
        self.move.send_goal_and_wait(MoveToolGoal(target=matrix_to_pose(pose, "odom"), tip_frame="probe",
                                                  mode=self.mode), rospy.Duration(300.0))
        return self.move.get_result()

    def servo_goal(self, target):
        return ServoToGoal(target=matrix_to_pose(target, "odom"), tip_frame="probe", mode=self.mode,
                           standoff=self.standoff)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--targets", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--standoff", type=float, default=0.20)
    ap.add_argument("--scene", default="plate_behind_wall")
    ap.add_argument("--mode", choices=("free", "keep_spine"), default="free",
                    help="move_tool mode of the moves after the insertion")
    ap.add_argument("--at", choices=("contact", "standoff"), default="contact",
                    help="where the probe is compared with the truth: at contact, or at the measuring standoff "
                         "(servo_to stay_at_standoff) where arm_motion cannot reach the part")
    args = ap.parse_args()
    rospy.init_node("bench_servo_sim", disable_signals=True)
    s = Session(args.standoff, args.targets, args.mode)
    out = {"card": "none (CPU only)", "scene": args.scene}
    t_start = time.monotonic()
    s.prepare()
    out.update(s.info)
    targets, idx, servo = s.targets, s.target_index, s.servo
    runs = []
    # The first target between each of the others: its repeats are approached from different poses.
    order = []
    for i in range(1, len(targets)):
        order += [0, i] if order.count(0) < args.repeats else [i]
    order += [0] * max(0, args.repeats - order.count(0))
    out["measured_at"] = args.at
    for i in order:
        target = targets[i]
        goal_pose = target if args.at == "contact" else s.standoff_of(target)
        row = {"target": int(idx[i])}
        # open loop: move_tool to the pose as planned
        r = s.move_probe(goal_pose)
        if r.error_code == 0:
            row["open_error_m"], row["open_angle_deg"], _ = s.error_of(goal_pose, rospy.Time.now())
        else:
            row["open_message"] = r.message
        if args.at == "contact":
            s.move_probe(s.standoff_of(target))
        # closed loop
        goal = s.servo_goal(target)
        goal.stay_at_standoff = args.at == "standoff"
        servo.send_goal(goal)
        servo.wait_for_result(rospy.Duration(600.0))
        sr = servo.get_result()
        row["servo_code"], row["servo_message"] = sr.error_code, sr.message
        row["iterations"], row["servo_duration_s"], row["degraded"] = sr.iterations, sr.duration, sr.degraded
        row["standoff_error_m"] = sr.position_error
        if sr.error_code in (0, 3):
            row["abs_error_m"], row["angle_deg"], tp = s.error_of(goal_pose, rospy.Time.now())
            row["true_probe"] = tp[:3, 3].tolist()
        if args.at == "contact":
            s.move_probe(s.standoff_of(target))
        rospy.loginfo("bench_servo: %s", json.dumps(row))
        print(json.dumps(row), flush=True)
        runs.append(row)

    closed = [r for r in runs if "abs_error_m" in r]
    opened = [r for r in runs if "open_error_m" in r]
    rep = [r["true_probe"] for r in runs if r["target"] == int(idx[0]) and "true_probe" in r]
    repeat = 0.0
    if len(rep) > 1:
        c = np.mean(np.array(rep), axis=0)
        repeat = float(max(np.linalg.norm(np.array(p) - c) for p in rep))
    with s.truth.cond:
        tracking = dict(s.truth.tracking)
    out.update({
        "targets": len(set(r["target"] for r in closed)),
        "runs": len(runs),
        "closed_loop_runs": len(closed),
        "abs_error_mean_m": float(np.mean([r["abs_error_m"] for r in closed])) if closed else None,
        "abs_error_max_m": float(np.max([r["abs_error_m"] for r in closed])) if closed else None,
        "repeatability_m": repeat,
        "repeats": len(rep),
        "orientation_error_max_deg": float(np.max([r["angle_deg"] for r in closed])) if closed else None,
        "open_loop_error_mean_m": float(np.mean([r["open_error_m"] for r in opened])) if opened else None,
        "open_loop_error_max_m": float(np.max([r["open_error_m"] for r in opened])) if opened else None,
        "iterations_max": int(max(r["iterations"] for r in runs)) if runs else None,
        "time_per_target_max_s": float(max(r["servo_duration_s"] for r in closed)) if closed else None,
        "time_per_target_mean_s": float(np.mean([r["servo_duration_s"] for r in closed])) if closed else None,
        "degraded_runs": sum(1 for r in runs if r.get("degraded")),
        "tracking_rate_hz": float(tracking.get("rate [Hz]", "nan")),
        "tracking_latency_s": float(tracking.get("latency [s]", "nan")),
        "track_time_s": float(tracking.get("track time [s]", "nan")),
        "bench_wall_s": time.monotonic() - t_start,
        "runs_detail": runs,
    })
    with open(args.out, "w") as f:
        json.dump(out, f, indent=2)
    print(json.dumps({k: v for k, v in out.items() if k != "runs_detail"}, indent=2))
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
