#!/usr/bin/env bash
# Installs the Debian packages freedog builds against. Idempotent: when every package is
# already present it only runs dpkg-query and exits, so it is cheap to call from every script.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev            # linear algebra, used everywhere
  liburdfdom-dev           # robot model from URDF (kinematics/)
  libyaml-cpp-dev          # dataset.yaml, calibration.yaml, options files
  libopencv-dev            # PNG images in datasets (imgcodecs), later all of vision/
  libgoogle-glog-dev       # logging in the libraries
  libcli11-dev             # command lines in apps/
  libgtest-dev libgmock-dev # unit tests
  libbenchmark-dev         # Google Benchmark programs in tests/bench/
  libmujoco-dev            # physics of the simulator (datasets/sim/)
  libceres-dev             # tests push ceres::Jet through the kinematics; later the estimator
  libapriltag-dev          # AprilTag detection (vision/)
  nlohmann-json3-dev       # results.json and the options record (header-only)
  libspng-dev libdeflate-dev # only tests/bench/bench_png.cc, timing them against our PNG encoder
  libzmq3-dev cppzmq-dev   # the online process's transport (online/, freedog-estimator, freedog-replay)
  libprotobuf-dev protobuf-compiler # its wire schema (online/proto/freedog.proto)
  python3-zmq python3-protobuf # examples/python/freedog_subscribe.py (and its test)
  clang libclang-rt-14-dev # libFuzzer harnesses (scripts/fuzz.sh; their corpus re-run is a test)
  libwebsocketpp-dev libasio-dev # the Foxglove live view (online/foxglove_server.cc)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# node and npm for the Foxglove client test (Debian's, unless the machine has its own).
command -v node > /dev/null || missing+=(nodejs)
command -v npm > /dev/null || missing+=(npm)

if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The Foxglove WebSocket client the live-view test drives, exactly as its lockfile says.
client="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tests/online/foxglove_client"
if [ ! -d "$client/node_modules/@foxglove/ws-protocol" ]; then
  echo "install-deps: npm ci in $client"
  (cd "$client" && npm ci --no-audit --no-fund --loglevel=error)
fi
