#!/usr/bin/env python3
"""Checks an install space of the workspace, from inside an environment that sourced only its setup.bash.

Run by scripts/test_install.sh (which builds the install space, moves it to a temporary prefix and starts this
script in a clean environment); writes one JUnit XML with a test case per check:
  environment       no path of the source tree on ROS_PACKAGE_PATH, CMAKE_PREFIX_PATH, PATH, LD_LIBRARY_PATH,
                    PYTHONPATH; every installed package is found by rospack in the install space
  installed_files   launch/, config/ (scenes, rviz) and urdf/ installed unchanged under share/snake_bringup, the
                    operator scripts under lib/snake_bringup, the IK plugin XML and its library
  no_source_paths   no installed ELF file contains the source tree's path; other files name it only as the
                    configured install prefix (catkin's setup files, CMake configs)
  launch_files      every installed launch file passes roslaunch-check (it parses; every node it names exists), and
                    every node of ours resolves to a program of the install space
  robot_launch      `roslaunch --nodes snake_bringup robot.launch` lists the hardware nodes and no simulator
  sim_launch        `roslaunch snake_bringup sim.launch` comes up headless: every node alive and running the
                    install space's program, joint_states with the arm model's joints, the arm driver enabled and,
                    once homed through ~home, OK; the base driver OK; ut_imaging's ~acquire offered
"""
import argparse
import os
import re
import signal
import socket
import subprocess
import sys
import time
import traceback
import xml.etree.ElementTree as ET

OUR_PACKAGES = ["snake_arm_driver", "snake_base_driver", "snake_bringup", "snake_can", "snake_common", "snake_ik",
                "snake_kinematics", "snake_msgs", "snake_sim", "snake_ut", "snake_world"]
SIM_NODES = ["/sim_can_bus", "/sim_arm_plant", "/sim_base_can_bus", "/sim_base_plant", "/base_driver",
             "/snake_arm_driver", "/robot_state_publisher", "/sim_camera", "/sim_lidar", "/collision_monitor",
             "/sim_instrument", "/ut_imaging"]
ROBOT_NODES = ["/snake_arm_driver", "/base_driver", "/robot_state_publisher", "/camera/realsense2_camera",
               "/ut_imaging"]
SIMULATOR_PACKAGES = ["snake_sim", "snake_world"]


class CheckFailed(Exception):
    pass


def require(ok, message):
    if not ok:
        raise CheckFailed(message)


def under(path, root):
    path = os.path.realpath(path)
    root = os.path.realpath(root)
    return path == root or path.startswith(root + os.sep)


class Checks:
    def __init__(self, args):
        self.prefix = os.path.realpath(args.prefix)
        self.source = os.path.realpath(args.source_root)
        self.source_given = os.path.abspath(args.source_root)
        self.work = args.work
        self.timeout = args.timeout
        self.share = os.path.join(self.prefix, "share", "snake_bringup")

    # ---- environment ----
    def environment(self):
        problems = []
        for var in ("ROS_PACKAGE_PATH", "CMAKE_PREFIX_PATH", "PATH", "LD_LIBRARY_PATH", "PYTHONPATH", "PKG_CONFIG_PATH"):
            for entry in os.environ.get(var, "").split(os.pathsep):
                if entry and under(entry, self.source):
                    problems.append("%s has %s (source tree)" % (var, entry))
        require(under(os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep)[0], self.prefix),
                "CMAKE_PREFIX_PATH does not start with the install space: %s" % os.environ.get("CMAKE_PREFIX_PATH"))
        for pkg in OUR_PACKAGES:
            out = subprocess.run(["rospack", "find", pkg], capture_output=True, text=True)
            path = out.stdout.strip()
            if out.returncode != 0 or not under(path, self.prefix):
                problems.append("rospack find %s -> %r %s" % (pkg, path, out.stderr.strip()))
        require(not problems, "\n".join(problems))

    # ---- installed files ----
    def installed_files(self):
        problems = []
        for folder in ("launch", "config", "urdf"):
            src_root = os.path.join(self.source, folder)
            for dirpath, _, files in os.walk(src_root):
                for name in files:
                    src = os.path.join(dirpath, name)
                    dst = os.path.join(self.share, folder, os.path.relpath(src, src_root))
                    if not os.path.isfile(dst):
                        problems.append("missing %s" % os.path.relpath(dst, self.prefix))
                    elif open(src, "rb").read() != open(dst, "rb").read():
                        problems.append("differs from the source tree: %s" % os.path.relpath(dst, self.prefix))
        for script in ("sim_status.py", "demo_move.py", "demo_acquire.py", "demo.sh"):
            path = os.path.join(self.prefix, "lib", "snake_bringup", script)
            if not os.access(path, os.X_OK):
                problems.append("operator script not installed executable: %s" % os.path.relpath(path, self.prefix))
        # pluginlib finds the IK plugins through snake_ik's export, and the library the XML names.
        out = subprocess.run(["rospack", "plugins", "--attrib=plugin", "snake_ik"], capture_output=True, text=True)
        xml_files = [line.split(None, 1)[1].strip() for line in out.stdout.splitlines() if len(line.split(None, 1)) == 2]
        require(xml_files, "rospack plugins --attrib=plugin snake_ik finds no plugin XML: %s" % out.stderr.strip())
        for xml_file in xml_files:
            if not under(xml_file, self.prefix) or not os.path.isfile(xml_file):
                problems.append("plugin XML %s is not an installed file" % xml_file)
                continue
            for lib in ET.parse(xml_file).getroot().iter("library"):
                so = os.path.join(self.prefix, lib.get("path") + ".so")
                if not os.path.isfile(so):
                    problems.append("%s names %s, not installed" % (os.path.basename(xml_file), so))
        require(not problems, "\n".join(problems))

    # ---- no source-tree path in the installed files ----
    def no_source_paths(self):
        # The tree as given and as resolved (they differ where it is reached through a link).
        needles = sorted({self.source_given.encode(), self.source.encode()})
        problems = []
        checked = 0
        for dirpath, _, files in os.walk(self.prefix):
            for name in files:
                path = os.path.join(dirpath, name)
                if os.path.islink(path):
                    continue
                data = open(path, "rb").read()
                checked += 1
                for needle in needles:
                    if needle not in data:
                        continue
                    rel = os.path.relpath(path, self.prefix)
                    if data.startswith(b"\x7fELF"):
                        problems.append("binary %s contains %s" % (rel, needle.decode()))
                        continue
                    # catkin's setup files and CMake configs name the configured prefix, the workspace's install/.
                    allowed = re.compile(re.escape(needle) + rb"/install(?![\w.-])")
                    for line in data.splitlines():
                        if needle in line and line.count(needle) > len(allowed.findall(line)):
                            problems.append("%s names the source tree: %s" %
                                            (rel, line.decode(errors="replace").strip()[:200]))
                            break
        require(checked > 0, "no file in %s" % self.prefix)
        require(not problems, "\n".join(problems))

    # ---- launch files ----
    def launch_files(self):
        import roslaunch.config
        import roslaunch.rlutil
        import roslib.packages
        import rospkg

        rospack = rospkg.RosPack()
        problems = []
        launch_dir = os.path.join(self.share, "launch")
        files = sorted(f for f in os.listdir(launch_dir) if f.endswith(".launch"))
        require("robot.launch" in files and "sim.launch" in files, "launch files installed: %s" % files)
        argv = sys.argv
        for name in files:
            path = os.path.join(launch_dir, name)
            # roslaunch reads name:=value arguments from sys.argv; replay.launch requires one (the bag).
            sys.argv = [argv[0]] + (["bag:=/nonexistent.bag"] if name == "replay.launch" else [])
            try:
                error = roslaunch.rlutil.check_roslaunch(path)
                config = None if error else roslaunch.config.load_config_default([path], 11311, verbose=False)
            finally:
                sys.argv = argv
            if error:
                problems.append("roslaunch-check %s:\n  %s" % (name, error.replace("\n", "\n  ")))
                continue
            for node in config.nodes:
                if node.package not in OUR_PACKAGES:
                    continue
                found = roslib.packages.find_node(node.package, node.type, rospack=rospack)
                if not found or not all(under(f, self.prefix) for f in found):
                    problems.append("%s: node %s/%s -> %s, not a program of the install space" %
                                    (name, node.package, node.type, found))
        require(not problems, "\n".join(problems))

    def robot_launch(self):
        out = subprocess.run(["roslaunch", "--nodes", "snake_bringup", "robot.launch"], capture_output=True, text=True)
        require(out.returncode == 0, "roslaunch --nodes snake_bringup robot.launch failed:\n%s%s" %
                (out.stdout, out.stderr))
        nodes = sorted(out.stdout.split())
        require(nodes == sorted(ROBOT_NODES), "robot.launch nodes %s, expected %s" % (nodes, sorted(ROBOT_NODES)))
        import roslaunch.config
        config = roslaunch.config.load_config_default([os.path.join(self.share, "launch", "robot.launch")], 11311,
                                                      verbose=False)
        sim = ["%s/%s" % (n.package, n.type) for n in config.nodes if n.package in SIMULATOR_PACKAGES]
        require(not sim, "robot.launch starts simulator nodes: %s" % sim)
        buses = {key: config.params[key].value for key in ("/snake_arm_driver/bus_uri", "/base_driver/bus_uri")
                 if key in config.params}
        expected = {"/snake_arm_driver/bus_uri": "socketcan://can0", "/base_driver/bus_uri": "socketcan://can1"}
        require(buses == expected, "robot.launch buses %s, expected %s" % (buses, expected))

    # ---- sim.launch from the install space ----
    def sim_launch(self):
        port = free_port()
        instrument_port = free_port()
        os.environ["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % port
        log_path = os.path.join(self.work, "sim_launch.log")
        cmd = ["roslaunch", "-p", str(port), "snake_bringup", "sim.launch", "headless:=true",
               "output_dir:=%s" % os.path.join(self.work, "output"),
               "bus_socket:=%s" % os.path.join(self.work, "arm_can.sock"),
               "base_bus_socket:=%s" % os.path.join(self.work, "base_can.sock"),
               "instrument_port:=%d" % instrument_port,
               "collision_monitor:=true"]  # off by default (a test-only node); the installed one must run too
        with open(log_path, "w") as log:
            launch = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            self._check_running_system(launch)
        except CheckFailed as e:
            tail = open(log_path, errors="replace").read()[-4000:]
            raise CheckFailed("%s\n--- roslaunch output (last 4000 characters) ---\n%s" % (e, tail))
        finally:
            stop(launch)

    def _check_running_system(self, launch):
        import rosgraph
        import rosnode
        import rospy
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
        from sensor_msgs.msg import JointState
        from std_srvs.srv import Trigger

        deadline = time.time() + self.timeout

        def wait_for(what, predicate):
            while time.time() < deadline:
                require(launch.poll() is None, "roslaunch exited with %s while waiting for %s" % (launch.returncode, what))
                value = predicate()
                if value:
                    return value
                time.sleep(0.2)
            raise CheckFailed("not within %.0f s: %s" % (self.timeout, what))

        wait_for("the ROS master", rosgraph.is_master_online)
        rospy.init_node("check_install", anonymous=True, disable_signals=True)
        arm_states = []
        diagnostics = {}
        rospy.Subscriber("/joint_states", JointState,
                         lambda m: arm_states.append(m) if "feed_joint" in m.name else None, queue_size=5)

        def on_diagnostics(msg):
            for st in msg.status:
                diagnostics[st.name] = st

        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diagnostics, queue_size=20)

        # The joints of the arm model the driver loaded (config/arm.yaml from the install space: feed + 16 joints).
        state = wait_for("joint_states from the arm driver", lambda: arm_states[-1] if arm_states else None)
        expected = ["feed_joint"] + ["snake_joint_%d" % i for i in range(1, 17)]
        require(list(state.name) == expected, "joint_states names %s, expected %s" % (list(state.name), expected))

        def driver_state():
            st = diagnostics.get("snake_arm_driver: driver")
            return st and {kv.key: kv.value for kv in st.values}.get("state")

        got = wait_for("the arm driver's auto init (state enabled or fault)",
                       lambda: driver_state() if driver_state() in ("enabled", "fault") else None)
        require(got == "enabled", "arm driver state %s: %s" % (got, diagnostics["snake_arm_driver: driver"].message))
        # Enabled but not homed is a WARN; homing stores the zero pose under $HOME (the test's) and makes it OK.
        rospy.wait_for_service("/snake_arm_driver/home", timeout=max(1.0, deadline - time.time()))
        reply = rospy.ServiceProxy("/snake_arm_driver/home", Trigger)()
        require(reply.success, "~home refused: %s" % reply.message)
        for name in ("snake_arm_driver: driver", "base_driver: driver"):
            wait_for("%s diagnostics OK (last: %s)" % (name, diagnostics.get(name) and diagnostics[name].message),
                     lambda: diagnostics.get(name) is not None and diagnostics[name].level == DiagnosticStatus.OK)
        rospy.wait_for_service("/ut_imaging/acquire", timeout=max(1.0, deadline - time.time()))

        # Every node alive, and each runs the program of the install space (/proc/PID/exe of the node's pid).
        problems = []
        for node in SIM_NODES:
            wait_for("node %s registered" % node, lambda: node in rosnode.get_node_names())
            if not rosnode.rosnode_ping(node, max_count=1, verbose=False):
                problems.append("%s does not answer" % node)
                continue
            uri = rosnode.get_api_uri(rospy.get_master(), node)
            code, _, pid = rosnode.ServerProxy(uri).getPid("/check_install")
            exe = os.path.realpath("/proc/%d/exe" % pid) if code == 1 else "?"
            # Python nodes run /usr/bin/python3; robot_state_publisher is Debian's.
            if node != "/robot_state_publisher" and not under(exe, self.prefix):
                problems.append("%s runs %s, not a program of the install space" % (node, exe))
        require(not problems, "\n".join(problems))
        require(launch.poll() is None, "roslaunch exited with %s" % launch.returncode)


def xml_text(text):
    """Text JUnit XML can carry: terminal colour codes and other control characters removed."""
    text = re.sub(r"\x1b\[[0-9;]*[A-Za-z]", "", text)
    return re.sub(r"[\x00-\x08\x0b\x0c\x0e-\x1f]", "", text)


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop(process):
    if process.poll() is not None:
        return
    os.killpg(process.pid, signal.SIGINT)
    try:
        process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def write_junit(path, results, total_time):
    suite = ET.Element("testsuite", name="snake_install", tests=str(len(results)),
                       failures=str(sum(1 for r in results if r[2])), errors="0", skipped="0",
                       time="%.3f" % total_time)
    for name, seconds, failure in results:
        case = ET.SubElement(suite, "testcase", classname="snake_install.InstallSpace", name=name,
                             time="%.3f" % seconds)
        if failure:
            failure = xml_text(failure)
            ET.SubElement(case, "failure", message=failure.splitlines()[0][:200]).text = failure
    os.makedirs(os.path.dirname(path), exist_ok=True)
    ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--prefix", required=True, help="the install space (its setup.bash is sourced)")
    ap.add_argument("--source-root", required=True, help="the repository the install space was built from")
    ap.add_argument("--work", required=True, help="scratch directory (logs, sockets, outputs)")
    ap.add_argument("--junit", required=True, help="JUnit XML result file")
    ap.add_argument("--timeout", type=float, default=90.0, help="seconds for sim.launch to come up")
    args = ap.parse_args()
    checks = Checks(args)
    results = []
    start = time.time()
    for name in ("environment", "installed_files", "no_source_paths", "launch_files", "robot_launch",
                 "sim_launch"):
        t0 = time.time()
        failure = None
        try:
            getattr(checks, name)()
        except CheckFailed as e:
            failure = str(e)
        except Exception:  # a broken check is a failure of this test, reported with its traceback
            failure = traceback.format_exc()
        seconds = time.time() - t0
        results.append((name, seconds, failure))
        print("install test %-16s %s (%.1f s)%s" % (name, "FAILED" if failure else "ok", seconds,
                                                    "\n  " + failure.replace("\n", "\n  ") if failure else ""))
        sys.stdout.flush()
    write_junit(args.junit, results, time.time() - start)
    return 1 if any(r[2] for r in results) else 0


if __name__ == "__main__":
    sys.exit(main())
