#!/usr/bin/python3
"""tfm_image end to end on MFMC files written by h5py (test/mfmc_h5py.py): fixed cost and per-frame time.

For each layout (full matrix, half matrix) it writes a 64-element contact capture of a point reflector with
1 frame and with K frames, runs `tfm_image` on each (median of R runs of the whole program, wall clock), and
splits the time into
  fixed cost  = T(1 frame) - per-frame time   (start, open and index the file, setup, delay tables, outputs)
  per frame   = (T(K frames) - T(1 frame)) / (K - 1)
Both come from the same run of this script, so their ratio is meaningful on a noisy machine.

usage: bench_tfm_image.py --tfm-image PATH [--out results.json] [--frames K] [--repeats R] [--elements N]
Prints the figures as JSON (and writes them to --out).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
WRITER = os.path.join(HERE, "..", "test", "mfmc_h5py.py")

# A contact setup on steel; the grid (metres) covers the array and the reflector at 12 mm depth.
SETUP = """tfm:
  grid: {x_min: -0.02, x_max: 0.02, z_min: 0.004, z_max: 0.024, nx: 201, nz: 101}
  matrix: half
couplant: {type: contact}
wave_mode: longitudinal
specimen: {c_l: 6000.0, c_s: 3000.0}
"""


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
    if p.returncode != 0:
        sys.exit("bench_tfm_image: %s failed (%d):\n%s" % (" ".join(cmd), p.returncode, p.stdout))
    return p.stdout


def timed(cmd, repeats):
    times, out = [], ""
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = run(cmd)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out.strip().splitlines()[-1]


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tfm-image", required=True, help="the tfm_image program")
    p.add_argument("--out", help="JSON file to write")
    p.add_argument("--frames", type=int, default=6)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--elements", type=int, default=64)
    p.add_argument("--samples", type=int, default=1000)
    a = p.parse_args(argv)
    if a.frames < 2 or a.repeats < 1:
        p.error("--frames must be >= 2 and --repeats >= 1")
    results = {"elements": a.elements, "samples": a.samples, "frames": a.frames, "repeats": a.repeats,
               "grid_pixels": 201 * 101, "threads": os.cpu_count()}
    with tempfile.TemporaryDirectory(prefix="bench_tfm_image_") as tmp:
        setup = os.path.join(tmp, "contact.yaml")
        with open(setup, "w") as f:
            f.write(SETUP)
        for layout in ("fmc", "half"):
            name = "full" if layout == "fmc" else "half"
            t = {}
            for frames in (1, a.frames):
                path = os.path.join(tmp, "%s_%d.mfmc" % (layout, frames))
                run([sys.executable, WRITER, "write", path, "--layout", layout, "--content", "echo",
                     "--elements", str(a.elements), "--frames", str(frames), "--samples", str(a.samples),
                     "--reflector", "0,0.012", "--reflector-step", "0.0005"])
                results["%s_file_bytes_%d_frames" % (name, frames)] = os.path.getsize(path)
                cmd = [a.tfm_image, "--mfmc", path, "--setup", setup, "--out", os.path.join(tmp, "out")]
                if frames > 1:
                    cmd.append("--all")
                t[frames], summary = timed(cmd, a.repeats)
                results["%s_summary_%d_frames" % (name, frames)] = summary
            per_frame = (t[a.frames] - t[1]) / (a.frames - 1)
            results["%s_total_1_frame_s" % name] = round(t[1], 4)
            results["%s_total_%d_frames_s" % (name, a.frames)] = round(t[a.frames], 4)
            results["%s_per_frame_s" % name] = round(per_frame, 4)
            results["%s_fixed_cost_s" % name] = round(t[1] - per_frame, 4)
    results["half_over_full_per_frame"] = round(results["half_per_frame_s"] / results["full_per_frame_s"], 3)
    text = json.dumps(results, indent=2, sort_keys=True)
    print(text)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
