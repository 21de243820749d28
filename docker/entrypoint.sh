#!/usr/bin/env bash
# Sources the install space, then runs the given command (default: the simulated inspection,
# /opt/snake/lib/snake_bringup/demo.sh; on the robot: roslaunch snake_bringup robot.launch).
set -e
export PATH="/usr/bin:/bin:$PATH"
set +u
# shellcheck disable=SC1091
source /opt/snake/setup.bash
exec "$@"
