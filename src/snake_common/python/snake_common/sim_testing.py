"""What the rostests, benches and scripts of the workspace share: waiting on state that subscriber callbacks
update (the simulator's truth, diagnostics), poses and goals, quaternion and cloud conversions.

Tests decide by state, never by sleeps: a callback stores what it received and calls ``notify()``; the test calls
``wait_for(predicate, what, timeout)``, whose timeout only bounds a test that would otherwise hang.
"""

import math
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped


class Waiter:
    """A condition variable guarding state that subscriber callbacks update."""

    def __init__(self):
        self.cond = threading.Condition()

    def notify(self):
        """Wakes every wait_for (call with ``self.cond`` held, or not: both are fine)."""
        with self.cond:
            self.cond.notify_all()

    def wait_for(self, predicate, what, timeout):
        """Waits until ``predicate()`` (evaluated with ``self.cond`` held) is true.

        Raises AssertionError naming ``what`` when ROS shuts down or ``timeout`` seconds pass first.
        """
        end = time.monotonic() + timeout
        with self.cond:
            while not predicate():
                if rospy.is_shutdown():
                    raise AssertionError("shut down while waiting for " + what)
                if time.monotonic() > end:
                    raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, what))
                self.cond.wait(0.1)


class TrueJointsRecorder(Waiter):
    """A Waiter that keeps the simulator's true joint states (sim/joint_states): ``self.sim`` is a list of
    (receive time on time.monotonic(), positions by joint name), the newest last (the oldest dropped past 20,000)."""

    def __init__(self):
        super().__init__()
        from sensor_msgs.msg import JointState  # pylint: disable=import-outside-toplevel

        self.sim = []
        rospy.Subscriber("/sim/joint_states", JointState, self.on_sim, queue_size=200)

    def on_sim(self, msg):
        with self.cond:
            self.sim.append((time.monotonic(), dict(zip(msg.name, msg.position))))
            if len(self.sim) > 20000:
                del self.sim[:10000]
            self.cond.notify_all()

    def rest_after(self, t0, tolerance_deg=0.002, window=1.0):
        """Waits for ``window`` s of true joint states after ``t0`` (time.monotonic()); returns the samples from
        50 ms before ``t0`` and how long after ``t0`` the arm last moved more than ``tolerance_deg`` from its final
        pose (0 when it did not)."""
        self.wait_for(lambda: self.sim and self.sim[-1][0] > t0 + window, "%.0f s of sim/joint_states" % window, 10.0)
        with self.cond:
            samples = [s for s in self.sim if s[0] >= t0 - 0.05]
        final = samples[-1][1]
        moving_after = [s[0] for s in samples if max_joint_change_deg(s[1], final) > tolerance_deg]
        return samples, (moving_after[-1] - t0) if moving_after else 0.0


def max_joint_change_deg(a, b):
    """Largest change of a snake joint (degrees) between two {name: position} dicts."""
    return max(math.degrees(abs(a[n] - b[n])) for n in a if n.startswith("snake_joint"))


def diagnostic_values(status):
    """The key/value pairs of a diagnostic_msgs/DiagnosticStatus as a dict."""
    return {kv.key: kv.value for kv in status.values}


def wait_arm_enabled(timeout=300.0):
    """Waits until the arm driver's diagnostics (``snake_arm_driver: driver``) say ``state: enabled``: the start-up
    check is done and trajectories are accepted. Raises AssertionError after ``timeout`` seconds."""
    from diagnostic_msgs.msg import DiagnosticArray  # pylint: disable=import-outside-toplevel

    waiter = Waiter()
    state = {"driver": ""}

    def on_diag(msg):
        for s in msg.status:
            if s.name.endswith("snake_arm_driver: driver"):
                with waiter.cond:
                    state["driver"] = diagnostic_values(s).get("state", "")
                waiter.notify()

    sub = rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag)
    try:
        waiter.wait_for(lambda: state["driver"] == "enabled", "the arm driver enabled", timeout)
    finally:
        sub.unregister()


def pose_stamped(frame, x, y, z, qx=0.0, qy=0.0, qz=0.0, qw=1.0):
    """A geometry_msgs/PoseStamped in ``frame`` (metres, a unit quaternion)."""
    p = PoseStamped()
    p.header.frame_id = frame
    p.pose.position.x, p.pose.position.y, p.pose.position.z = x, y, z
    p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z, p.pose.orientation.w = qx, qy, qz, qw
    return p


def yaw_of(q):
    """Rotation about z (rad) of a geometry_msgs/Quaternion."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def move_base_goal(x, y, yaw, frame="map"):
    """A move_base_msgs/MoveBaseGoal for the base at (x, y) m with heading ``yaw`` rad in ``frame``."""
    from move_base_msgs.msg import MoveBaseGoal  # only the navigation tests and scripts need it

    g = MoveBaseGoal()
    g.target_pose.header.frame_id = frame
    g.target_pose.header.stamp = rospy.Time.now()
    g.target_pose.pose.position.x = x
    g.target_pose.pose.position.y = y
    g.target_pose.pose.orientation.z = math.sin(0.5 * yaw)
    g.target_pose.pose.orientation.w = math.cos(0.5 * yaw)
    return g


def quat_to_matrix(q):
    """3x3 rotation matrix of a quaternion given as (x, y, z, w)."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def to_matrix(position, orientation):
    """4x4 homogeneous transform of a geometry_msgs Point/Vector3 and Quaternion."""
    m = np.eye(4)
    m[:3, :3] = quat_to_matrix((orientation.x, orientation.y, orientation.z, orientation.w))
    m[:3, 3] = (position.x, position.y, position.z)
    return m


def cloud_xyz(msg):
    """The finite x, y, z points of a sensor_msgs/PointCloud2 with float32 x, y, z fields, as an (n, 3) array."""
    offsets = {f.name: f.offset for f in msg.fields}
    missing = [c for c in "xyz" if c not in offsets]
    if missing:
        raise ValueError("PointCloud2 has no field %s" % ", ".join(missing))
    n = msg.width * msg.height
    data = np.frombuffer(msg.data, dtype=np.uint8).reshape(n, msg.point_step)
    cols = [np.frombuffer(data[:, offsets[c]:offsets[c] + 4].tobytes(), dtype=np.float32) for c in "xyz"]
    pts = np.stack(cols, axis=1).astype(np.float64)
    return pts[np.all(np.isfinite(pts), axis=1)]
