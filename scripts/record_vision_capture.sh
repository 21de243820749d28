#!/usr/bin/env bash
# Records the small capture of src/snake_vision/test/data/capture_plate that test_capture_io's replay test registers
# again from its files (CaptureReplay.RecordedCaptureGivesTheSameModel): bench_vision renders plate_behind_wall's 8
# views with snake_world's camera (5 good, a blinded one, one mostly of the wall, one 60 mm off; the simulated arm
# error of make bench-vision) and writes them as a capture; vision_offline keeps every 4th pixel of every 4th row
# (160 x 90 per view: about 1.5 MB in all) and registers them with config/vision.yaml, writing the views, poses.txt
# (FK and registered pose of each view, used, reason) and merged.pcd into the test data. Run it from the repository
# root after a build, when the registration is meant to change what it gives; commit the result with the change.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out=src/snake_vision/test/data/capture_plate
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
devel/lib/snake_vision/bench_vision --scene config/scenes/plate_behind_wall.yaml --vision config/vision.yaml \
  --no-compare --capture-dir "$tmp/full" --out "$tmp/bench.json" >/dev/null
rm -rf "$out"
devel/lib/snake_vision/vision_offline --capture "$tmp/full" --vision config/vision.yaml --decimate 4 --out "$out"
du -sh "$out"
