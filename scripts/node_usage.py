#!/usr/bin/env python3
"""CPU share and resident memory of every ROS node started by one roslaunch (its process tree), from /proc.

Only the processes below --pid count, so another launch on the same machine (a second master, another test) never
mixes into the figures.  A node is named by its `__name:=` argument, the master by `rosmaster`.

  scripts/node_usage.py --pid $(pgrep -o -f 'roslaunch.*sim.launch') --seconds 20

prints JSON: per node the share of one core (user, system, total, in %) over the window and its RSS (MiB) at the
end, and the machine's busy and kernel shares (of all cores).  Importable: soak.py uses sample() and usage().
"""
import argparse
import json
import os
import sys
import time

CLK_TCK = os.sysconf("SC_CLK_TCK")
PAGE_KIB = os.sysconf("SC_PAGE_SIZE") // 1024


def _read(path):
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError:
        return None


def _stat_fields(pid):
    raw = _read("/proc/%d/stat" % pid)
    if raw is None:
        return None
    # The command name (field 2) is in parentheses and may contain spaces: split after the last ')'.
    rest = raw[raw.rfind(b")") + 2:].split()
    return rest  # rest[0] is field 3 (state)


def descendants(root):
    """Pids of every live process below @p root (not root itself)."""
    children = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        fields = _stat_fields(int(entry))
        if fields is None:
            continue
        children.setdefault(int(fields[1]), []).append(int(entry))
    out, todo = [], list(children.get(root, []))
    while todo:
        pid = todo.pop()
        out.append(pid)
        todo.extend(children.get(pid, []))
    return out


def node_name(pid):
    raw = _read("/proc/%d/cmdline" % pid)
    if not raw:
        return None
    args = [a.decode(errors="replace") for a in raw.split(b"\0") if a]
    for a in args:
        if a.startswith("__name:="):
            return a[len("__name:="):]
    if any(os.path.basename(a) == "rosmaster" for a in args[:2]):
        return "rosmaster"
    return None


def launch_nodes(root):
    """{node name: pid} of the ROS nodes below the roslaunch process @p root."""
    nodes = {}
    for pid in descendants(root):
        name = node_name(pid)
        if name:
            nodes[name] = pid
    return nodes


def machine_times():
    """(busy, kernel, total) jiffies of all cores since boot."""
    line = _read("/proc/stat").split(b"\n", 1)[0].split()[1:]
    v = [int(x) for x in line]
    user, nice, system, idle, iowait, irq, softirq, steal = (v + [0] * 8)[:8]
    total = user + nice + system + idle + iowait + irq + softirq + steal
    return total - idle - iowait, system + irq + softirq, total


def sample(nodes):
    """A snapshot: per node (utime, stime, rss_kib) and the machine's times, stamped with time.monotonic()."""
    procs = {}
    for name, pid in nodes.items():
        fields = _stat_fields(pid)
        statm = _read("/proc/%d/statm" % pid)
        if fields is None or statm is None:
            continue
        procs[name] = (int(fields[11]), int(fields[12]), int(statm.split()[1]) * PAGE_KIB)
    return {"t": time.monotonic(), "procs": procs, "machine": machine_times()}


def usage(first, last):
    """Per node {cpu, user, system (% of one core), rss_mib} between two samples; machine busy / kernel (% of all)."""
    dt = last["t"] - first["t"]
    out = {"window_s": round(dt, 1), "nodes": {}}
    for name, (u1, s1, rss) in sorted(last["procs"].items()):
        if name not in first["procs"] or dt <= 0:
            continue
        u0, s0, _ = first["procs"][name]
        user = 100.0 * (u1 - u0) / CLK_TCK / dt
        system = 100.0 * (s1 - s0) / CLK_TCK / dt
        out["nodes"][name] = {"cpu": round(user + system, 1), "user": round(user, 1), "system": round(system, 1),
                              "rss_mib": round(rss / 1024.0, 1)}
    b0, k0, t0 = first["machine"]
    b1, k1, t1 = last["machine"]
    if t1 > t0:
        out["machine_busy"] = round(100.0 * (b1 - b0) / (t1 - t0), 1)
        out["machine_kernel"] = round(100.0 * (k1 - k0) / (t1 - t0), 1)
    out["cores"] = os.cpu_count()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pid", type=int, required=True, help="the roslaunch process")
    ap.add_argument("--seconds", type=float, default=20.0, help="measuring window")
    args = ap.parse_args()
    nodes = launch_nodes(args.pid)
    if not nodes:
        print("node_usage: no ROS node below pid %d" % args.pid, file=sys.stderr)
        return 1
    first = sample(nodes)
    time.sleep(args.seconds)
    print(json.dumps(usage(first, sample(nodes)), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
