# SPDX-License-Identifier: Apache-2.0
# Sourced by the nodes' integration tests (ros/test/ros_integration.sh,
# ros2/test/ros2_integration.sh): every process they start runs in its own process group and is
# stopped on exit, whatever happens; on failure the logs are printed; LIMO_ROS_TEST_KEEP=1 keeps
# the work directory.
#
# Before sourcing, set: pg_name (the test's name, for messages), work (its work directory);
# optionally pg_strict_stop=1 (stop fails when a group ignores SIGINT for 10 s).
groups=()
pg_strict_stop=${pg_strict_stop:-0}

# Stops every process group started here (SIGINT first: recorders close their bags, nodes print
# their final lines), then removes the work directory.
cleanup() {
  local code=$?
  # SIGINT, then SIGTERM (a background job ignores a SIGINT that arrives before its program has
  # set a handler), then SIGKILL.
  local sig
  for sig in INT TERM; do
    for pg in "${groups[@]}"; do kill -"$sig" -- "-$pg" 2>/dev/null || true; done
    for _ in $(seq 30); do
      local alive=0
      for pg in "${groups[@]}"; do kill -0 -- "-$pg" 2>/dev/null && alive=1; done
      [ "$alive" = 0 ] && break
      sleep 0.1
    done
  done
  for pg in "${groups[@]}"; do kill -KILL -- "-$pg" 2>/dev/null || true; done
  if [ "$code" != 0 ]; then
    echo "$pg_name: FAILED (exit $code); logs:"
    for f in "$work"/*.log "$work"/*/*.log; do
      [ -f "$f" ] && { echo "---- $f"; tail -n 40 "$f"; }
    done
  fi
  if [ "${LIMO_ROS_TEST_KEEP:-0}" = 1 ]; then echo "kept $work"; else rm -rf "$work"; fi
  exit "$code"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Starts "$@" in a new process group (setsid), output to the log $1; the group id is kept in
# last_pid.
spawn() {
  local log="$1"
  shift
  setsid "$@" >"$log" 2>&1 &
  groups+=("$!")
  last_pid=$!
}

# Waits until the command "$2..." succeeds, at most $1 seconds.
wait_for() {
  local timeout="$1"
  shift
  local deadline=$((SECONDS + timeout))
  until "$@" >/dev/null 2>&1; do
    if [ "$SECONDS" -ge "$deadline" ]; then
      echo "$pg_name: timed out after ${timeout} s waiting for: $*"
      return 1
    fi
    sleep 0.2
  done
}

# Stops one process group (SIGINT, then SIGKILL after 10 s) and waits for it.
stop() {
  kill -INT -- "-$1" 2>/dev/null || true
  for _ in $(seq 100); do kill -0 -- "-$1" 2>/dev/null || return 0; sleep 0.1; done
  kill -KILL -- "-$1" 2>/dev/null || true
  if [ "$pg_strict_stop" = 1 ]; then
    echo "$pg_name: process group $1 ignored SIGINT for 10 s"
    return 1
  fi
}
