#!/bin/sh
# fogbot-console headless against the real fogbot-server and fogbot-edge (the simulated robot, static
# scene): a script starts a pickup and cancels it, starts another and e-stops it, then starts a third
# right after the release and waits for it to succeed. Each start's conditions must refer to the new
# pickup (pending until the server's first status of it), not to the outcome of the one before: the
# third start follows a failure ("pickup ended: e-stop") that a script without pickup ids took for
# its own at once. Slow: about a minute, most of it the third pickup.
#   pickup_restart_test.sh BIN_DIR WORK_DIR
set -u
BIN=$1; WORK=$2
rm -rf "$WORK"; mkdir -p "$WORK/keys"; cd "$WORK" || exit 1
SERVER_PID=; EDGE_PID=
cleanup() { for pid in $EDGE_PID $SERVER_PID; do kill "$pid" 2>/dev/null; done; }
trap cleanup EXIT
"$BIN/fogbot-keygen" --id 1001 --role robot --out keys/robot.key >/dev/null 2>&1 || exit 1
"$BIN/fogbot-keygen" --id 2001 --role operator --out keys/op.key >/dev/null 2>&1 || exit 1
PORT=$((40000 + $$ % 20000 + 2))
"$BIN/fogbot-server" --listen 127.0.0.1:$PORT --keys keys --report server.json 2>server.err &
SERVER_PID=$!
sleep 0.5
"$BIN/fogbot-edge" --server 127.0.0.1:$PORT --key keys/robot.key --scene static --report edge.json 2>edge.err &
EDGE_PID=$!
sleep 1
if ! kill -0 "$EDGE_PID" 2>/dev/null; then
  echo "FAIL: fogbot-edge did not start (not the console's fault):"; cat edge.err; exit 1
fi

cat > run.fbs <<'SCRIPT'
wait until state stopped within 10s
pickup start
expect pickup running within 3s
pickup cancel
expect pickup done within 3s
expect not pickup succeeded
pickup start
expect pickup running within 3s
estop
expect pickup failed within 3s
release
expect not estopped within 2s
pickup start
expect pickup succeeded within 90s
expect not fell
SCRIPT
"$BIN/fogbot-console" --server 127.0.0.1:$PORT --key keys/op.key --robot 1001 --script run.fbs --headless \
  --report console.json >summary.json 2>console.err
rc=$?
kill "$EDGE_PID"; wait "$EDGE_PID" 2>/dev/null; EDGE_PID=
kill "$SERVER_PID"; wait "$SERVER_PID" 2>/dev/null; SERVER_PID=
cat console.err
node -e "
const c = JSON.parse(require('fs').readFileSync('console.json', 'utf8'));
const s = JSON.parse(require('fs').readFileSync('server.json', 'utf8'));
console.log('console: expectations ' + c.expectations.passed + ' passed, ' + c.expectations.failed + ' failed');
console.log('server: ' + JSON.stringify(s.pickups || s.counters || {}));
process.exit(c.expectations.failed === 0 && c.expectations.passed === 8 ? 0 : 1);" || { echo "FAIL: reports"; exit 1; }
[ $rc -eq 0 ] || { echo "FAIL: console exit status $rc"; exit 1; }
echo "ok"
