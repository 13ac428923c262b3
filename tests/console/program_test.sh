#!/bin/sh
# fogbot-console against the fake server: flags, script rejection, headless playback with passing
# and failing expectations, the command log played back, joystick replay, and the MCAP recording
# read by @mcap/core (when NODE_PATH holds it).
#   program_test.sh BIN_DIR TEST_BIN_DIR SOURCE_DIR WORK_DIR
set -u
BIN=$1; TBIN=$2; SRC=$3; WORK=$4
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }

"$BIN/fogbot-keygen" --id 2001 --role operator --out op.key >/dev/null 2>&1 || { echo "keygen failed"; exit 1; }

start_fake() {  # start_fake NAME [extra flags]
  name=$1; shift
  rm -f "$name.port"
  "$TBIN/fogbot_console_fake_server" --key op.key --port-file "$name.port" --report "$name.fake.json" "$@" \
    2>"$name.fake.err" &
  FAKE_PID=$!
  i=0; while [ ! -s "$name.port" ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
  PORT=$(cat "$name.port" 2>/dev/null)
}
stop_fake() { kill "$FAKE_PID" 2>/dev/null; wait "$FAKE_PID" 2>/dev/null; }
json() {  # json FILE EXPRESSION: evaluates a JavaScript expression on the parsed file as `r`
  node -e "const r = JSON.parse(require('fs').readFileSync('$1', 'utf8')); console.log($2)"
}

# 1. A bad flag exits 2 with a message; --help documents the flags and exits 0.
"$BIN/fogbot-console" --no-such-flag >out.txt 2>err.txt; rc=$?
[ $rc -eq 2 ] && grep -q "no-such-flag" err.txt && pass "bad flag: exit 2" || fail "bad flag: rc $rc"
"$BIN/fogbot-console" --help >help.txt 2>&1; rc=$?
[ $rc -eq 0 ] && grep -q -- "--script" help.txt && grep -q -- "--joystick" help.txt && pass "help" || fail "help rc $rc"

# 2. A bad script is rejected before anything is sent: file:line:column: reason, exit 2.
printf 'stop\ndrive 0.3 fast for 2s\nwait until pickup done\n' > bad.fbs
start_fake bad
"$BIN/fogbot-console" --server 127.0.0.1:$PORT --key op.key --robot 1001 --script bad.fbs --headless \
  >out.txt 2>err.txt; rc=$?
stop_fake
if [ $rc -eq 2 ] && grep -q "bad.fbs:2:11: 'fast' is not a number" err.txt &&
   grep -q "bad.fbs:3:23: expected 'within'" err.txt && [ "$(json bad.fake.json 'Object.keys(r.received).length')" = 0 ]; then
  pass "bad script rejected, nothing sent"
else
  fail "bad script: rc $rc"; cat err.txt
fi

# 3. A passing script: exit 0, every expectation held, 3 stop copies reached the robot.
cat > pick.fbs <<'SCRIPT'
wait until state stopped within 5s
drive 0.3 0 for 500ms
expect speed above 0.2 within 1s
stop
wait until stopped within 2s
pickup start
expect pickup succeeded within 5s
arm clap
estop
expect estopped within 1s
release
expect not estopped within 1s
expect not fell for 200ms
SCRIPT
start_fake pick --pickup-s 1
"$BIN/fogbot-console" --server 127.0.0.1:$PORT --key op.key --robot 1001 --script pick.fbs --headless \
  --record pick.mcap --report pick.json --command-log pick.log.fbs >pick.summary.json 2>pick.err; rc=$?
stop_fake
if [ $rc -eq 0 ] && [ "$(json pick.json 'r.expectations.passed + "/" + r.expectations.failed')" = "5/0" ] &&
   [ "$(json pick.fake.json 'r.stop_copies_max')" = 3 ] && [ "$(json pick.summary.json 'r.link.session_up')" = true ] &&
   [ "$(json pick.fake.json 'r.received.estop >= 1 && r.received.estop_release == 3')" = true ]; then
  pass "passing script: exit 0, 5 expectations held"
else
  fail "passing script: rc $rc"; cat pick.err; cat pick.fake.json
fi

# 4. The command log of that session plays back as a script.
start_fake replay --pickup-s 0.5
"$BIN/fogbot-console" --server 127.0.0.1:$PORT --key op.key --robot 1001 --script pick.log.fbs --headless \
  --report replay.json >/dev/null 2>replay.err; rc=$?
stop_fake
if [ $rc -eq 0 ] && grep -q "^drive 0.30 0.00 for" pick.log.fbs && grep -q "^pickup start" pick.log.fbs &&
   [ "$(json replay.fake.json 'r.received.drive >= 20 && r.received.mode >= 3 && r.received.arm == 3')" = true ]; then
  pass "command log replayed"
else
  fail "command log replay: rc $rc"; cat pick.log.fbs; cat replay.err
fi

# 5. A failing expectation: exit 1 and the report says which.
printf 'expect fell within 300ms\nexpect stopped\n' > fails.fbs
start_fake fails
"$BIN/fogbot-console" --server 127.0.0.1:$PORT --key op.key --robot 1001 --script fails.fbs --headless \
  --report fails.json >/dev/null 2>fails.err; rc=$?
stop_fake
if [ $rc -eq 1 ] && [ "$(json fails.json 'r.expectations.failed + "," + r.expectations.results[0].reason')" = "1,timed out" ]; then
  pass "failing expectation: exit 1"
else
  fail "failing expectation: rc $rc"; cat fails.err
fi

# 6. No server at all: the script cannot start, exit 1 after the start timeout.
"$BIN/fogbot-console" --server 127.0.0.1:9 --key op.key --robot 1001 --script fails.fbs --headless \
  --start-timeout-s 0.5 --report nostart.json >/dev/null 2>nostart.err; rc=$?
if [ $rc -eq 1 ] && [ "$(json nostart.json 'r.script.state')" = not_started ]; then
  pass "no server: exit 1"
else
  fail "no server: rc $rc"; cat nostart.err
fi

# 7. Joystick replay: deadman held 1 s with the stick fully forward, then released.
node -e '
const b = Buffer.alloc(8 * 5);
const ev = (i, t, v, type, n) => { b.writeUInt32LE(t, 8*i); b.writeInt16LE(v, 8*i+4); b.writeUInt8(type, 8*i+6); b.writeUInt8(n, 8*i+7); };
ev(0, 5000, 0, 0x81, 4);       // init: deadman up
ev(1, 5100, 1, 0x01, 4);       // deadman down
ev(2, 5110, -32767, 0x02, 1);  // stick fully forward (up is negative)
ev(3, 6100, 0, 0x01, 4);       // deadman up
ev(4, 6200, 0, 0x02, 1);       // stick centred
require("fs").writeFileSync("pad.js", b);'
start_fake pad
"$BIN/fogbot-console" --server 127.0.0.1:$PORT --key op.key --robot 1001 --joystick pad.js --headless \
  --duration-s 1.8 --report pad.json >/dev/null 2>pad.err; rc=$?
stop_fake
# About 1 s of drive at 50 Hz = ~50 drives at full speed 0.45 m/s, then 3 stop copies.
if [ $rc -eq 0 ] && [ "$(json pad.fake.json 'r.received.drive >= 35 && r.received.drive <= 60 && r.drive_max_linear_mps > 0.44 && r.stop_copies_max == 3')" = true ]; then
  pass "joystick replay drove and stopped"
else
  fail "joystick replay: rc $rc"; cat pad.fake.json; cat pad.err
fi

# 8. The recording read by Foxglove's @mcap/core.
if [ -n "${NODE_PATH:-}" ] && [ -d "$NODE_PATH/@mcap/core" ]; then
  if node "$SRC/core/mcap_check.cjs" pick.mcap --min-messages 50 --require-topic /console/command \
       --require-topic /robot/telemetry --require-topic /robot/camera --require-topic /server/detections \
       --require-topic /server/pickup --require-topic /robot/log --require-topic /robot/camera/annotations \
       --require-topic /robot/pose --require-topic /console/link >mcap.txt 2>&1; then
    pass "recording: $(cat mcap.txt)"
  else
    fail "recording"; cat mcap.txt
  fi
else
  fail "recording: @mcap/core is not installed (NODE_PATH)"
fi

echo "$failures failure(s)"
[ $failures -eq 0 ]
