#!/usr/bin/env bash
# The one place that knows fogbot's Debian 12 package list. Installs what is missing, and does
# nothing (fast) when everything is already there. Run as root, or with sudo available.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libeigen3-dev          # IBVS pseudo-inverse, sim geometry
  libapriltag-dev        # tag36h11 detection (server, tests)
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
  libopencv-calib3d-dev  # only the OpenCV modules we use: not the whole libopencv-dev tree
                         # (calib3d: camera calibration and undistorting tag corners)
  libncurses-dev         # operator console
  libboost-dev           # Boost.Asio and Boost.Beast (header-only in Boost 1.74)
  libode-dev             # rigid-body simulation
  libsodium-dev          # HMAC-SHA-512/256 datagram authentication
  libisal-dev            # Reed-Solomon erasure coding of camera fragments (ISA-L)
  nlohmann-json3-dev     # JSON reports and recordings: a well-kept header-only library
  libcli11-dev           # every program's command line (header-only)
  nats-server libnats-dev  # the fleet's cluster (docs/fleet.md): NATS with JetStream, and its C client
  libgtest-dev libgmock-dev
  clang libclang-rt-14-dev  # libFuzzer for the decoder fuzz target
  tmux                   # the console's terminal test
  ccache                 # fast rebuilds in a fresh build folder
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
# Node.js and npm run @mcap/core, the independent MCAP reader of the recording test. Some images ship
# their own Node.js (which conflicts with Debian's npm package), so look for the commands instead.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  missing+=(nodejs npm)
fi
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "deps: installing ${missing[*]}" >&2
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
