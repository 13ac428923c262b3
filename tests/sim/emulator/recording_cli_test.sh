#!/usr/bin/env bash
# fogbot-record-frames records a stream the benches take; the benches refuse a damaged or missing
# recording with the reason and exit 2 before anything starts; bad flags exit 2.
set -u
bin=$1
status=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
expect() {  # expect STATUS TEXT PROGRAM ARGS...
  local want=$1 text=$2
  shift 2
  local out rc
  out=$("$bin/$@" 2>&1); rc=$?
  if [[ $rc -ne $want ]] || ! grep -q -- "$text" <<<"$out"; then
    echo "FAIL $*: exit $rc (want $want), said: $out"; status=1
  else
    echo "ok   $*"
  fi
}
expect 0 '"frames":3' fogbot-record-frames --out "$tmp/three.fbrec" --frames 3 --quality 60
expect 2 '--out is required' fogbot-record-frames --frames 3
expect 2 '--frames' fogbot-record-frames --out "$tmp/x.fbrec" --frames 1
expect 1 'cannot write' fogbot-record-frames --out /nonexistent/dir/x.fbrec --frames 2
# A truncated copy and a file that is not a recording.
head -c 5000 "$tmp/three.fbrec" > "$tmp/cut.fbrec"
echo "not a recording" > "$tmp/text.fbrec"
expect 2 'checksum mismatch' fogbot-bench-fleet-scale 1 5 1 2 local streaming=1 "recording=$tmp/cut.fbrec"
expect 2 'no FBCAMREC magic' fogbot-bench-fleet-scale 1 5 1 2 local streaming=1 "recording=$tmp/text.fbrec"
expect 2 'cannot open' fogbot-bench-fleet-scale 1 5 1 2 local streaming=1 "recording=$tmp/missing.fbrec"
expect 2 'streaming=N and detectors=K want numbers' fogbot-bench-fleet-scale 1 5 streaming=x
expect 2 'detectors= needs a cluster' fogbot-bench-fleet-scale 1 5 streaming=1 detectors=2
expect 2 'checksum mismatch' fogbot-bench-detect-offload 2 2 15 idle "$bin" "$tmp/cut.fbrec"
exit $status
