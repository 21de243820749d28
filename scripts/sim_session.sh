# shellcheck shell=bash
# Sourced, not run: starts launch/sim.launch in the background for a script and stops it again, the block the
# operator and bench scripts (demo, soak, make_map, bench_*, *screenshot*, record_nav_bag) share.
#
#   source scripts/sim_session.sh
#   sim_session_env devel/setup.bash        # PATH=/usr/bin:/bin first, ROS's setup sourced (with set +u)
#   sim_session_private NAME TAG            # private master port, bus sockets, no instrument port, log in /tmp
#   sim_session_start scene:=plant_room ... # roslaunch in the background, sim_session_stop on EXIT
#   sim_session_wait_up                     # optional: until /robot_description is on the master
#   ... "$sim_session_log" ...
#
# State (plain shell variables, set them before sim_session_start to override the defaults):
#   sim_session_launch    launch file (default launch/sim.launch, relative to the current directory)
#   sim_session_port      master port for `roslaunch -p` (default: the port of $ROS_MASTER_URI, else 11311)
#   sim_session_bus_args  sim.launch arguments of the private buses (bus_socket, base_bus_socket, instrument_port)
#   sim_session_log       roslaunch's stdout + stderr (default: mktemp -t sim_session.XXXXXX.log)
#   sim_session_signal    the signal sim_session_stop sends to roslaunch (default TERM: a background job of a
#                         script ignores SIGINT unless the program installs its own handler)
#   sim_session_pid       roslaunch's process id while it runs (empty once stopped)

sim_session_launch="${sim_session_launch:-launch/sim.launch}"
sim_session_port="${sim_session_port:-}"
sim_session_log="${sim_session_log:-}"
sim_session_signal="${sim_session_signal:-TERM}"
sim_session_pid=""
if [ -z "${sim_session_bus_args+x}" ]; then sim_session_bus_args=(); fi

# sim_session_env [SETUP]: puts /usr/bin:/bin first on PATH (the ROS of Debian, not a pyenv python) and sources
# SETUP (default devel/setup.bash) with nounset off, since ROS's setup scripts read unset variables; nounset is on
# afterwards.
sim_session_env() {
  case "$PATH" in
    /usr/bin:/bin:*) ;;
    *) export PATH="/usr/bin:/bin:$PATH" ;;
  esac
  set +u
  # shellcheck disable=SC1090,SC1091
  source "${1:-devel/setup.bash}"
  set -u
}

# sim_session_master PORT [HOST]: the master on HOST:PORT (HOST default localhost), exported as ROS_MASTER_URI.
sim_session_master() {
  sim_session_port="$1"
  export ROS_MASTER_URI="http://${2:-localhost}:$1"
}

# sim_session_bus ARM_SOCKET BASE_SOCKET INSTRUMENT_PORT: private arm and base bus sockets and the instrument's
# port (0: none), so the launch may run beside other launches.
sim_session_bus() {
  sim_session_bus_args=(bus_socket:="$1" base_bus_socket:="$2" instrument_port:="$3")
}

# sim_session_private NAME TAG: the private session of a bench or tool script: master port $ROS_PORT or
# 11500 + pid % 400 on localhost, bus sockets /tmp/snake_TAG_{arm,base}_<pid>.sock, no instrument port, and (unless
# sim_session_log is set already) the launch log in a new /tmp/NAME.XXXXXX.log.
sim_session_private() {
  sim_session_master "${ROS_PORT:-$((11500 + $$ % 400))}"
  sim_session_bus "/tmp/snake_$2_arm_$$.sock" "/tmp/snake_$2_base_$$.sock" 0
  if [ -z "$sim_session_log" ]; then sim_session_log="$(mktemp -t "$1.XXXXXX.log")"; fi
}

# sim_session_start [SIM.LAUNCH ARGS...]: roslaunch -p PORT LAUNCH BUS_ARGS ARGS in the background, its output in
# $sim_session_log, its pid in $sim_session_pid, and `trap sim_session_stop EXIT` (a script with more to clean up
# sets its own EXIT trap afterwards and calls sim_session_stop from it).  Returns at once: the callers' tools wait
# for the nodes they need (or call sim_session_wait_up).
sim_session_start() {
  if [ -z "$sim_session_port" ]; then
    sim_session_port="${ROS_MASTER_URI:-http://localhost:11311}"
    sim_session_port="${sim_session_port##*:}"
    sim_session_port="${sim_session_port%%/*}"
  fi
  if [ -z "$sim_session_log" ]; then sim_session_log="$(mktemp -t sim_session.XXXXXX.log)"; fi
  roslaunch -p "$sim_session_port" "$sim_session_launch" "${sim_session_bus_args[@]}" "$@" >"$sim_session_log" 2>&1 &
  sim_session_pid=$!
  trap sim_session_stop EXIT
}

# sim_session_wait_up [TIMEOUT_S]: waits until the launch has put /robot_description on the master (TIMEOUT_S 0 or
# none: no limit).  Fails, with the log's last lines on stderr, when roslaunch exits first or the time runs out.
sim_session_wait_up() {
  local limit="${1:-0}" waited=0
  until rosparam get /robot_description >/dev/null 2>&1; do
    if [ -z "$sim_session_pid" ] || ! kill -0 "$sim_session_pid" 2>/dev/null; then
      echo "sim_session: roslaunch exited before /robot_description was set; last lines of $sim_session_log:" >&2
      tail -n 30 "$sim_session_log" >&2
      return 1
    fi
    if [ "$limit" != "0" ] && [ "$waited" -ge "$limit" ]; then
      echo "sim_session: no /robot_description after $limit s; last lines of $sim_session_log:" >&2
      tail -n 30 "$sim_session_log" >&2
      return 1
    fi
    sleep 1
    waited=$((waited + 1))
  done
}

# sim_session_stop: sends $sim_session_signal to roslaunch (which stops its nodes with SIGINT) and waits for it.
# Returns the status of the kill: non-zero when roslaunch had exited already (under `set -e` an EXIT trap then ends
# the script with 1, as a crashed launch should); nothing to do, and 0, when no session runs.
sim_session_stop() {
  local pid="$sim_session_pid" rc=0
  sim_session_pid=""
  [ -n "$pid" ] || return 0
  kill -"$sim_session_signal" "$pid" 2>/dev/null || rc=$?
  wait "$pid" 2>/dev/null || true
  return "$rc"
}

# sim_session_rviz_shots OUT CONFIG...: rviz on a virtual screen (xvfb-run, 1280x800) once per CONFIG, the screen
# captured after 20 s with ImageMagick's import: OUT for the first, OUT_2.png ... for the next; rviz's output into
# $sim_session_log.
sim_session_rviz_shots() {
  local out="$1" k=0 config shot
  shift
  for config in "$@"; do
    k=$((k + 1))
    shot="$out"
    if [ "$k" -gt 1 ]; then shot="${out%.png}_$k.png"; fi
    xvfb-run -a -s "-screen 0 1280x800x24" bash -c "rviz -d '$config' >>'$sim_session_log' 2>&1 &
      sleep 20; import -window root '$shot'; kill %1"
    echo "screenshot: $shot"
  done
}
