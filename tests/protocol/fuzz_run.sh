#!/usr/bin/env bash
# Builds the libFuzzer targets with clang in their own tree and runs each for a bounded time on its
# checked-in seed corpus (copied, so the run never writes into the source tree): the datagram decoder
# (protocol/fuzz) and the serial link's frame decoder (firmware/fuzz). Fails on any crash, sanitizer
# report, leak or timeout a fuzzer finds.
set -euo pipefail
src=$1
work=$2
seconds=${3:-60}
mkdir -p "$work"
cmake -S "$src" -B "$work/build-fuzz" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFOGBOT_FUZZ=ON -DFOGBOT_TESTS=OFF \
  "-DFOGBOT_AREAS=protocol;firmware" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ >"$work/fuzz-configure.log"
cmake --build "$work/build-fuzz" --target fogbot-fuzz-decode fogbot-fuzz-link-decode -j2 >"$work/fuzz-build.log"

# run TARGET CORPUS_DIR: one target for $seconds.
run() {
  local target=$1 corpus=$2
  rm -rf "$work/$target-corpus" && mkdir -p "$work/$target-corpus" "$work/$target-artifacts"
  cp "$corpus"/* "$work/$target-corpus/"
  "$work/build-fuzz/bin/$target" -max_total_time="$seconds" -rss_limit_mb=1024 -timeout=5 \
    -artifact_prefix="$work/$target-artifacts/" "$work/$target-corpus" 2>"$work/$target.log" || {
    tail -40 "$work/$target.log"
    exit 1
  }
  grep -E '^#[0-9]+.*(DONE|pulse)' "$work/$target.log" | tail -1
  echo "$target: $(grep -c . "$work/$target.log") log lines, no crash in ${seconds}s"
}
run fogbot-fuzz-decode "$src/protocol/fuzz/corpus"
run fogbot-fuzz-link-decode "$src/firmware/fuzz/corpus"
