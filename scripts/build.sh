#!/usr/bin/env bash
# Installs what is missing, then configures and builds fogbot (Release, warnings as errors) in build/.
#   scripts/build.sh               everything: programs, tests, benchmarks
#   scripts/build.sh TARGET...     only those targets (the quick start builds just the programs)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFOGBOT_WERROR=ON >build-configure.log 2>&1 || {
  cat build-configure.log
  exit 1
}
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j"$(nproc)" "${targets[@]}"
