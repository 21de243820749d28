#!/usr/bin/env bash
# Sources the workspace, then runs the given command (default: the simulated inspection, scripts/demo.sh).
set -e
export PATH="/usr/bin:/bin:$PATH"
# shellcheck disable=SC1091
source /opt/snake_ws/devel/setup.bash
cd /opt/snake_ws
exec "$@"
