#!/usr/bin/env bash
# The main job of README.md: installs what is missing, builds, and runs the whole system on this
# machine: fogbot-server, fogbot-edge with the simulated robot, and fogbot-console in this terminal.
# Keys are made on the first run in keys/; logs go to out/. Extra arguments go to the console.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >out-build.log 2>&1 || { tail -40 out-build.log; exit 1; }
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

missing=()
for p in fogbot-server fogbot-edge fogbot-console; do [[ -x "$bin/$p" ]] || missing+=("$p"); done
if ((${#missing[@]})); then
  echo "run: not built yet: ${missing[*]} (see the open issues); starting what exists." >&2
fi
server=127.0.0.1:47100
if [[ -x $bin/fogbot-server ]]; then
  "$bin/fogbot-server" --listen "$server" --keys keys --report out/server-report.json >out/server.log 2>&1 &
  pids+=($!)
fi
if [[ -x $bin/fogbot-edge ]]; then
  "$bin/fogbot-edge" --server "$server" --key keys/robot.key --scene static --report out/edge-report.json \
    >out/edge.log 2>&1 &
  pids+=($!)
fi
if [[ -x $bin/fogbot-console ]]; then
  "$bin/fogbot-console" --server "$server" --key keys/operator.key --robot 100 "$@"
else
  echo "run: no console yet; server and edge run until Ctrl-C. Logs: out/*.log" >&2
  wait
fi
