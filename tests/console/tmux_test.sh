#!/bin/sh
# The real ncurses interface driven through tmux (send-keys, capture-pane): it starts at 80x24, shows
# the link and the robot's telemetry, drives on a held key, stops on space, latches the e-stop on e,
# shows the help overlay, quits on q with exit status 0, and leaves the terminal sane (echo and
# canonical mode back on). MODE fake: against the fake server + robot (checks the 3 stop copies it
# received); MODE real: against the real fogbot-server and fogbot-edge (simulated robot), checking
# the edge's report (an explicit stop measured, no fall).
#   tmux_test.sh BIN_DIR TEST_BIN_DIR WORK_DIR [fake|real]
set -u
BIN=$1; TBIN=$2; WORK=$3; MODE=${4:-fake}
command -v tmux >/dev/null || { echo "tmux not installed"; exit 1; }
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK" || exit 1
SOCKET="fogbot-console-test-$$"
T="tmux -L $SOCKET"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }
FAKE_PID=; SERVER_PID=; EDGE_PID=
cleanup() {
  $T kill-server 2>/dev/null
  for pid in $FAKE_PID $EDGE_PID $SERVER_PID; do kill "$pid" 2>/dev/null; done
}
trap cleanup EXIT

"$BIN/fogbot-keygen" --id 2001 --role operator --out op.key >/dev/null 2>&1 || exit 1
if [ "$MODE" = real ]; then
  mkdir keys
  "$BIN/fogbot-keygen" --id 1001 --role robot --out keys/robot.key >/dev/null 2>&1 || exit 1
  cp op.key keys/op.key && chmod 600 keys/op.key
  PORT=$((40000 + $$ % 20000))
  "$BIN/fogbot-server" --listen 127.0.0.1:$PORT --keys keys --report server.json 2>server.err &
  SERVER_PID=$!
  sleep 0.5
  "$BIN/fogbot-edge" --server 127.0.0.1:$PORT --key keys/robot.key --scene static --report edge.json \
    2>edge.err &
  EDGE_PID=$!
  sleep 1
  if ! kill -0 "$EDGE_PID" 2>/dev/null; then
    echo "FAIL: fogbot-edge did not start (not the console's fault):"; cat edge.err; exit 1
  fi
else
  "$TBIN/fogbot_console_fake_server" --key op.key --port-file fake.port --report fake.json 2>fake.err &
  FAKE_PID=$!
  i=0; while [ ! -s fake.port ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
  PORT=$(cat fake.port)
fi

# The pane runs the console, then reports its exit status and the terminal modes it left behind.
cat > pane.sh <<PANE
#!/bin/sh
"$BIN/fogbot-console" --server 127.0.0.1:$PORT --key op.key --robot 1001 --report console.json 2>console.err
echo "EXITED rc=\$?"
stty -a | tr ' ;' '\n\n' | grep -E '^-?(echo|icanon)\$' | tr '\n' ' '
echo
sleep 30
PANE
chmod +x pane.sh
$T new-session -d -s console -x 80 -y 24 "env LANG=C.UTF-8 LC_ALL=C.UTF-8 TERM=xterm-256color ./pane.sh"

screen() { $T capture-pane -p -t console; }
wait_for() {  # wait_for PATTERN SECONDS
  n=0; limit=$(($2 * 10))
  while [ $n -lt $limit ]; do
    if screen | grep -q -- "$1"; then return 0; fi
    sleep 0.1; n=$((n + 1))
  done
  return 1
}

wait_for "session up" 8 && pass "starts and registers" || fail "no session on screen"
wait_for "liveness stopped" 8 && pass "telemetry shown (liveness stopped)" || fail "no telemetry"
screen | grep -q "health good" && pass "link panel: health good" || fail "link panel"
screen | grep -q "RTT median" && pass "RTT shown" || fail "RTT"
screen | grep -q "camera" && pass "camera panel" || fail "camera panel"
wait_for "▀" 5 && pass "half-block camera view drawn" || fail "no half blocks in the camera view"
# With a frame shown, the title has the view's age (since taken, or "?" before a clock sync) and loss.
screen | grep -q -E "camera ([0-9]+ ms|[0-9.]+ s|\? ms), [0-9]+ % lost" &&
  pass "camera title: age and loss" || fail "camera title without the view's age and loss"
[ "$(screen | wc -l)" -eq 24 ] && pass "80x24 screen" || fail "screen is not 24 lines"

# A held key (autorepeat simulated by repeated presses) drives; the robot reports it.
# Autorepeat is simulated by pressing w every 30 ms for 2 s in the background, while the screen is
# watched; a key counts as held for 120 ms after each repeat.
( n=0; while [ $n -lt 66 ]; do $T send-keys -t console w; sleep 0.03; n=$((n + 1)); done ) &
KEYS_PID=$!
wait_for "DRIVE" 3 && pass "robot panel shows the drive being sent" || fail "no DRIVE"
wait_for "liveness active" 3 && pass "w drives: liveness active" || fail "w did not drive"
wait "$KEYS_PID"

# Space: an explicit stop.
$T send-keys -t console ' '
wait_for "stop sent" 2 && pass "space: stop sent" || fail "space: no stop event"
if [ "$MODE" = real ]; then
  # The edge ramps down to rest (ramping_down, then stopped).
  wait_for "liveness stopped" 5 && pass "robot stopped" || fail "robot did not stop"
else
  wait_for "liveness stopped" 2 && pass "robot stopped" || fail "robot did not stop"
fi

# e latches the e-stop; the robot confirms.
$T send-keys -t console e
wait_for "E-STOP LATCHED" 2 && pass "e: e-stop latched on the robot" || fail "e-stop not shown"
screen | grep -q "(sending)" && pass "e-stop latch kept sending" || fail "latch not shown"

# Help overlay on h, gone on h.
$T send-keys -t console h
wait_for "keys (h to close)" 2 && pass "help overlay" || fail "no help overlay"
$T send-keys -t console h
sleep 0.3
screen | grep -q "keys (h to close)" && fail "help overlay did not close" || pass "help closed"

# q quits cleanly and the terminal is sane again.
$T send-keys -t console q
wait_for "EXITED rc=0" 3 && pass "q: exit status 0" || { fail "no clean exit"; screen; }
sleep 0.3
line=$(screen | grep -E "echo|icanon" | head -1)
echo "$line" | grep -q -- "-echo" && fail "echo left off: $line" || true
echo "$line" | grep -q -- "-icanon" && fail "icanon left off: $line" || true
echo "$line" | grep -q "echo" && echo "$line" | grep -q "icanon" && pass "terminal sane: $line" ||
  fail "terminal modes unknown: $line"

if [ "$MODE" = real ]; then
  kill "$EDGE_PID"; wait "$EDGE_PID" 2>/dev/null; EDGE_PID=
  kill "$SERVER_PID"; wait "$SERVER_PID" 2>/dev/null; SERVER_PID=
  node -e "
const r = JSON.parse(require('fs').readFileSync('edge.json', 'utf8'));
const causes = Object.keys(r.stops);
const ok = r.fell === false && causes.length > 0;
console.log((ok ? 'ok: ' : 'FAIL: ') + 'edge: fell ' + r.fell + ', stops measured: ' + JSON.stringify(
  Object.fromEntries(causes.map(c => [c, r.stops[c].samples_ms]))));
process.exit(ok ? 0 : 1);" || failures=$((failures + 1))
else
kill "$FAKE_PID"; wait "$FAKE_PID" 2>/dev/null; FAKE_PID=
node -e "
const r = JSON.parse(require('fs').readFileSync('fake.json', 'utf8'));
const ok = r.stop_copies_max === 3 && r.received.estop >= 1 && r.received.drive >= 5;
console.log((ok ? 'ok: ' : 'FAIL: ') + 'the robot got ' + r.received.drive + ' drives, ' + r.received.stop +
            ' stops (copies ' + r.stop_copies_max + '), ' + r.received.estop + ' e-stops');
process.exit(ok ? 0 : 1);" || failures=$((failures + 1))
fi
[ -s console.json ] && pass "report written at exit" || fail "no report"

echo "$failures failure(s)"
[ $failures -eq 0 ]
