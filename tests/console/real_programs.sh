# Sourced by the console's tests against the real programs (real_script_test.sh,
# pickup_restart_test.sh, pickup_search_test.sh): the work folder with a robot key (id 1001) and an
# operator key (id 2001), and one fogbot-server with one fogbot-edge (the simulated robot) on a port
# of the test's own. Needs BIN and WORK set; leaves the shell in WORK.
#   make_work                      empties WORK, makes the keys; stops the programs at exit
#   start_robot PREFIX SCENE SLOT  the server and the edge, reports PREFIXserver.json, PREFIXedge.json
#                                  (and .err); PORT is set (SLOT tells the tests' ports apart)
#   stop_robot                     SIGTERM to both, waited for (their reports are written)
SERVER_PID=; EDGE_PID=

make_work() {
  rm -rf "$WORK"; mkdir -p "$WORK/keys"; cd "$WORK" || exit 1
  trap 'for pid in $EDGE_PID $SERVER_PID; do kill "$pid" 2>/dev/null; done' EXIT
  "$BIN/fogbot-keygen" --id 1001 --role robot --out keys/robot.key >/dev/null 2>&1 || exit 1
  "$BIN/fogbot-keygen" --id 2001 --role operator --out keys/op.key >/dev/null 2>&1 || exit 1
}

start_robot() {
  prefix=$1; scene=$2; slot=$3
  PORT=$((40000 + $$ % 20000 + slot))
  "$BIN/fogbot-server" --listen 127.0.0.1:$PORT --keys keys --report "${prefix}server.json" 2>"${prefix}server.err" &
  SERVER_PID=$!
  sleep 0.5
  "$BIN/fogbot-edge" --server 127.0.0.1:$PORT --key keys/robot.key --scene "$scene" --report "${prefix}edge.json" \
    2>"${prefix}edge.err" &
  EDGE_PID=$!
  sleep 1
  if ! kill -0 "$EDGE_PID" 2>/dev/null; then
    echo "FAIL: fogbot-edge did not start (not the console's fault):"; cat "${prefix}edge.err"; exit 1
  fi
}

stop_robot() {
  kill "$EDGE_PID"; wait "$EDGE_PID" 2>/dev/null; EDGE_PID=
  kill "$SERVER_PID"; wait "$SERVER_PID" 2>/dev/null; SERVER_PID=
}
