# Entry points.  Each target installs what it needs (scripts/setup.sh is idempotent) and builds first.
#   make demo      the main job: the simulated robot, headless (DURATION=20 s by default)
#   make test      build + every test; closing line "N passed, N failed, N skipped"
#   make test-stress  the same suite with two busy CPU hogs beside it (scripts/test_stress.sh), same closing line
#   make soak      sim.launch beside two CPU hogs for DURATION s (default 1800) with acquisitions and trajectories;
#                  prints faults, trajectories, CPU per node, RSS as JSON (scripts/soak.sh)
#   make bench-ik  IK benchmark -> bench/results/ik.json (also bench-can, bench-tfm, bench-tfm-image, bench-tfm-gpu,
#                  bench-lidar, bench-localization, bench-nav, bench-motion,
#                  bench-vision, bench-servo)
#   make screenshot-motion / screenshot-vision  rviz pictures under Xvfb -> docs/images/
#   make map-plant-room  rebuilds config/maps/plant_room.{yaml,pgm} by ICP-SLAM in the simulator (scripts/make_map.sh)
.PHONY: all setup build test test-stress soak demo urdf bench-ik bench-can bench-tfm bench-tfm-image bench-tfm-gpu \
	bench-lidar bench-localization bench-nav bench-motion bench-vision bench-servo screenshot-motion screenshot-vision map-plant-room clean

all: build

setup:
	scripts/setup.sh

build: setup
	scripts/build.sh

test:
	scripts/test.sh

test-stress:
	scripts/test_stress.sh

soak: build
	scripts/soak.sh --duration $${DURATION:-1800}

demo: build
	scripts/demo.sh

# Regenerates urdf/snake.urdf from config/arm.yaml and config/base.yaml.
urdf:
	/usr/bin/python3 scripts/generate_urdf.py

bench-ik: build
	mkdir -p bench/results
	devel/lib/snake_kinematics/bench_ik --arm config/arm.yaml --urdf urdf/snake.urdf --out bench/results/ik.json

bench-can: build
	mkdir -p bench/results
	devel/lib/snake_sim/bench_can --out bench/results/can.json

bench-tfm: build
	mkdir -p bench/results
	devel/lib/snake_ut/bench_tfm --out bench/results/tfm.json

# tfm_image end to end on 64-element MFMC files written by h5py: fixed cost and per-frame time, full and half matrix.
bench-tfm-image: build
	mkdir -p bench/results
	/usr/bin/python3 src/snake_ut/bench/bench_tfm_image.py --tfm-image devel/lib/snake_ut/tfm_image \
	  --out bench/results/tfm_image.json

# GPU frame rates (64 and 128 elements) of the optional CUDA backend; null with the reason where there is no GPU.
bench-tfm-gpu: build
	mkdir -p bench/results
	devel/lib/snake_ut/bench_tfm_cuda --out bench/results/tfm_gpu.json

# Simulated 2-D lidar: time per revolution and the range noise measured against its model (plant_room scene).
bench-lidar: build
	mkdir -p bench/results
	devel/lib/snake_world/bench_lidar config/scenes/plant_room.yaml config/sim_lidar.yaml --out bench/results/lidar.json

# Localisation error against the simulator's true pose while driving an 11 m loop in plant_room (mean and max,
# position and heading).
bench-localization: build
	scripts/bench_localization.sh bench/results/localization.json

# Navigation to the work pose from 5 starts in plant_room (docking): success, time, final error against the truth,
# localisation error, lidar noise against its model.
bench-nav: build
	scripts/bench_nav.sh bench/results/nav.json

# Arm motion server (issue 13): insertion planning (10 start poses, model), tool paths on the pipe (model), and in the
# simulator the IK service round trip, a tool move against FK and truth, and insertions through the hole from 10 start
# poses of the base (displaced up to 100 mm / 5 deg, not told to the product) with the collision monitor's contacts
# (INSERTIONS=10, RETRACES=1 by default; ~4 min per start pose).
bench-motion: build
	scripts/bench_motion.sh bench/results/motion.json

# rviz picture (Xvfb) of the arm motion server: spines, planned tip path, occupied cells, the arm in the hole.
screenshot-motion: build
	scripts/screenshot_motion.sh docs/images/arm_motion_rviz.png

screenshot-vision: build
	scripts/screenshot_vision.sh docs/images/vision_rviz.png

# Registration + merge + segmentation + surface fit of simulated depth views (snake_world's camera, no ROS master):
# plate_behind_wall -> bench/results/vision.json, pipe_girth_weld -> bench/results/vision_pipe.json.
bench-vision: build
	mkdir -p bench/results
	devel/lib/snake_vision/bench_vision --scene config/scenes/plate_behind_wall.yaml --vision config/vision.yaml \
	  --knot-spacing 0.005 --out bench/results/vision.json
	devel/lib/snake_vision/bench_vision --scene config/scenes/pipe_girth_weld.yaml --vision config/vision.yaml \
	  --knot-spacing 0.010 --no-compare --out bench/results/vision_pipe.json

# Visual servo in the simulator (plate_behind_wall): capture, insertion, TARGETS scan plan points (the first REPEATS
# times) open loop and closed loop against sim/probe_pose -> bench/results/servo.json.  AT=standoff (default here):
# compared at the measuring standoff, since arm_motion reaches no pose forward of the inserted standoff in this scene.
bench-servo: build
	AT=$${AT:-standoff} scripts/bench_servo.sh bench/results/servo.json

# The shipped plant_room map: the simulated base driven through both rooms with the ICP-SLAM mapper running.
map-plant-room: build
	scripts/make_map.sh config/maps/plant_room.yaml

clean:
	rm -rf build devel install
