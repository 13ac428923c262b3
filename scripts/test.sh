#!/usr/bin/env bash
# The test command of README.md (and of .ci/run): installs what is missing, builds, runs every test.
#   scripts/test.sh                 all tests (unit, fuzz, system, soak), ctest's closing count line last
#   scripts/test.sh -L unit         any further arguments go to ctest
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2 --timeout 1200 "$@"
