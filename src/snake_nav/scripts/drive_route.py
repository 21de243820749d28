#!/usr/bin/env python3
"""Drives the base along a route of waypoints with cmd_vel, steering on tf map -> base_link (the mapper's or the
localisation's estimate; it waits for that frame), and optionally

- saves the map at the end (--save-map: the slam_mapper's ~save_map service),
- measures the localisation error against the simulator's TRUE base pose while driving (--truth TOPIC, a
  geometry_msgs/PoseStamped such as sim/base_pose; the localisation's poses on localization/pose carry the stamp of
  the scan, which the simulated lidar takes from the true pose: errors are compared at equal stamps) and prints it
  as JSON (--out FILE also writes it).

Routes (map frame = the plant_room start pose, x forward): `loop`, an 11 m rectangle in the south room, back to the
start; `mapping`, both rooms of plant_room through the doorway (about 33 m).

Usage: drive_route.py [--route loop|mapping] [--speed 0.4] [--frame map] [--save-map] [--truth sim/base_pose]
                      [--out FILE]
Exits 1 when a waypoint is not reached in time.
"""
import argparse
import json
import math
import sys

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from snake_common.sim_testing import yaw_of  # noqa: F401 (also used by bench_nav.py as drive_route.yaw_of)
from std_srvs.srv import Trigger

ROUTES = {
    # South room: 4.5 m along the start heading, 1 m to the right, back and to the start.
    "loop": [(4.5, 0.0), (4.5, -1.0), (0.0, -1.0), (0.0, 0.0)],
    # Both rooms: the south room, through the doorway (x = -0.4, y = 2) into the north room, past the part.
    "mapping": [(4.5, 0.0), (4.5, -1.2), (1.0, -1.2), (-0.4, -0.6), (-0.4, 3.0), (-0.4, 5.0), (3.0, 5.3),
                (3.0, 2.9), (6.2, 2.9), (6.2, 5.8), (3.6, 5.8), (0.8, 4.6)],
}


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


class ErrorRecorder:
    """Localisation error against the truth at equal stamps."""

    def __init__(self, truth_topic, pose_topic):
        self.truth = {}
        self.errors = []  # (position m, heading rad)
        self.first_error = None
        self.recording = False
        rospy.Subscriber(truth_topic, PoseStamped, self.on_truth, queue_size=50)
        rospy.Subscriber(pose_topic, PoseWithCovarianceStamped, self.on_pose, queue_size=20)

    def on_truth(self, msg):
        self.truth[msg.header.stamp.to_nsec()] = msg.pose
        if len(self.truth) > 400:
            for k in sorted(self.truth)[:200]:
                del self.truth[k]

    def on_pose(self, msg):
        t = self.truth.get(msg.header.stamp.to_nsec())
        if t is None:
            return
        p = msg.pose.pose
        e = (math.hypot(p.position.x - t.position.x, p.position.y - t.position.y),
             abs(wrap(yaw_of(p.orientation) - yaw_of(t.orientation))))
        self.last = e
        if self.first_error is None:
            self.first_error = e
        if self.recording:
            self.errors.append(e)

    def summary(self):
        if not self.errors:
            return {"samples": 0}
        pos = [e[0] for e in self.errors]
        yaw = [math.degrees(e[1]) for e in self.errors]
        return {"samples": len(self.errors),
                "localisation_error_mean_m": sum(pos) / len(pos), "localisation_error_max_m": max(pos),
                "heading_error_mean_deg": sum(yaw) / len(yaw), "heading_error_max_deg": max(yaw)}


class Driver:
    def __init__(self, speed, angular, frame):
        self.frame = frame
        self.speed = speed
        self.angular = angular
        self.pub = rospy.Publisher("cmd_vel", Twist, queue_size=5)
        self.buffer = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(self.buffer)
        self.distance = 0.0
        self.last = None

    def pose(self):
        try:
            t = self.buffer.lookup_transform(self.frame, "base_link", rospy.Time(0), rospy.Duration(0.2))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
            return None
        p = (t.transform.translation.x, t.transform.translation.y, yaw_of(t.transform.rotation))
        if self.last is not None:
            self.distance += math.hypot(p[0] - self.last[0], p[1] - self.last[1])
        self.last = p
        return p

    def send(self, v, w):
        cmd = Twist()
        cmd.linear.x = v
        cmd.angular.z = w
        self.pub.publish(cmd)

    def go_to(self, gx, gy, timeout):
        rate = rospy.Rate(20)
        end = rospy.Time.now() + rospy.Duration(timeout)
        while not rospy.is_shutdown() and rospy.Time.now() < end:
            p = self.pose()
            if p is None:
                rate.sleep()
                continue
            dx, dy = gx - p[0], gy - p[1]
            dist = math.hypot(dx, dy)
            if dist < 0.05:
                self.send(0.0, 0.0)
                return True
            heading = wrap(math.atan2(dy, dx) - p[2])
            w = max(-self.angular, min(self.angular, 2.0 * heading))
            # Turn in place first, then drive with heading correction, slowing down on the last 0.5 m.
            v = 0.0 if abs(heading) > 0.3 else min(self.speed, 0.8 * dist + 0.05) * math.cos(heading)
            self.send(v, w)
            rate.sleep()
        self.send(0.0, 0.0)
        return False

    def turn_to(self, yaw, timeout):
        rate = rospy.Rate(20)
        end = rospy.Time.now() + rospy.Duration(timeout)
        while not rospy.is_shutdown() and rospy.Time.now() < end:
            p = self.pose()
            if p is not None:
                e = wrap(yaw - p[2])
                if abs(e) < math.radians(1.0):
                    break
                self.send(0.0, max(-self.angular, min(self.angular, 2.0 * e)))
            rate.sleep()
        self.send(0.0, 0.0)


def drive(route, speed=0.4, angular=0.6, recorder=None, frame="map", timeout=60.0):
    """Drives @p route steering on tf @p frame -> base_link (waits up to @p timeout s for it); returns (ok, metres
    driven)."""
    driver = Driver(speed, angular, frame)
    end = rospy.Time.now() + rospy.Duration(timeout)
    while not rospy.is_shutdown() and driver.pose() is None:
        if rospy.Time.now() > end:
            rospy.logerr("drive_route: no tf %s -> base_link", frame)
            return False, 0.0
        rospy.sleep(0.1)
    if recorder is not None:
        recorder.recording = True
    ok = True
    for gx, gy in ROUTES[route]:
        if not driver.go_to(gx, gy, timeout=60.0):
            rospy.logerr("drive_route: waypoint (%.2f, %.2f) not reached", gx, gy)
            ok = False
            break
    if ok and route == "loop":
        driver.turn_to(0.0, timeout=20.0)
    if recorder is not None:
        recorder.recording = False
    return ok, driver.distance


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--route", choices=sorted(ROUTES), default="loop")
    parser.add_argument("--speed", type=float, default=0.4, help="m/s")
    parser.add_argument("--save-map", action="store_true", help="call slam_mapper/save_map at the end")
    parser.add_argument("--truth", default="", help="true base pose topic (PoseStamped), e.g. sim/base_pose")
    parser.add_argument("--pose", default="localization/pose", help="localisation pose topic")
    parser.add_argument("--frame", default="map", help="steer on tf FRAME -> base_link (waits for it)")
    parser.add_argument("--out", default="", help="write the JSON summary here as well")
    args = parser.parse_args(rospy.myargv()[1:])
    rospy.init_node("drive_route", anonymous=True)
    recorder = ErrorRecorder(args.truth, args.pose) if args.truth else None
    start = rospy.Time.now()
    ok, metres = drive(args.route, args.speed, recorder=recorder, frame=args.frame)
    result = {"route": args.route, "reached": ok, "distance_m": metres, "time_s": (rospy.Time.now() - start).to_sec()}
    if recorder is not None:
        result.update(recorder.summary())
    if args.save_map:
        rospy.wait_for_service("slam_mapper/save_map", 10.0)
        res = rospy.ServiceProxy("slam_mapper/save_map", Trigger)()
        result["map_saved"] = res.success
        result["map_message"] = res.message
        ok = ok and res.success
    text = json.dumps(result, indent=2)
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
