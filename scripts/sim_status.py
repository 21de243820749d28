#!/usr/bin/env python3
"""Waits until the simulated robot is up, then reports what runs: nodes, published topics, the joint_states rate
and the tool/probe poses from tf.  Exits 1 when the tf tree or joint_states do not come up within --timeout s.

Used by scripts/demo.sh; also handy on its own against any running system:  scripts/sim_status.py --timeout 10
"""
import argparse
import sys
import time

import rosgraph
import rosnode
import rospy
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState, PointCloud2


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds to wait for tf and joint_states")
    args = ap.parse_args(rospy.myargv()[1:])

    deadline = time.time() + args.timeout
    while not rosgraph.is_master_online():
        if time.time() > deadline:
            print("status: no ROS master at %s" % rosgraph.get_master_uri())
            return 1
        time.sleep(0.2)
    rospy.init_node("sim_status", anonymous=True, disable_signals=True)
    buf = tf2_ros.Buffer()
    tf2_ros.TransformListener(buf)
    stamps = []
    clouds = []
    diagnostics = {}
    base_stamps = []
    # Two drivers publish joint_states (robot_state_publisher merges them by name): the arm's and the wheels'.
    rospy.Subscriber("joint_states", JointState,
                     lambda m: (stamps if "feed_joint" in m.name else base_stamps).append(time.time()))
    rospy.Subscriber("camera/depth/points", PointCloud2, lambda m: clouds.append(time.time()), queue_size=2)

    def on_diag(msg):
        for st in msg.status:
            diagnostics[st.name] = st

    rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag)

    remaining = max(0.1, deadline - time.time())
    try:
        buf.lookup_transform("base_link", "probe", rospy.Time(0), rospy.Duration(remaining))
    except tf2_ros.TransformException as e:
        print("status: tf tree incomplete after %.0f s: %s" % (args.timeout, e))
        return 1
    # The arm driver enables the arm once every motor answers (its auto init); give it the time to.
    while time.time() < deadline:
        st = diagnostics.get("snake_arm_driver: driver")
        if st is not None and st.values and any(kv.key == "state" and kv.value in ("enabled", "fault")
                                                 for kv in st.values):
            break
        time.sleep(0.2)
    stamps[:] = []
    base_stamps[:] = []
    clouds[:] = []
    time.sleep(3.0)

    print("== nodes")
    for n in sorted(rosnode.get_node_names()):
        if not n.startswith("/sim_status"):
            print("  " + n)
    print("== published topics")
    for name, kind in sorted(rospy.get_published_topics()):
        print("  %-40s %s" % (name, kind))
    rate = 0.0
    if len(stamps) > 2:
        rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    base_rate = 0.0
    if len(base_stamps) > 2:
        base_rate = (len(base_stamps) - 1) / (base_stamps[-1] - base_stamps[0])
    print("== joint_states: %.1f Hz (arm driver), %.1f Hz (base driver, wheels)" % (rate, base_rate))
    if len(clouds) > 1:
        print("== camera/depth/points: %.1f Hz" % ((len(clouds) - 1) / (clouds[-1] - clouds[0])))
    levels = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}
    for name in sorted(diagnostics):
        if name.endswith(": driver") or name.endswith(": bus"):
            st = diagnostics[name]
            print("== %s: %s %s" % (name, levels.get(st.level, st.level), st.message))
    for parent, child in (("snake_link_0", "tool0"), ("base_link", "probe"), ("base_link", "camera_depth_optical_frame")):
        t = buf.lookup_transform(parent, child, rospy.Time(0)).transform.translation
        print("== %s in %s: [%.4f, %.4f, %.4f] m" % (child, parent, t.x, t.y, t.z))
    # Simulator ground truth (a report of this tool only; product nodes never read sim/): how far the driver's
    # open-loop estimate of the tool is from the true one of the arm plant.
    try:
        est = buf.lookup_transform("arm_mount", "tool0", rospy.Time(0)).transform.translation
        true = buf.lookup_transform("sim/arm_mount", "sim/tool0", rospy.Time(0), rospy.Duration(2.0)).transform.translation
        err = ((est.x - true.x) ** 2 + (est.y - true.y) ** 2 + (est.z - true.z) ** 2) ** 0.5
        print("== open-loop tool0 error (estimate vs simulated truth): %.1f mm" % (1e3 * err))
        est = buf.lookup_transform("odom", "base_link", rospy.Time(0)).transform.translation
        true = buf.lookup_transform("odom", "sim/base_link", rospy.Time(0), rospy.Duration(2.0)).transform.translation
        err = ((est.x - true.x) ** 2 + (est.y - true.y) ** 2) ** 0.5
        print("== base odometry error (odom -> base_link vs simulated truth): %.1f mm" % (1e3 * err))
    except tf2_ros.TransformException:
        print("== no simulated ground truth (sim/tool0) on tf")
    if rate <= 0.0:
        print("status: joint_states is not being published")
        return 1
    print("status: up")
    return 0


if __name__ == "__main__":
    sys.exit(main())
