#!/bin/sh
# fogbot-console headless against the real fogbot-server and fogbot-edge (the simulated robot): the
# pickup starts with the tag out of the camera's view. In the "turned" scene (the robot turned 135
# degrees away from the box) the controller scans for the tag, finds it and the pickup succeeds; in
# the "empty" scene (no box) the bounded scan ends the pickup with "no tag found after N s", which the
# console shows. Slow: about two minutes.
#   pickup_search_test.sh BIN_DIR WORK_DIR
set -u
BIN=$1; WORK=$2
rm -rf "$WORK"; mkdir -p "$WORK/keys"; cd "$WORK" || exit 1
SERVER_PID=; EDGE_PID=
cleanup() { for pid in $EDGE_PID $SERVER_PID; do kill "$pid" 2>/dev/null; done; }
trap cleanup EXIT
"$BIN/fogbot-keygen" --id 1001 --role robot --out keys/robot.key >/dev/null 2>&1 || exit 1
"$BIN/fogbot-keygen" --id 2001 --role operator --out keys/op.key >/dev/null 2>&1 || exit 1

# run NAME SCENE SCRIPT: one server, edge and console; the console's exit status.
run() {
  name=$1; scene=$2; script=$3
  PORT=$((40000 + $$ % 20000 + 3))
  "$BIN/fogbot-server" --listen 127.0.0.1:$PORT --keys keys --report "$name-server.json" 2>"$name-server.err" &
  SERVER_PID=$!
  sleep 0.5
  "$BIN/fogbot-edge" --server 127.0.0.1:$PORT --key keys/robot.key --scene "$scene" --report "$name-edge.json" \
    2>"$name-edge.err" &
  EDGE_PID=$!
  sleep 1
  if ! kill -0 "$EDGE_PID" 2>/dev/null; then
    echo "FAIL: fogbot-edge did not start (not the console's fault):"; cat "$name-edge.err"; exit 1
  fi
  printf '%s' "$script" > "$name.fbs"
  "$BIN/fogbot-console" --server 127.0.0.1:$PORT --key keys/op.key --robot 1001 --script "$name.fbs" --headless \
    --report "$name-console.json" >"$name-summary.json" 2>"$name-console.err"
  rc=$?
  kill "$EDGE_PID"; wait "$EDGE_PID" 2>/dev/null; EDGE_PID=
  kill "$SERVER_PID"; wait "$SERVER_PID" 2>/dev/null; SERVER_PID=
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
