#!/usr/bin/env python3
"""One ultrasonic acquisition through the product's ut_imaging node (demo step).

Calls /ut_imaging/acquire (snake_msgs/AcquireFrame) once and prints the outcome: whether the probe was coupled to
the part, the front-wall level, the image grid and peak, and the probe pose ut_imaging took from tf.  In the demo's
start pose the probe is in the air in front of the plate, so "not coupled" is the expected, honest answer; the image
is published and stored all the same.  Exits non-zero only when the service is missing or the call itself fails.
"""
import sys

import rospy
from snake_msgs.srv import AcquireFrame, AcquireFrameRequest


def main():
    rospy.init_node("demo_acquire", anonymous=True)
    name = "/ut_imaging/acquire"
    try:
        rospy.wait_for_service(name, timeout=30.0)
    except rospy.ROSException:
        print("ultrasonic: %s did not appear within 30 s" % name)
        return 1
    acquire = rospy.ServiceProxy(name, AcquireFrame)
    reply = None
    # The instrument connection may still be coming up: a refused acquire is retried a few times.
    for attempt in range(5):
        try:
            reply = acquire(AcquireFrameRequest(scan_point_index=0, store=True))
        except rospy.ServiceException as e:
            print("ultrasonic: %s failed: %s" % (name, e))
            return 1
        if reply.success or "connect" not in reply.message.lower():
            break
        rospy.sleep(2.0)
    info = reply.info
    print("ultrasonic: acquire %s%s" % ("ok" if reply.success else "refused", (": " + reply.message) if reply.message else ""))
    if reply.success:
        print("  image %d x %d px, x0 %.1f mm, z0 %.1f mm, dx %.3f mm, dz %.3f mm, %s path, velocity %.0f m/s"
              % (info.nx, info.nz, info.x0 * 1e3, info.z0 * 1e3, info.dx * 1e3, info.dz * 1e3, info.path,
                 info.velocity))
        print("  coupled %s, front wall %.1f dB re full scale, image peak %.3g" %
              (info.coupled, info.front_wall_amplitude, info.peak_amplitude))
        p = info.probe_pose.pose.position
        print("  probe pose from tf (%s): %.3f %.3f %.3f m" % (info.probe_pose.header.frame_id or "none", p.x, p.y, p.z))
    return 0


if __name__ == "__main__":
    sys.exit(main())
