#!/usr/bin/env python3
"""Navigation to the work pose from several starts in the simulator (sim.launch scene:=plant_room navigation:=true):
for each start the base is first sent there by a plain MoveBase goal, then the work pose (3.0, 4.3, 0: docking) is
the goal; the true base pose (sim/base_pose) after docking gives the final position and heading error, the time is
from the work-pose goal to its result.  The localisation error (localization/pose against sim/base_pose at equal
stamps, drive_route.ErrorRecorder) is recorded over the whole run.  Prints JSON; --out FILE writes it; --lidar FILE
merges bench_lidar's range noise figures (bench-lidar) under "lidar".  A leg the navigator aborts because the base
does not follow cmd_vel (the base driver latched a fault: on a loaded machine the simulated bus can miss its real
time) is retried once after base_driver/recover; the row counts it in driver_recoveries.

Usage: bench_nav.py [--out FILE] [--lidar lidar.json] [--starts N]
"""
import argparse
import json
import math
import os
import sys
import threading

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped
from move_base_msgs.msg import MoveBaseAction
from snake_common.sim_testing import move_base_goal
from std_srvs.srv import Trigger

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import drive_route  # noqa: E402

WORK_POSE = (3.0, 4.3, 0.0)
# Starts in the south room, 5.2 to 6.3 m from the work pose and out of sight of the part (x, y, yaw deg).
STARTS = [(0.0, 0.0, 0.0), (4.5, -1.0, 90.0), (1.0, -1.5, 180.0), (5.5, -1.5, 45.0), (-1.0, 0.5, -90.0)]


class Truth:
    def __init__(self):
        self.cond = threading.Condition()
        self.history = []
        rospy.Subscriber("sim/base_pose", PoseStamped, self.on_pose, queue_size=50)

    def on_pose(self, msg):
        with self.cond:
            self.history.append((msg.header.stamp.to_sec(), msg.pose.position.x, msg.pose.position.y,
                                 drive_route.yaw_of(msg.pose.orientation)))
            if len(self.history) > 400:
                del self.history[:200]
            self.cond.notify_all()

    def wait_standstill(self, span=0.5, eps=0.0005, timeout=20.0):
        """Waits until the true base moved less than eps over span s (simulator state); returns the last pose."""
        end = rospy.Time.now() + rospy.Duration(timeout)
        with self.cond:
            del self.history[:]
            while not rospy.is_shutdown() and rospy.Time.now() < end:
                h = self.history
                if h and h[-1][0] - h[0][0] >= span:
                    recent = [p for p in h if p[0] >= h[-1][0] - span]
                    if max(math.hypot(p[1] - recent[0][1], p[2] - recent[0][2]) for p in recent) < eps:
                        return h[-1]
                self.cond.wait(0.2)
            return self.history[-1] if self.history else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="")
    ap.add_argument("--lidar", default="")
    ap.add_argument("--starts", type=int, default=len(STARTS))
    args = ap.parse_args(rospy.myargv()[1:])
    rospy.init_node("bench_nav")
    truth = Truth()
    recorder = drive_route.ErrorRecorder("sim/base_pose", "localization/pose")
    client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
    if not client.wait_for_server(rospy.Duration(90.0)):
        sys.exit("bench_nav: no move_base action server")
    # Wait for the localisation (the first poses at equal stamps with the truth).
    end = rospy.Time.now() + rospy.Duration(90.0)
    while recorder.first_error is None and rospy.Time.now() < end and not rospy.is_shutdown():
        rospy.sleep(0.2)
    rospy.sleep(2.0)  # the localisation's forced updates at the start
    recorder.recording = True
    recover = rospy.ServiceProxy("base_driver/recover", Trigger)

    def leg(goal, timeout, row):
        """One MoveBase goal; retried once after base_driver/recover when the base did not follow cmd_vel."""
        for attempt in range(2):
            client.send_goal(goal)
            finished = client.wait_for_result(rospy.Duration(timeout))
            state, text = client.get_state(), client.get_goal_status_text()
            if attempt == 0 and state == GoalStatus.ABORTED and "does not follow cmd_vel" in text:
                r = recover()
                row["driver_recoveries"] = row.get("driver_recoveries", 0) + 1
                rospy.logwarn("bench_nav: %s; base_driver/recover: %s", text, r.message)
                continue
            return finished, state, text
        return finished, state, text

    rows = []
    for k, (sx, sy, syaw) in enumerate(STARTS[:args.starts]):
        row = {"start": [sx, sy, syaw]}
        if k > 0 or math.hypot(sx, sy) > 0.01 or abs(syaw) > 0.01:
            _, state, text = leg(move_base_goal(sx, sy, math.radians(syaw)), 180.0, row)
            if state != GoalStatus.SUCCEEDED:
                row.update({"success": False, "reason": "start not reached: " + text})
                rows.append(row)
                continue
            truth.wait_standstill()
        t0 = rospy.Time.now()
        finished, state, text = leg(move_base_goal(*WORK_POSE), 240.0, row)
        seconds = (rospy.Time.now() - t0).to_sec()
        p = truth.wait_standstill()
        pos = math.hypot(p[1] - WORK_POSE[0], p[2] - WORK_POSE[1])
        yaw = abs(math.degrees(drive_route.wrap(p[3] - WORK_POSE[2])))
        ok = finished and state == GoalStatus.SUCCEEDED and pos <= 0.005 and yaw <= 0.2
        row.update({"success": ok, "time_s": round(seconds, 2), "final_position_error_m": round(pos, 5),
                    "final_heading_error_deg": round(yaw, 4), "result": text})
        rospy.loginfo("bench_nav: start %d %s: %s in %.1f s, %.2f mm %.3f deg (%s)", k + 1, row["start"],
                      "ok" if ok else "FAILED", seconds, 1e3 * pos, yaw, text)
        rows.append(row)
    recorder.recording = False
    loc = recorder.summary()
    done = [r for r in rows if "time_s" in r]
    out = {
        "starts": len(rows),
        "successes": sum(1 for r in rows if r["success"]),
        "final_position_error_max_m": max((r["final_position_error_m"] for r in done), default=None),
        "final_heading_error_max_deg": max((r["final_heading_error_deg"] for r in done), default=None),
        "localisation_error_max_m": loc.get("localisation_error_max_m"),
        "localisation": loc,
        "time_max_s": max((r["time_s"] for r in done), default=None),
        "goal_tolerance": {"position_m": 0.005, "heading_deg": 0.2},
        "rows": rows,
    }
    if args.lidar and os.path.exists(args.lidar):
        with open(args.lidar) as f:
            out["lidar"] = json.load(f)
    text = json.dumps(out, indent=2)
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")
    sys.exit(0 if out["successes"] == out["starts"] else 1)


if __name__ == "__main__":
    main()
