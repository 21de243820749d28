#!/usr/bin/env python3
"""Soak test of the simulated robot (run by scripts/soak.sh against a running launch/sim.launch).

For --duration seconds: one ut_imaging ~acquire every --acquire-period s, one arm trajectory every
--trajectory-period s (small moves of a few joints, targets within +-(--max-target-deg), through the driver's
FollowJointTrajectory action), while it records
  - unprompted faults: every entry of a driver's status (snake_arm_driver: ..., base_driver: ...) into ERROR on
    /diagnostics, with its message (nothing here provokes one); after a fault of the arm driver it calls ~recover
    so that the run goes on measuring.  A motor's "not answering" (its reply missed in the cycle of that report,
    which the driver tolerates up to max_missed_cycles in a row) is counted apart as a missed-reply report, with
    the driver's own count of missed replies; the driver's fault "motor N stopped answering (3 cycles)" is a fault;
  - the simulator's own real-time reports: its statuses ("sim_can_bus: ...", "sim_arm_plant: ...", ...) at WARN or
    ERROR, i.e. the simulator saying it could not keep real time;
  - trajectories sent / succeeded (with the failures' messages), acquisitions ok / failed;
  - the largest |true joint angle| of the snake joints on sim/joint_states (deg);
  - each node's CPU share and RSS over a window at the start and at the end (node_usage.py, --launch-pid).
Prints one JSON object (also to --json) and, with --junit, writes a JUnit file with one test case per criterion.
Exit status 0 when every criterion holds: no unprompted fault, every trajectory succeeded, no acquisition failed,
max true joint <= --max-true-deg, RSS flat (growth <= --rss-growth-mib per node).
"""
import argparse
import json
import math
import os
import random
import sys
import threading
import time
from xml.sax.saxutils import escape

import actionlib
import rosgraph
import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from sensor_msgs.msg import JointState
from snake_msgs.msg import FollowJointTrajectoryAction, FollowJointTrajectoryGoal
from snake_msgs.srv import AcquireFrame, AcquireFrameRequest
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectoryPoint

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import node_usage  # noqa: E402

DRIVER_PREFIXES = ("snake_arm_driver:", "base_driver:")
SIM_PREFIXES = ("sim_can_bus:", "sim_base_can_bus:", "sim_arm_plant:", "sim_base_plant:")
ARM_DRIVER_STATUS = "snake_arm_driver: driver"
MOVED_JOINTS = ["snake_joint_2", "snake_joint_5", "snake_joint_8", "snake_joint_11", "snake_joint_14",
                "snake_joint_16"]


class Recorder:
    """What the subscriptions saw (callbacks run on rospy's threads)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.levels = {}          # status name -> last level
        self.faults = []          # unprompted driver faults: {t, name, message}
        self.missed = []          # a motor's "not answering" for one report (a missed reply, tolerated): {t, name}
        self.sim_reports = {}     # simulator status name -> {reports at WARN / ERROR, last such message}
        self.sim_last = {}        # simulator status name -> its last level, message and values
        self.sim_late = []        # each simulator report at WARN / ERROR, with its time (to line up with faults)
        self.driver_bus = {}      # a driver's bus status -> its last values
        self.arm_state = None
        self.arm_values = {}
        self.max_true = 0.0
        self.max_true_joint = ""
        self.true_messages = 0
        self.t0 = time.monotonic()

    def on_diagnostics(self, msg):
        with self.lock:
            for st in msg.status:
                level = st.level
                previous = self.levels.get(st.name, DiagnosticStatus.OK)
                self.levels[st.name] = level
                if st.name == ARM_DRIVER_STATUS:
                    self.arm_values = {kv.key: kv.value for kv in st.values}
                    self.arm_state = self.arm_values.get("state")
                if st.name.startswith(DRIVER_PREFIXES) and level == DiagnosticStatus.ERROR and previous != level:
                    entry = {"t": round(time.monotonic() - self.t0, 2), "name": st.name, "message": st.message}
                    if ": motor " in st.name and st.message == "not answering":
                        self.missed.append(entry)
                    else:
                        self.faults.append(entry)
                if st.name.startswith(SIM_PREFIXES):
                    self.sim_last[st.name] = {"level": int(level), "message": st.message,
                                              "values": {kv.key: kv.value for kv in st.values}}
                    if DiagnosticStatus.WARN <= level <= DiagnosticStatus.ERROR:
                        r = self.sim_reports.setdefault(st.name, {"reports": 0, "message": ""})
                        r["reports"] += 1
                        r["message"] = st.message
                        if len(self.sim_late) < 200:
                            self.sim_late.append({"t": round(time.monotonic() - self.t0, 2), "name": st.name,
                                                  "message": st.message})
                if st.name.startswith(DRIVER_PREFIXES) and st.name.endswith(": bus"):
                    self.driver_bus[st.name] = {kv.key: kv.value for kv in st.values}

    def on_true_joints(self, msg):
        worst, joint = 0.0, ""
        for name, q in zip(msg.name, msg.position):
            if name.startswith("snake_joint_") and abs(q) > worst:
                worst, joint = abs(q), name
        with self.lock:
            self.true_messages += 1
            if worst > self.max_true:
                self.max_true, self.max_true_joint = worst, joint


def wait_for(predicate, timeout, step=0.2):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if predicate():
            return True
        time.sleep(step)
    return predicate()


class Acquirer(threading.Thread):
    """Calls ~acquire every period (its own thread: an acquisition must not delay the trajectories)."""

    def __init__(self, period, stop_at):
        super().__init__(daemon=True)
        self.period, self.stop_at = period, stop_at
        self.ok = 0
        self.failed = []
        self.durations = []
        self.proxy = rospy.ServiceProxy("/ut_imaging/acquire", AcquireFrame)

    def run(self):
        next_t = time.monotonic()
        index = 0
        while not rospy.is_shutdown() and time.monotonic() < self.stop_at:
            start = time.monotonic()
            try:
                reply = self.proxy(AcquireFrameRequest(scan_point_index=index, store=False))
                if reply.success:
                    self.ok += 1
                else:
                    self.failed.append(reply.message)
            except (rospy.ServiceException, rospy.ROSException) as e:
                self.failed.append(str(e))
            self.durations.append(time.monotonic() - start)
            index += 1
            next_t += self.period
            time.sleep(max(0.0, next_t - time.monotonic()))


class UsageSampler(threading.Thread):
    """Takes a node_usage sample at each of the given monotonic times (the start and end windows)."""

    def __init__(self, nodes, times):
        super().__init__(daemon=True)
        self.nodes, self.times, self.samples = nodes, times, []

    def run(self):
        for t in self.times:
            time.sleep(max(0.0, t - time.monotonic()))
            self.samples.append(node_usage.sample(self.nodes))


class RssSampler(threading.Thread):
    """Each node's RSS (MiB) every period, so that growth can be told from a frame buffer that comes and goes.

    The instrument emulator and ut_imaging hold a frame-sized buffer only while they work on a frame (their RSS
    swings by ~30 MiB with each acquisition), so one sample per window says nothing, and neither does the median: on a
    loaded machine a frame takes longer, the buffer is held for more of the window and the median jumps by a whole
    frame.  growth() compares each window's floor (its lowest sample: the RSS between frames), which a leak raises and
    a buffer that comes and goes does not.
    """

    def __init__(self, nodes, period, stop_at):
        super().__init__(daemon=True)
        self.nodes, self.period, self.stop_at = nodes, period, stop_at
        self.samples = []  # (monotonic time, {node: rss MiB})
        self.lock = threading.Lock()

    def run(self):
        while time.monotonic() < self.stop_at:
            s = node_usage.sample(self.nodes)
            with self.lock:
                self.samples.append((s["t"], {n: p[2] / 1024.0 for n, p in s["procs"].items()}))
            time.sleep(max(0.0, min(self.period, self.stop_at - time.monotonic())))

    def _window(self, name, t0, t1):
        with self.lock:
            values = [v[name] for t, v in self.samples if t0 <= t <= t1 and name in v]
        return min(values) if values else None

    def growth(self, start_window, end_window):
        """{node: lowest RSS over end_window - lowest over start_window (MiB)} for every node sampled in both."""
        out = {}
        for name in sorted(self.nodes):
            a, b = self._window(name, *start_window), self._window(name, *end_window)
            if a is not None and b is not None:
                out[name] = round(b - a, 1)
        return out

    def series(self, t_begin, step):
        """{"t_s": [...], node: [median MiB per step]} for the nodes whose RSS changed at all."""
        with self.lock:
            last = self.samples[-1][0] if self.samples else t_begin
        times = [t_begin + k * step for k in range(int((last - t_begin) // step) + 1)]
        out = {"t_s": [round(t - t_begin) for t in times]}
        for name in sorted(self.nodes):
            values = [self._window(name, t, t + step) for t in times]
            values = [round(v, 1) if v is not None else None for v in values]
            if len(set(values)) > 1:
                out[name] = values
        return out


def trajectory_goal(rng, max_deg, move_s):
    goal = FollowJointTrajectoryGoal()
    goal.trajectory.joint_names = list(MOVED_JOINTS)
    p = JointTrajectoryPoint()
    p.positions = [math.radians(rng.uniform(-max_deg, max_deg)) for _ in MOVED_JOINTS]
    p.velocities = [0.0] * len(MOVED_JOINTS)
    p.time_from_start = rospy.Duration(move_s)
    goal.trajectory.points.append(p)
    return goal


def junit(path, cases, seconds):
    failures = sum(1 for _, ok, _ in cases if not ok)
    lines = ['<?xml version="1.0" encoding="utf-8"?>',
             '<testsuite name="soak" tests="%d" failures="%d" errors="0" skipped="0" time="%.1f">'
             % (len(cases), failures, seconds)]
    for name, ok, detail in cases:
        lines.append('  <testcase classname="soak" name="%s" time="0">' % escape(name))
        if not ok:
            lines.append('    <failure message="%s">%s</failure>' % (escape(detail, {'"': "&quot;"}), escape(detail)))
        lines.append("  </testcase>")
    lines.append("</testsuite>")
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=1800.0, help="s of load after start-up")
    ap.add_argument("--acquire-period", type=float, default=2.0)
    ap.add_argument("--trajectory-period", type=float, default=20.0)
    ap.add_argument("--move-time", type=float, default=12.0, help="s from the start of a trajectory to its target")
    ap.add_argument("--max-target-deg", type=float, default=3.0,
                    help="targets within +- this (deg; 3 deg in 12 s keeps the cable motors below the driver's speed "
                         "limit: a move from -5 to +5 deg of these joints needs 45 deg/s of a cable motor)")
    ap.add_argument("--max-true-deg", type=float, default=30.0, help="limit of the true joints (deg)")
    ap.add_argument("--startup-timeout", type=float, default=120.0)
    ap.add_argument("--usage-window", type=float, default=20.0, help="s of each CPU / RSS window (start, end)")
    ap.add_argument("--warmup", type=float, default=-1.0,
                    help="s of load before the start window (buffers of the first acquisitions are not growth); "
                         "default min(60, duration / 2): the frame buffers of the instrument emulator and "
                         "ut_imaging settle within the first minute")
    ap.add_argument("--rss-growth-mib", type=float, default=8.0, help="largest RSS growth of a node that is flat")
    ap.add_argument("--rss-period", type=float, default=0.7,
                    help="s between RSS samples (not a divisor of the acquisition period)")
    ap.add_argument("--launch-pid", type=int, default=0, help="the roslaunch process (for the CPU / RSS figures)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", default="", help="also write the result here")
    ap.add_argument("--junit", default="", help="write a JUnit result file here")
    args = ap.parse_args(rospy.myargv()[1:])

    t_begin = time.monotonic()
    if not wait_for(rosgraph.is_master_online, args.startup_timeout):
        print("soak: no ROS master at %s" % rosgraph.get_master_uri(), file=sys.stderr)
        return 1
    rospy.init_node("soak", anonymous=True, disable_signals=True)
    rec = Recorder()
    rospy.Subscriber("/diagnostics", DiagnosticArray, rec.on_diagnostics, queue_size=50)
    rospy.Subscriber("/sim/joint_states", JointState, rec.on_true_joints, queue_size=20)
    client = actionlib.SimpleActionClient("/snake_arm_driver/follow_joint_trajectory", FollowJointTrajectoryAction)
    recover = rospy.ServiceProxy("/snake_arm_driver/recover", Trigger)

    startup = {}
    ok_up = wait_for(lambda: rec.arm_state == "enabled", args.startup_timeout)
    startup["arm_enabled"] = ok_up
    ok_up = ok_up and client.wait_for_server(rospy.Duration(max(1.0, args.startup_timeout)))
    try:
        rospy.wait_for_service("/ut_imaging/acquire", timeout=max(1.0, args.startup_timeout))
    except rospy.ROSException:
        ok_up = False
    startup["seconds"] = round(time.monotonic() - t_begin, 1)
    # Faults during start-up count as well (the issue saw the driver in fault right after start-up).
    nodes = node_usage.launch_nodes(args.launch_pid) if args.launch_pid else {}

    t_start = time.monotonic()
    stop_at = t_start + args.duration
    warmup = args.warmup if args.warmup >= 0 else min(60.0, args.duration / 2.0)
    window = min(args.usage_window, max(1.0, (args.duration - warmup) / 2.0))
    sampler = UsageSampler(nodes, [t_start + warmup, t_start + warmup + window, stop_at - window, stop_at])
    acquirer = Acquirer(args.acquire_period, stop_at)
    rss_sampler = RssSampler(nodes, args.rss_period, stop_at)
    if ok_up:
        acquirer.start()
        sampler.start()
        rss_sampler.start()
    rng = random.Random(args.seed)
    sent, succeeded, failed, recoveries = 0, 0, [], 0
    next_traj = t_start
    while ok_up and not rospy.is_shutdown() and time.monotonic() < stop_at:
        now = time.monotonic()
        if now < next_traj:
            time.sleep(min(0.2, next_traj - now))
            continue
        next_traj += args.trajectory_period
        if stop_at - now < args.move_time + 4.0:
            continue  # no time left for a whole move
        if rec.arm_state == "fault":
            try:
                recover()
                recoveries += 1
            except (rospy.ServiceException, rospy.ROSException):
                pass
            wait_for(lambda: rec.arm_state == "enabled", 5.0)
        goal = trajectory_goal(rng, args.max_target_deg, args.move_time)
        sent += 1
        client.send_goal(goal)
        if not client.wait_for_result(rospy.Duration(args.move_time + 10.0)):
            client.cancel_goal()
            failed.append("no result within %.0f s" % (args.move_time + 10.0))
            continue
        result = client.get_result()
        if result is not None and result.error_code == 0:
            succeeded += 1
        else:
            failed.append("%s: %s" % (result.error_code if result else "?", result.error_string if result else ""))
    if ok_up:
        sampler.join()
        acquirer.join(timeout=30.0)
    usage_start = usage_end = None
    if len(sampler.samples) == 4:
        usage_start = node_usage.usage(sampler.samples[0], sampler.samples[1])
        usage_end = node_usage.usage(sampler.samples[2], sampler.samples[3])

    with rec.lock:
        faults = list(rec.faults)
        missed = list(rec.missed)
        sim_reports = dict(rec.sim_reports)
        sim_last = dict(rec.sim_last)
        sim_late = list(rec.sim_late)
        driver_bus = dict(rec.driver_bus)
        max_true = math.degrees(rec.max_true)
        max_joint = rec.max_true_joint
        true_messages = rec.true_messages
    # Growth: the lowest RSS over the end window minus that over the start window (the CPU windows).
    rss = rss_sampler.growth((t_start + warmup, t_start + warmup + window), (stop_at - window, stop_at)) \
        if ok_up else {}
    for f in faults:
        f["simulator_late_reports_within_3s"] = [x["name"] + " at " + str(x["t"]) + ": " + x["message"]
                                                 for x in sim_late if abs(x["t"] - f["t"]) <= 3.0]
    growing = {n: g for n, g in rss.items() if g > args.rss_growth_mib}
    result = {
        "duration_s": round(time.monotonic() - t_start, 1),
        "startup": startup,
        "unprompted_faults": len(faults),
        "faults": faults[:50],
        "missed_reply_reports": len(missed),
        "missed_reply_report_list": missed[:50],
        "arm_recoveries": recoveries,
        "simulator_realtime_reports": sim_reports,
        "simulator_late_windows": sim_late,
        "simulator_status_at_end": sim_last,
        "driver_bus_at_end": driver_bus,
        "trajectories": {"sent": sent, "succeeded": succeeded, "failed": failed[:20]},
        "acquisitions": {"ok": acquirer.ok, "failed": len(acquirer.failed), "failures": acquirer.failed[:10],
                         "mean_s": round(sum(acquirer.durations) / len(acquirer.durations), 3)
                         if acquirer.durations else None},
        "max_true_joint_deg": round(max_true, 2),
        "max_true_joint": max_joint,
        "true_joint_messages": true_messages,
        "usage_start": usage_start,
        "usage_end": usage_end,
        "rss_growth_mib": rss,
        "rss_series_mib": rss_sampler.series(t_start, 30.0),
    }
    cases = [
        ("startup", ok_up, "the system did not come up: %s" % json.dumps(startup)),
        ("no_unprompted_faults", not faults, "%d unprompted faults, first: %s" % (len(faults), faults[:3])),
        ("trajectories_succeed", ok_up and sent > 0 and succeeded == sent,
         "%d of %d trajectories succeeded: %s" % (succeeded, sent, failed[:3])),
        ("acquisitions_ok", ok_up and acquirer.ok > 0 and not acquirer.failed,
         "%d ok, %d failed: %s" % (acquirer.ok, len(acquirer.failed), acquirer.failed[:3])),
        ("true_joints_within_limit", true_messages > 0 and max_true <= args.max_true_deg,
         "max |true joint| %.2f deg (%s) over %d messages, limit %.1f" % (max_true, max_joint, true_messages,
                                                                            args.max_true_deg)),
        ("rss_flat", ok_up and bool(rss) and not growing, "RSS grew (MiB): %s" % (growing or "no figures")),
    ]
    result["passed"] = all(ok for _, ok, _ in cases)
    result["failed_checks"] = [name for name, ok, _ in cases if not ok]
    text = json.dumps(result, indent=1)
    print(text)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")
    if args.junit:
        junit(args.junit, cases, time.monotonic() - t_begin)
    return 0 if result["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
