#!/usr/bin/env bash
# fogbot-sim, fogbot-netem and fogbot-serial-emulator: a bad value or an output path that cannot be
# written exits 2 naming the flag, before anything runs; a report that cannot be written at the end
# exits 1 with the reason.
set -u
bin=$1
status=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
touch "$tmp/file"
expect() {  # expect STATUS TEXT PROGRAM ARGS...
  local want=$1 text=$2
  shift 2
  local err rc
  err=$("$bin/$@" 2>&1 >/dev/null); rc=$?
  if [[ $rc -ne $want ]] || ! grep -q -- "$text" <<<"$err"; then
    echo "FAIL $*: exit $rc (want $want), said: $err"; status=1
  else
    echo "ok   $*"
  fi
}
expect 2 '--report: folder /nonexistent/dir does not exist' fogbot-sim --report /nonexistent/dir/x.json
expect 2 '--report: .* is a folder' fogbot-sim --report "$tmp"
expect 2 '--dump-frames: .* is not a folder' fogbot-sim --dump-frames "$tmp/file/frames"
expect 2 '--seed: must not be negative' fogbot-sim --seed -3
expect 2 '--scene' fogbot-sim --scene dance
expect 2 "--balance-law: balance law must be cascade or state_feedback, not 'lqr'" fogbot-sim --balance-law lqr
expect 2 "--balance-law: balance law must be cascade or state_feedback, not ''" fogbot-sim --balance-law ''
expect 2 'duration_s' fogbot-sim --duration-s -1
expect 2 '--serve requires --key' fogbot-sim --serve 127.0.0.1:1
expect 2 '--key: File does not exist' fogbot-sim --serve 127.0.0.1:1 --key "$tmp/missing.key"
expect 1 'cannot write the report to /dev/full' fogbot-sim --duration-s 0.05 --report /dev/full
expect 2 '--report: folder /nonexistent/dir does not exist' fogbot-netem --report /nonexistent/dir/x.json
expect 2 '--seed: must not be negative' fogbot-netem --seed -1
expect 2 '--profile' fogbot-netem --profile lte-worse
if [[ -x "$bin/fogbot-serial-emulator" ]]; then
  expect 2 '--faults' fogbot-serial-emulator --faults 1.5
  expect 2 '--lifetime-ms' fogbot-serial-emulator --lifetime-ms 5
  expect 2 '--scene' fogbot-serial-emulator --scene dance
  expect 2 '--seed: must not be negative' fogbot-serial-emulator --seed -1
  expect 2 '--link: folder /nonexistent/dir does not exist' fogbot-serial-emulator --link /nonexistent/dir/tty
  expect 2 '--report: folder /nonexistent/dir does not exist' fogbot-serial-emulator --report /nonexistent/dir/x.json
  expect 1 'cannot write the report to /dev/full' fogbot-serial-emulator --duration-s 0.05 --report /dev/full
  "$bin/fogbot-serial-emulator" --duration-s 0.2 --link "$tmp/tty" --report "$tmp/e.json" >/dev/null 2>&1 &&
    grep -q '"lifetime_expiries": 0' "$tmp/e.json" && [[ ! -e "$tmp/tty" ]] ||
    { echo "FAIL fogbot-serial-emulator did not write $tmp/e.json or left its link behind"; status=1; }
fi
# Either law runs (the report says whether the robot fell: it must not, standing for 0.5 s).
for law in cascade state_feedback; do
  "$bin/fogbot-sim" --duration-s 0.5 --balance-law $law --report "$tmp/$law.json" >/dev/null 2>&1 &&
    grep -q "\"balance_law\": \"$law\"" "$tmp/$law.json" && grep -q '"fallen": false' "$tmp/$law.json" || { echo "FAIL fogbot-sim --balance-law $law"; status=1; }
done
# A good run writes its report.
"$bin/fogbot-sim" --duration-s 0.05 --report "$tmp/r.json" >/dev/null 2>&1 && grep -q '"simulated_s"' "$tmp/r.json" ||
  { echo "FAIL fogbot-sim did not write $tmp/r.json"; status=1; }
exit $status
