#!/usr/bin/env python3
"""Figures of the arm motion server in the running simulator (plate_behind_wall, collision monitor on), for
scripts/bench_motion.sh: the SolveIk round trip (hybrid, 1,000 calls, empty seed = the latest joint_states), a free
tool move of 30 mm (final tool0 error against the target: FK of the commanded joints, reported by the server, and the
simulated truth sim/tool_pose), and --insertions insertions through the hole (and back out with --retrace): the world
captured by ~capture_world (start pose and its views), the goal found in the occupied cells (hole and plate, as the
product has no other knowledge of where the robot stands: the base may start displaced, sim.launch base_start_pose),
the contacts and minimum distance reported by sim/collisions (the TRUE arm).  Writes JSON to --out.  sim/ is read
here only (a bench).  --no-ik skips the IK round trip and the tool move (the later trials of bench_motion.sh)."""
import argparse
import json
import math
import random
import threading
import time

import numpy as np

import actionlib
import rospy
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from snake_msgs.msg import IkStatus, MoveToolAction, MoveToolGoal, MoveToolResult
from snake_msgs.srv import SolveIk, SolveIkRequest
from sensor_msgs.msg import PointCloud2
from std_srvs.srv import Trigger
from snake_common import perceived_world as world
from snake_common.sim_testing import pose_stamped


class Monitor:
    def __init__(self):
        self.lock = threading.Lock()
        self.reports = 0
        self.contacts = 0
        self.min_distance = float("inf")
        self.driver_state = ""
        self.tool = None
        rospy.Subscriber("/sim/collisions", DiagnosticStatus, self.on_collision, queue_size=50)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=50)
        rospy.Subscriber("/sim/tool_pose", PoseStamped, self.on_tool, queue_size=5)

    def on_collision(self, msg):
        v = {kv.key: kv.value for kv in msg.values}
        with self.lock:
            self.reports += 1
            self.contacts += v.get("in_collision") == "true"
            try:
                self.min_distance = min(self.min_distance, float(v.get("min_distance", "inf")))
            except ValueError:
                pass

    def on_diag(self, msg):
        for s in msg.status:
            if s.name.endswith("snake_arm_driver: driver"):
                self.driver_state = {kv.key: kv.value for kv in s.values}.get("state", "")

    def on_tool(self, msg):
        self.tool = msg


def percentile(values, q):
    s = sorted(values)
    return s[min(len(s) - 1, int(math.ceil(q * len(s))) - 1)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--ik-calls", type=int, default=1000)
    ap.add_argument("--insertions", type=int, default=1)
    ap.add_argument("--retrace", action="store_true", help="retrace out after each insertion")
    ap.add_argument("--no-ik", action="store_true", help="skip the IK round trip and the tool move")
    ap.add_argument("--base", default="0 0 0", help="the true base start pose given to sim.launch (recorded only)")
    args = ap.parse_args()
    rospy.init_node("bench_motion_sim", disable_signals=True)
    mon = Monitor()
    tf = tf2_ros.Buffer()
    tf2_ros.TransformListener(tf)
    rospy.wait_for_service("/arm_motion/solve_ik", 120.0)
    solve = rospy.ServiceProxy("/arm_motion/solve_ik", SolveIk, persistent=True)
    move = actionlib.SimpleActionClient("/arm_motion/move_tool", MoveToolAction)
    move.wait_for_server(rospy.Duration(60.0))
    end = time.monotonic() + 120.0
    while mon.driver_state != "enabled" and time.monotonic() < end:
        time.sleep(0.1)
    out = {"card": "none (CPU only)", "scene": "plate_behind_wall"}

    if not args.no_ik:
        # IK round trip: targets within 20 mm / 3 deg of the current tool0 pose, hybrid, empty seed.
        t = tf.lookup_transform("arm_mount", "tool0", rospy.Time(0), rospy.Duration(10.0)).transform
        rng = random.Random(13)
        times, ok = [], 0
        for _ in range(args.ik_calls):
            req = SolveIkRequest()
            req.solver = "hybrid"
            req.target = pose_stamped("arm_mount", t.translation.x + rng.uniform(-0.02, 0.02),
                              t.translation.y + rng.uniform(-0.02, 0.02), t.translation.z + rng.uniform(-0.02, 0.02),
                              t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w)
            t0 = time.perf_counter()
            r = solve(req)
            times.append(1e3 * (time.perf_counter() - t0))
            ok += r.status.value == IkStatus.SUCCESS
        out.update({"ik_service_calls": len(times), "ik_service_success": ok,
                    "ik_service_median_ms": round(percentile(times, 0.5), 3),
                    "ik_service_p99_ms": round(percentile(times, 0.99), 3)})

        # Free tool move 30 mm sideways: commanded error (FK, from the server) and the true error (sim/tool_pose).
        target = pose_stamped("arm_mount", t.translation.x, t.translation.y + 0.03, t.translation.z,
                      t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w)
        # sim/tool_pose is the true tool0 in the true mount (sim/arm_mount): compared with the target in arm_mount.
        target_mount = (t.translation.x, t.translation.y + 0.03, t.translation.z)
        move.send_goal_and_wait(MoveToolGoal(target=target, mode=MoveToolGoal.FREE), rospy.Duration(300.0))
        r = move.get_result()
        stamp = rospy.Time.now()
        while mon.tool is None or mon.tool.header.stamp < stamp + rospy.Duration(0.5):
            time.sleep(0.05)
        p = mon.tool.pose.position
        q = target_mount
        out.update({"tool_move_status": r.error_code, "tool_move_message": r.message,
                    "tool_move_duration_s": round(r.duration, 2),
                    "tool_move_error_fk_m": r.position_error,
                    "tool_move_error_truth_m": math.sqrt((p.x - q[0]) ** 2 + (p.y - q[1]) ** 2 + (p.z - q[2]) ** 2)})

        # Back to the start (straight arm) for the insertions.
        home = pose_stamped("arm_mount", t.translation.x, t.translation.y, t.translation.z,
                    t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w)
        move.send_goal_and_wait(MoveToolGoal(target=home, mode=MoveToolGoal.FREE), rospy.Duration(300.0))

    out["base_start_pose"] = args.base
    capture = rospy.ServiceProxy("/arm_motion/capture_world", Trigger)
    t0 = time.monotonic()
    c = capture()
    out.update({"capture_world": c.message, "capture_world_success": c.success,
                "capture_world_s": round(time.monotonic() - t0, 1)})
    cells = world.cells_array(rospy.wait_for_message("/arm_motion/occupied_cells", PointCloud2, 20.0))
    est = world.isometry(tf.lookup_transform("odom", "base_link", rospy.Time(0), rospy.Duration(10.0)).transform)
    true = world.isometry(tf.lookup_transform("odom", "sim/base_link", rospy.Time(0), rospy.Duration(10.0)).transform)
    true_from_est = true @ np.linalg.inv(est)
    counts = world.rim_coverage(world.transform_points(true_from_est, cells))
    out.update({"occupied_cells": len(cells), "rim_sectors_with_cells": sum(1 for k in counts if k > 0),
                "rim_sector_counts": counts})
    with mon.lock:
        mon.reports, mon.contacts, mon.min_distance = 0, 0, float("inf")
    trials = []
    for _ in range(args.insertions):
        found = world.insertion_goal(cells)
        if found is None:
            trials.append({"insertion": -100, "message": "no hole found in the occupied cells", "retrace": -100,
                           "planning_time_s": None})
            break
        position, q, hole = found
        centre_true = world.transform_points(true_from_est, hole["centre"][None])[0]
        goal = pose_stamped("odom", position[0], position[1], position[2], *q)
        t0 = time.monotonic()
        move.send_goal_and_wait(MoveToolGoal(target=goal, mode=MoveToolGoal.INSERTION), rospy.Duration(900.0))
        ins = move.get_result()
        wall_s = time.monotonic() - t0
        tr = tf.lookup_transform("odom", "tool0", rospy.Time(0), rospy.Duration(10.0)).transform.translation
        reached_true = world.transform_points(true_from_est, np.array([[tr.x, tr.y, tr.z]]))[0]
        trial = {"insertion": ins.error_code, "message": ins.message, "planning_time_s": ins.planning_time,
                 "min_clearance_m": ins.min_clearance, "insertion_duration_s": ins.duration,
                 "insertion_wall_s": round(wall_s, 1), "commanded_error_m": ins.position_error,
                 "hole_found_error_m": float(np.linalg.norm(centre_true[1:] - world.HOLE_CENTRE[1:])),
                 "tool0_reached_true_x_m": float(reached_true[0])}
        if args.retrace and ins.error_code == 0:
            move.send_goal_and_wait(MoveToolGoal(mode=MoveToolGoal.RETRACE), rospy.Duration(900.0))
            ret = move.get_result()
            trial.update({"retrace": ret.error_code, "retrace_message": ret.message,
                          "retrace_duration_s": ret.duration})
        trials.append(trial)
    with mon.lock:
        out.update({"sim_insertion_trials": len(trials),
                    "sim_insertion_success": sum(1 for x in trials if x["insertion"] == 0 and x.get("retrace", 0) == 0),
                    "sim_contacts": mon.contacts, "sim_collision_reports": mon.reports,
                    "sim_min_distance_m": mon.min_distance, "sim_trials": trials})
    with open(args.out, "w") as f:
        json.dump(out, f, indent=2)
    print(json.dumps(out, indent=2))
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
