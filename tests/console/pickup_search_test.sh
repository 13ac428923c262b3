#!/bin/sh
# fogbot-console headless against the real fogbot-server and fogbot-edge (the simulated robot): the
# pickup starts with the tag out of the camera's view. In the "turned" scene (the robot turned 135
# degrees away from the box) the controller scans for the tag, finds it and the pickup succeeds; in
# the "empty" scene (no box) the bounded scan ends the pickup with "no tag found after N s", which the
# console shows. Slow: about two minutes.
#   pickup_search_test.sh BIN_DIR WORK_DIR
set -u
BIN=$1; WORK=$2
. "$(dirname "$0")/real_programs.sh"
make_work

# run NAME SCENE SCRIPT: one server, edge and console; the console's exit status.
run() {
  name=$1; scene=$2; script=$3
  start_robot "$name-" "$scene" 3
  printf '%s' "$script" > "$name.fbs"
  "$BIN/fogbot-console" --server 127.0.0.1:$PORT --key keys/op.key --robot 1001 --script "$name.fbs" --headless \
    --report "$name-console.json" >"$name-summary.json" 2>"$name-console.err"
  rc=$?
  stop_robot
  cat "$name-console.err"
  return $rc
}

run turned turned 'wait until state stopped within 10s
pickup start
expect pickup succeeded within 120s
expect not fell
' || { echo "FAIL: turned away from the box, the pickup did not succeed"; exit 1; }

run empty empty 'wait until state stopped within 10s
pickup start
expect pickup failed within 60s
expect not fell
' || { echo "FAIL: with no box, the pickup did not fail"; exit 1; }
grep -q "no tag found after [0-9]* s" empty-console.err || { echo "FAIL: the console did not show the reason"; exit 1; }
echo "ok"
