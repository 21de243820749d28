#!/usr/bin/env python3
"""rostests of the arm motion server (snake_ik arm_motion) in sim.launch.  The case is chosen by ~case:
refusal_preempt (SolveIk / MoveTool refusals with their status, a valid solve, preemption stops the arm),
fault (a driver fault mid-move aborts the goal with the driver's reason), insertion (through the Ø150 mm hole of
plate_behind_wall and back along the same spine, zero contacts in sim/collisions).  Motion is judged on the
simulator's true joint states (sim/joint_states), never on sleeps."""
import math
import threading
import time
import unittest

import actionlib
import numpy as np
import rosnode
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Point, PoseStamped
from snake_msgs.msg import (FollowJointTrajectoryActionResult, FollowToolPathAction, FollowToolPathGoal,
                            FollowToolPathResult, IkStatus, MoveToolAction, MoveToolGoal, MoveToolResult, ScanPoint)
from sensor_msgs.msg import PointCloud2, PointField
from snake_msgs.msg import Spine
from snake_msgs.srv import InsertCloud, SolveIk, SolveIkRequest, WorldModelFile
from std_srvs.srv import Trigger
from snake_common import perceived_world as world
from snake_common.sim_testing import TrueJointsRecorder, max_joint_change_deg, pose_stamped

import tf2_ros


class Recorder(TrueJointsRecorder):
    """sim/joint_states, sim/collisions, the driver's diagnostics and trajectory results."""

    def __init__(self):
        super().__init__()
        self.collisions = 0
        self.contacts = 0
        self.min_distance = float("inf")
        self.driver_state = ""
        self.driver_fault = ""
        self.fjt_results = []
        rospy.Subscriber("/sim/collisions", DiagnosticStatus, self.on_collision, queue_size=50)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=50)
        rospy.Subscriber("/snake_arm_driver/follow_joint_trajectory/result", FollowJointTrajectoryActionResult,
                         self.on_fjt, queue_size=10)

    def on_collision(self, msg):
        values = {kv.key: kv.value for kv in msg.values}
        with self.cond:
            self.collisions += 1
            if values.get("in_collision") == "true":
                self.contacts += 1
            try:
                self.min_distance = min(self.min_distance, float(values.get("min_distance", "inf")))
            except ValueError:
                pass

    def on_diag(self, msg):
        for s in msg.status:
            if s.name.endswith("snake_arm_driver: driver"):
                values = {kv.key: kv.value for kv in s.values}
                with self.cond:
                    self.driver_state = values.get("state", "")
                    self.driver_fault = values.get("fault", "")
                    self.cond.notify_all()

    def on_fjt(self, msg):
        with self.cond:
            self.fjt_results.append(msg)
            self.cond.notify_all()

    def latest(self):
        with self.cond:
            return self.sim[-1][1] if self.sim else None


class ArmMotionSim(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.rec = Recorder()
        cls.tf = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf)
        rospy.wait_for_service("/arm_motion/solve_ik", 120.0)
        cls.solve = rospy.ServiceProxy("/arm_motion/solve_ik", SolveIk)
        cls.move = actionlib.SimpleActionClient("/arm_motion/move_tool", MoveToolAction)
        assert cls.move.wait_for_server(rospy.Duration(60.0)), "no /arm_motion/move_tool"
        cls.rec.wait_for(lambda: cls.rec.driver_state == "enabled" and cls.rec.sim, "the driver enabled", 120.0)

    def tool_in(self, frame):
        t = self.tf.lookup_transform(frame, "tool0", rospy.Time(0), rospy.Duration(10.0))
        return t.transform

    def sideways_goal(self, dy, dz=0.0):
        """tool0's current pose in arm_mount moved by dy / dz."""
        t = self.tool_in("arm_mount")
        return pose_stamped("arm_mount", t.translation.x, t.translation.y + dy, t.translation.z + dz, t.rotation.x,
                    t.rotation.y, t.rotation.z, t.rotation.w)

    def start_and_wait_for_motion(self, goal, degrees=0.3):
        start = self.rec.latest()
        self.move.send_goal(goal)
        self.rec.wait_for(lambda: max_joint_change_deg(self.rec.sim[-1][1], start) > degrees,
                          "the true arm moving", 120.0)

    # ------------------------------------------------------------------ refusal_preempt
    def case_refusal_preempt(self):
        req = SolveIkRequest()
        req.target = pose_stamped("arm_mount", float("nan"), 0.0, 0.0)
        r = self.solve(req)
        self.assertEqual(r.status.value, IkStatus.INVALID_INPUT)
        self.assertIn("target.pose.position", r.status.message)
        req.target = pose_stamped("arm_mount", 1.0, 0.0, 0.0, qw=float("inf"))
        r = self.solve(req)
        self.assertEqual(r.status.value, IkStatus.INVALID_INPUT)
        self.assertIn("target.pose.orientation", r.status.message)
        req.target = pose_stamped("no_such_frame", 1.0, 0.0, 0.0)
        r = self.solve(req)
        self.assertEqual(r.status.value, IkStatus.INVALID_INPUT)
        self.assertIn("frame_id", r.status.message)
        req.target = self.sideways_goal(0.02)
        req.solver = "magic"
        r = self.solve(req)
        self.assertEqual(r.status.value, IkStatus.INVALID_INPUT)
        self.assertIn("solver", r.status.message)
        req.solver = ""
        req.seed.position = [0.0] * 5
        r = self.solve(req)
        self.assertEqual(r.status.value, IkStatus.INVALID_INPUT)
        self.assertIn("seed", r.status.message)
        req.seed.position = []
        req.tip_frame = "elbow"
        r = self.solve(req)
        self.assertEqual(r.status.value, IkStatus.INVALID_INPUT)
        self.assertIn("tip_frame", r.status.message)
        req.tip_frame = ""
        far = pose_stamped("odom", 8.0, 0.0, 1.0)
        req.target = far
        r = self.solve(req)
        self.assertEqual(r.status.value, IkStatus.UNREACHABLE)
        self.assertIn("out of reach", r.status.message)
        self.assertGreater(r.position_error, 5.0)
        # A valid target, every field filled; seeded from joint_states.
        for solver in ("hybrid", "pseudo_inverse"):
            req.target = self.sideways_goal(0.02)
            req.solver = solver
            r = self.solve(req)
            self.assertEqual(r.status.value, IkStatus.SUCCESS, solver + ": " + r.status.message)
            self.assertEqual(len(r.solution.position), 17)
            self.assertLess(r.position_error, 1e-4)
            self.assertGreater(r.iterations, 0)
            self.assertGreater(r.solve_time, 0.0)
        # The probe as the tip, target in odom.
        t = self.tf.lookup_transform("odom", "probe", rospy.Time(0), rospy.Duration(10.0)).transform
        req.target = pose_stamped("odom", t.translation.x, t.translation.y + 0.02, t.translation.z, t.rotation.x,
                          t.rotation.y, t.rotation.z, t.rotation.w)
        req.tip_frame = "probe"
        req.solver = ""
        r = self.solve(req)
        self.assertEqual(r.status.value, IkStatus.SUCCESS, r.status.message)

        self.check_world_services()
        self.check_moves_into_the_world_refused()

        # MoveTool refusals.
        g = MoveToolGoal(target=pose_stamped("arm_mount", float("nan"), 0.0, 0.0), mode=MoveToolGoal.FREE)
        self.move.send_goal_and_wait(g, rospy.Duration(30.0))
        self.assertEqual(self.move.get_state(), GoalStatus.ABORTED)
        self.assertEqual(self.move.get_result().error_code, MoveToolResult.INVALID_INPUT)
        self.assertIn("target.pose.position", self.move.get_result().message)
        g = MoveToolGoal(target=far, mode=MoveToolGoal.INSERTION)
        self.move.send_goal_and_wait(g, rospy.Duration(30.0))
        self.assertEqual(self.move.get_result().error_code, MoveToolResult.UNREACHABLE)
        self.assertIn("out of reach", self.move.get_result().message)
        g = MoveToolGoal(target=self.sideways_goal(0.02), mode=MoveToolGoal.FREE, speed_scale=2.0)
        self.move.send_goal_and_wait(g, rospy.Duration(30.0))
        self.assertEqual(self.move.get_result().error_code, MoveToolResult.INVALID_INPUT)
        self.assertIn("speed_scale", self.move.get_result().message)

        # Preemption: a free move sideways, cancelled once the true arm moves; it must stand still at once.
        self.start_and_wait_for_motion(MoveToolGoal(target=self.sideways_goal(0.08), mode=MoveToolGoal.FREE))
        t_cancel = time.monotonic()
        self.move.cancel_goal()
        self.assertTrue(self.move.wait_for_result(rospy.Duration(10.0)))
        self.assertEqual(self.move.get_state(), GoalStatus.PREEMPTED)
        self.assertEqual(self.move.get_result().error_code, MoveToolResult.PREEMPTED)
        # One second of true joint states after the cancel: when did the arm stop?
        samples, t_stop = self.rec.rest_after(t_cancel)
        before = [s for s in samples if s[0] <= t_cancel]
        speed = (max_joint_change_deg(before[-1][1], before[0][1]) / max(1e-3, before[-1][0] - before[0][0])
                 if len(before) > 1 else 0.0)
        rospy.loginfo("arm_motion_sim: preempt at %.2f deg/s (fastest joint) -> the true arm within 0.002 deg of "
                      "its rest %.1f ms after the cancel", speed, 1e3 * t_stop)
        self.assertGreater(speed, 0.05)  # it was moving: the stop time means something
        self.assertLess(t_stop, rospy.get_param("~stop_within_s", 0.05))
        # A later goal still works (the server re-enables the halted driver).
        g = MoveToolGoal(target=self.sideways_goal(0.005), mode=MoveToolGoal.FREE)
        self.move.send_goal_and_wait(g, rospy.Duration(120.0))
        self.assertEqual(self.move.get_result().error_code, MoveToolResult.SUCCESS, self.move.get_result().message)
        # Keep-spine mode (hybrid IK on the current spine), 5 mm up.
        g = MoveToolGoal(target=self.sideways_goal(0.0, 0.005), mode=MoveToolGoal.KEEP_SPINE, speed_scale=0.5)
        self.move.send_goal_and_wait(g, rospy.Duration(120.0))
        r = self.move.get_result()
        self.assertEqual(r.error_code, MoveToolResult.SUCCESS, r.message)
        self.assertLess(r.position_error, 1e-4)

    def check_world_services(self):
        """insert_cloud / save / clear / load and the occupied-cells cloud; spine and markers published."""
        import struct
        cloud = PointCloud2()
        cloud.header.frame_id = "odom"
        pts = [(2.5, -0.1 + 0.01 * i, 0.2 + 0.01 * j) for i in range(20) for j in range(20)]  # far behind the scene
        cloud.fields = [PointField(n, 4 * k, PointField.FLOAT32, 1) for k, n in enumerate("xyz")]
        cloud.point_step, cloud.height, cloud.width = 12, 1, len(pts)
        cloud.row_step = 12 * len(pts)
        cloud.data = b"".join(struct.pack("<fff", *p) for p in pts)
        insert = rospy.ServiceProxy("/arm_motion/insert_cloud", InsertCloud)
        r = insert(cloud=cloud, sensor_origin=Point(2.0, 0.0, 0.3))  # rays of ~0.5 m (max_range 2.5 m)
        self.assertTrue(r.success, r.message)
        self.assertGreater(r.occupied_cells, 100)
        cells = rospy.wait_for_message("/arm_motion/occupied_cells", PointCloud2, 10.0)
        self.assertEqual(cells.width, r.occupied_cells)
        save = rospy.ServiceProxy("/arm_motion/save_world", WorldModelFile)
        load = rospy.ServiceProxy("/arm_motion/load_world", WorldModelFile)
        path = "/tmp/arm_motion_sim_%d.bt" % id(self)
        self.assertTrue(save(path=path).success)
        self.assertTrue(rospy.ServiceProxy("/arm_motion/clear_world", Trigger)().success)
        self.assertEqual(rospy.wait_for_message("/arm_motion/occupied_cells", PointCloud2, 10.0).width, 0)
        loaded = load(path=path)
        self.assertTrue(loaded.success, loaded.message)
        self.assertEqual(rospy.wait_for_message("/arm_motion/occupied_cells", PointCloud2, 10.0).width,
                         r.occupied_cells)
        missing = load(path="/nonexistent/world.bt")
        self.assertFalse(missing.success)
        self.assertIn("nonexistent", missing.message)
        self.assertTrue(rospy.ServiceProxy("/arm_motion/clear_world", Trigger)().success)
        spine = rospy.wait_for_message("/arm_motion/spine", Spine, 10.0)
        self.assertEqual(len(spine.knots), len(spine.control_points) + 4)
        self.assertGreater(spine.committed, 0)
        # visualization_msgs has no Python package in Debian 12: the marker topics are checked for messages only.
        self.assertIsNotNone(rospy.wait_for_message("/arm_motion/markers", rospy.AnyMsg, 10.0))
        self.assertIsNotNone(rospy.wait_for_message("/arm_motion/occupied_cell_markers", rospy.AnyMsg, 10.0))

    def check_moves_into_the_world_refused(self):
        """A block beside the tool in the world model (~insert_cloud): free and keep_spine moves into it are refused
        with the reason (COLLISION, the link and where along the motion), and the true arm does not move."""
        import struct
        t = self.tool_in("arm_mount")
        tx, ty, tz = t.translation.x, t.translation.y, t.translation.z
        # 80..100 mm beside the arm's axis: outside the self filter (link radius + 30 mm) and the collision body
        # (radius + 10 mm margin) of the standing arm; the 80 mm sideways move below runs into it.
        pts = [(tx + 0.005 * i, ty + 0.08 + 0.005 * j, tz + 0.005 * k)
               for i in range(-40, 10) for j in range(5) for k in range(-10, 11)]
        cloud = PointCloud2()
        cloud.header.frame_id = "arm_mount"
        cloud.fields = [PointField(n, 4 * k, PointField.FLOAT32, 1) for k, n in enumerate("xyz")]
        cloud.point_step, cloud.height, cloud.width = 12, 1, len(pts)
        cloud.row_step = 12 * len(pts)
        cloud.data = b"".join(struct.pack("<fff", *p) for p in pts)
        r = rospy.ServiceProxy("/arm_motion/insert_cloud", InsertCloud)(
            cloud=cloud, sensor_origin=Point(tx - 0.1, ty + 0.4, tz))  # seen from the side: no ray crosses the arm
        self.assertTrue(r.success, r.message)
        self.assertGreater(r.occupied_cells, 200)
        before = self.rec.latest()
        # 80 mm free (the tool passes through the block), 40 mm keep_spine (its collision body reaches into it).
        for mode, name, dy in ((MoveToolGoal.FREE, "free", 0.08), (MoveToolGoal.KEEP_SPINE, "keep_spine", 0.04)):
            self.move.send_goal_and_wait(MoveToolGoal(target=self.sideways_goal(dy), mode=mode),
                                         rospy.Duration(60.0))
            result = self.move.get_result()
            rospy.loginfo("arm_motion_sim: %s move into the block: %s", name, result.message)
            self.assertEqual(self.move.get_state(), GoalStatus.ABORTED)
            self.assertEqual(result.error_code, MoveToolResult.COLLISION, result.message)
            self.assertIn(name + " move refused, not driven", result.message)
            self.assertIn("touches the world model between waypoints", result.message)
        # The true arm stood still throughout (0.5 s more of sim/joint_states).
        t0 = time.monotonic()
        self.rec.wait_for(lambda: self.rec.sim[-1][0] > t0 + 0.5, "sim/joint_states", 10.0)
        self.assertLess(max_joint_change_deg(self.rec.latest(), before), 0.01)
        # A move away from the block is driven.
        self.move.send_goal_and_wait(MoveToolGoal(target=self.sideways_goal(-0.005), mode=MoveToolGoal.FREE),
                                     rospy.Duration(120.0))
        self.assertEqual(self.move.get_result().error_code, MoveToolResult.SUCCESS, self.move.get_result().message)
        self.assertTrue(rospy.ServiceProxy("/arm_motion/clear_world", Trigger)().success)

    # ------------------------------------------------------------------ fault
    def case_fault(self):
        self.start_and_wait_for_motion(MoveToolGoal(target=self.sideways_goal(0.08), mode=MoveToolGoal.FREE))
        n_results = len(self.rec.fjt_results)
        # The motors vanish mid-move (their emulators' process ends: as a lost bus / power cut).
        rosnode.kill_nodes(["/sim_arm_plant"])
        self.assertTrue(self.move.wait_for_result(rospy.Duration(20.0)))
        self.assertEqual(self.move.get_state(), GoalStatus.ABORTED)
        result = self.move.get_result()
        self.assertEqual(result.error_code, MoveToolResult.DRIVER_FAULT, result.message)
        self.rec.wait_for(lambda: len(self.rec.fjt_results) > n_results, "the driver's trajectory result", 10.0)
        fjt = self.rec.fjt_results[-1]
        rospy.loginfo("arm_motion_sim: driver fault -> move_tool aborted: %s", result.message)
        self.assertEqual(fjt.status.status, GoalStatus.ABORTED)
        self.assertTrue(result.message.startswith("driver: "))
        self.assertIn(fjt.result.error_string or fjt.status.text, result.message)
        self.rec.wait_for(lambda: self.rec.driver_state == "fault", "the driver in fault", 10.0)

    # ------------------------------------------------------------------ insertion
    def case_insertion(self):
        """capture_world from the start pose and its views: occupied cells all round the hole's rim (compared with the
        scene in the true frame); the goal found in those cells (hole and plate), the insertion and retrace with zero
        contacts on the true arm.  The base may start displaced (sim.launch base_start_pose): nothing tells the
        product; the test maps the product's odom into the true one through tf odom -> base_link / sim/base_link."""
        capture = rospy.ServiceProxy("/arm_motion/capture_world", Trigger)
        rospy.wait_for_service("/arm_motion/capture_world", 30.0)
        r = capture()
        rospy.loginfo("arm_motion_sim: capture_world: %s", r.message)
        self.assertTrue(r.success, r.message)
        self.assertNotIn("skipped", r.message)
        cells = world.cells_array(rospy.wait_for_message("/arm_motion/occupied_cells", PointCloud2, 20.0))
        true_from_est = self.true_from_estimate()
        counts = world.rim_coverage(world.transform_points(true_from_est, cells))
        rospy.loginfo("arm_motion_sim: %d occupied cells, around the rim (24 sectors of 15 deg, within 30 mm): %s",
                      len(cells), counts)
        self.assertTrue(all(c > 0 for c in counts), "sectors of the rim without an occupied cell: %s" % counts)
        found = world.insertion_goal(cells)
        self.assertIsNotNone(found, "no hole found in the occupied cells")
        position, q, hole = found
        centre_true = world.transform_points(true_from_est, hole["centre"][None])[0]
        rospy.loginfo("arm_motion_sim: hole found at %s (true frame; scene: %s), radius %.1f mm, plate %.3f m behind",
                      np.round(centre_true, 4), world.HOLE_CENTRE, 1e3 * hole["radius"], hole["plate_distance"])
        self.assertLess(np.linalg.norm(centre_true[1:] - world.HOLE_CENTRE[1:]), 0.03)
        start_tool = self.tool_in("odom")
        goal = pose_stamped("odom", position[0], position[1], position[2], *q)
        self.move.send_goal(MoveToolGoal(target=goal, mode=MoveToolGoal.INSERTION))
        self.assertTrue(self.move.wait_for_result(rospy.Duration(600.0)))
        result = self.move.get_result()
        self.assertEqual(result.error_code, MoveToolResult.SUCCESS, result.message)
        rospy.loginfo("arm_motion_sim: insertion planned in %.3f s, %.1f s trajectory, clearance %.1f mm, "
                      "commanded error %.2f mm", result.planning_time, result.duration, 1e3 * result.min_clearance,
                      1e3 * result.position_error)
        reached = self.tool_in("odom")
        reached_true = world.transform_points(
            true_from_est, np.array([[reached.translation.x, reached.translation.y, reached.translation.z]]))[0]
        self.assertGreater(reached_true[0], 1.50)  # beyond the wall (x = 1.44 .. 1.46)
        # On from the insertion's end with the spine kept (as the mission reaches its lines): 10 mm sideways (30 mm
        # bends link 13, still in the hole, into its rim: refused); the retrace then first goes back to the end.
        side = pose_stamped("odom", reached.translation.x, reached.translation.y + 0.01, reached.translation.z,
                            reached.rotation.x, reached.rotation.y, reached.rotation.z, reached.rotation.w)
        self.move.send_goal(MoveToolGoal(target=side, mode=MoveToolGoal.KEEP_SPINE, speed_scale=0.5))
        self.assertTrue(self.move.wait_for_result(rospy.Duration(300.0)))
        result = self.move.get_result()
        self.assertEqual(result.error_code, MoveToolResult.SUCCESS, result.message)
        moved = self.tool_in("odom")
        self.assertLess(abs(moved.translation.y - side.pose.position.y), 0.005)
        self.move.send_goal(MoveToolGoal(mode=MoveToolGoal.RETRACE))
        self.assertTrue(self.move.wait_for_result(rospy.Duration(600.0)))
        result = self.move.get_result()
        self.assertEqual(result.error_code, MoveToolResult.SUCCESS, result.message)
        back = self.tool_in("odom")
        self.assertLess(abs(back.translation.x - start_tool.translation.x), 0.01)
        with self.rec.cond:
            rospy.loginfo("arm_motion_sim: %d collision reports, %d in contact, min distance %.1f mm",
                          self.rec.collisions, self.rec.contacts, 1e3 * self.rec.min_distance)
            self.assertGreater(self.rec.collisions, 100)
            self.assertEqual(self.rec.contacts, 0)

    def true_from_estimate(self):
        """The true odom from the product's odom: the same base, estimated (odom -> base_link) and true
        (odom -> sim/base_link)."""
        est = world.isometry(
            self.tf.lookup_transform("odom", "base_link", rospy.Time(0), rospy.Duration(10.0)).transform)
        true = world.isometry(
            self.tf.lookup_transform("odom", "sim/base_link", rospy.Time(0), rospy.Duration(10.0)).transform)
        return true @ np.linalg.inv(est)

    # ------------------------------------------------------------------ tool_path
    def case_tool_path(self):
        client = actionlib.SimpleActionClient("/arm_motion/follow_tool_path", FollowToolPathAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(30.0)))
        cont = rospy.ServiceProxy("/arm_motion/continue_tool_path", Trigger)
        t = self.tf.lookup_transform("odom", "probe", rospy.Time(0), rospy.Duration(10.0)).transform

        def plan(offsets):
            g = FollowToolPathGoal(tip_frame="probe", tool_speed=0.005, stop_at_points=True)
            g.plan.header.frame_id = "odom"
            for i, (dy, dz) in enumerate(offsets):
                sp = ScanPoint(line=0, index=i)
                sp.pose = pose_stamped("odom", t.translation.x, t.translation.y + dy, t.translation.z + dz,
                                       t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w).pose
                g.plan.points.append(sp)
            return g

        bad = plan([(0.005, 0.0), (float("nan"), 0.0)])
        client.send_goal_and_wait(bad, rospy.Duration(30.0))
        self.assertEqual(client.get_result().error_code, FollowToolPathResult.INVALID_INPUT)
        self.assertIn("plan.points[1].pose.position", client.get_result().message)
        waits = []
        lock = threading.Condition()

        def on_feedback(fb):
            with lock:
                if fb.waiting and (not waits or waits[-1] != fb.point):
                    waits.append(fb.point)
                lock.notify_all()

        client.send_goal(plan([(0.005, 0.0), (0.015, 0.0), (0.015, 0.01)]), feedback_cb=on_feedback)
        for k in range(2):
            end = time.monotonic() + 120.0
            with lock:
                while len(waits) <= k:
                    self.assertLess(time.monotonic(), end, "no stop at point %d" % k)
                    self.assertNotEqual(client.get_state(), GoalStatus.ABORTED, str(client.get_result()))
                    lock.wait(0.2)
            # Stopped at point k: the true arm stands (two sim states 0.2 s apart within 0.01 deg).
            a = self.rec.latest()
            t0 = time.monotonic()
            self.rec.wait_for(lambda: self.rec.sim[-1][0] > t0 + 0.2, "sim/joint_states", 5.0)
            self.assertLess(max_joint_change_deg(self.rec.latest(), a), 0.01)
            self.assertTrue(cont().success)
        self.assertTrue(client.wait_for_result(rospy.Duration(120.0)))
        r = client.get_result()
        rospy.loginfo("arm_motion_sim: tool path: %s, stops at %s, %d points, max deviation %.4f mm, largest joint "
                      "step %.2f deg", r.message or "success", waits, r.points_reached, 1e3 * r.max_deviation,
                      math.degrees(r.max_joint_step))
        self.assertEqual(r.error_code, FollowToolPathResult.SUCCESS, r.message)
        self.assertEqual(r.points_reached, 3)
        self.assertEqual(waits, [0, 1])
        self.assertLess(r.max_deviation, 0.0005)

    def test_case(self):
        getattr(self, "case_" + rospy.get_param("~case"))()


if __name__ == "__main__":
    rospy.init_node("arm_motion_sim_test")
    rostest.rosrun("snake_ik", "arm_motion_sim", ArmMotionSim)
