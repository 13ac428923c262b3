#!/usr/bin/env bash
# Builds a libFuzzer target with clang in its own tree and runs it for a bounded time on its checked-in
# seed corpus (copied, so the run never writes into the source tree). Fails on any crash, sanitizer
# report, leak or timeout the fuzzer finds.
#   fuzz_run.sh SOURCE WORK [SECONDS [TARGET AREAS CORPUS]]
# AREAS is a comma-separated list of the areas the target needs (FOGBOT_AREAS). The defaults are the
# protocol decoder's: fogbot-fuzz-decode, area protocol, protocol/fuzz/corpus.
# tests/protocol registers two runs (the datagram and the serial link decoders), tests/server one (the
# pickup checkpoint); each needs a WORK folder of its own.
set -euo pipefail
src=$1
work=$2
seconds=${3:-60}
target=${4:-fogbot-fuzz-decode}
areas=${5:-protocol}
areas=${areas//,/;}
corpus=${6:-protocol/fuzz/corpus}
mkdir -p "$work"
cmake -S "$src" -B "$work/build-fuzz" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFOGBOT_FUZZ=ON -DFOGBOT_TESTS=OFF \
  "-DFOGBOT_AREAS=$areas" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ >"$work/fuzz-configure.log"
cmake --build "$work/build-fuzz" --target "$target" -j2 >"$work/fuzz-build.log"
rm -rf "$work/fuzz-corpus" && mkdir -p "$work/fuzz-corpus" "$work/fuzz-artifacts"
cp "$src/$corpus"/* "$work/fuzz-corpus/"
"$work/build-fuzz/bin/$target" -max_total_time="$seconds" -rss_limit_mb=1024 -timeout=5 \
  -artifact_prefix="$work/fuzz-artifacts/" "$work/fuzz-corpus" 2>"$work/fuzz.log" || {
  tail -40 "$work/fuzz.log"
  exit 1
}
grep -E '^#[0-9]+.*(DONE|pulse)' "$work/fuzz.log" | tail -1
echo "fuzz: $(grep -c . "$work/fuzz.log") log lines, no crash in ${seconds}s"
