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
. "$(dirname "$0")/real_programs.sh"
make_work
start_robot "" static 2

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
stop_robot
cat console.err
node -e "
const c = JSON.parse(require('fs').readFileSync('console.json', 'utf8'));
const s = JSON.parse(require('fs').readFileSync('server.json', 'utf8'));
console.log('console: expectations ' + c.expectations.passed + ' passed, ' + c.expectations.failed + ' failed');
console.log('server: ' + JSON.stringify(s.pickups || s.counters || {}));
process.exit(c.expectations.failed === 0 && c.expectations.passed === 8 ? 0 : 1);" || { echo "FAIL: reports"; exit 1; }
[ $rc -eq 0 ] || { echo "FAIL: console exit status $rc"; exit 1; }
echo "ok"
