#!/usr/bin/env bash
# Installs what is missing, then configures and builds fogbot (Release, warnings as errors) in build/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFOGBOT_WERROR=ON >build-configure.log 2>&1 || {
  cat build-configure.log
  exit 1
}
cmake --build build -j"$(nproc)"
