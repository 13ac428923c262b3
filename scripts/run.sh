#!/usr/bin/env bash
# The main job of README.md: installs what is missing, builds, and runs the whole system on this
# machine: fogbot-server, fogbot-edge with the simulated robot, and fogbot-console in this terminal.
# Keys are made on the first run in keys/; logs go to out/. Extra arguments go to the console.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "run: installing what is missing and building the programs (the first time takes several minutes)" >&2
bash scripts/build.sh fogbot-keygen fogbot-server fogbot-edge fogbot-console fogbot-sim >out-build.log 2>&1 || {
  tail -40 out-build.log
  exit 1
}
bin=build/bin
mkdir -p keys out
[[ -f keys/robot.key ]] || "$bin/fogbot-keygen" --id 100 --role robot --out keys/robot.key
[[ -f keys/operator.key ]] || "$bin/fogbot-keygen" --id 200 --role operator --out keys/operator.key

pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT

server=127.0.0.1:47100
# The relay thread at SCHED_FIFO where permitted (README, "Relay"); refused, it says so and runs at normal.
"$bin/fogbot-server" --listen "$server" --keys keys --net-priority realtime --report out/server-report.json \
  >out/server.log 2>&1 &
pids+=($!)
"$bin/fogbot-edge" --server "$server" --key keys/robot.key --scene static --report out/edge-report.json \
  >out/edge.log 2>&1 &
pids+=($!)
echo "run: server and edge started (logs in out/); the console takes this terminal: h for help, q to quit" >&2
sleep 1
"$bin/fogbot-console" --server "$server" --key keys/operator.key --robot 100 "$@"
