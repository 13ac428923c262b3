#!/bin/sh
# fogbot-console headless against the real fogbot-server and fogbot-edge (the simulated robot, static
# scene): a script drives, stops, latches and releases the e-stop, and expects the robot to follow
# and stay up; the console exits 0 and the edge measured the explicit stop. With PICKUP=1 it also
# runs an automatic pickup and expects it to succeed within 90 s (slow: about a minute).
#   real_script_test.sh BIN_DIR WORK_DIR
set -u
BIN=$1; WORK=$2
. "$(dirname "$0")/real_programs.sh"
make_work
start_robot "" static 1

cat > run.fbs <<'SCRIPT'
wait until state stopped within 10s
expect not fell
drive 0.3 0 for 2s
expect speed above 0.1 within 1s
stop
wait until stopped within 5s
expect not fell for 1s
estop
expect estopped within 1s
drive 0.3 0 for 500ms
expect state estopped
release
expect not estopped within 2s
SCRIPT
if [ "${PICKUP:-0}" = 1 ]; then
  printf 'pickup start\nexpect pickup succeeded within 90s\nexpect not fell\n' >> run.fbs
fi
"$BIN/fogbot-console" --server 127.0.0.1:$PORT --key keys/op.key --robot 1001 --script run.fbs --headless \
  --record run.mcap --report console.json >summary.json 2>console.err
rc=$?
stop_robot
cat console.err
node -e "
const c = JSON.parse(require('fs').readFileSync('console.json', 'utf8'));
const e = JSON.parse(require('fs').readFileSync('edge.json', 'utf8'));
console.log('console: expectations ' + c.expectations.passed + ' passed, ' + c.expectations.failed +
            ' failed; rtt median ' + c.link.rtt_median_ms + ' ms p99 ' + c.link.rtt_p99_ms + ' ms, loss ' + c.link.loss);
console.log('edge: fell ' + e.fell + ', peak lean ' + e.peak_lean_rad + ' rad, stops ' +
            JSON.stringify(Object.fromEntries(Object.entries(e.stops).map(([k, v]) => [k, v.to_ramp_ms]))));
const ok = c.expectations.failed === 0 && e.fell === false && Object.keys(e.stops).length > 0;
process.exit(ok ? 0 : 1);" || { echo "FAIL: reports"; exit 1; }
[ $rc -eq 0 ] || { echo "FAIL: console exit status $rc"; exit 1; }
echo "ok"
