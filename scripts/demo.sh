#!/usr/bin/env bash
# The README's demo command: installs what is missing, builds (Release), and runs the main
# job end to end on the embedded defaults.
#
# Main job: simulate the thesis's odometry trial (walk_straight: 40 crawl steps of 8 cm,
# MuJoCo physics, sensor models) into a dataset, validate and summarise it. Output goes to
# ${DEMO_OUT:-build/demo}.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
bin="${BUILD_DIR:-$root/build}/bin"
out="${DEMO_OUT:-${BUILD_DIR:-$root/build}/demo}"
mkdir -p "$out"

echo "== robot model =="
"$bin/freedog-inspect" robot
echo
echo "== simulate walk_straight (seed 0) =="
"$bin/freedog-sim" walk_straight --out "$out/walk_straight_seed0" --seed 0 --force
echo
echo "== dataset =="
"$bin/freedog-inspect" dataset "$out/walk_straight_seed0"
