#!/usr/bin/env bash
# The README's demo command: installs what is missing, builds (Release), and runs the main
# job end to end on the embedded defaults.
#
# Main job: simulate the thesis's odometry trial (walk_straight: 40 crawl steps of 8 cm,
# MuJoCo physics with sensor models), then score the three odometry models of §4.1–4.3 on it
# with freedog-bench (Fig. 4.5 of the thesis): the table, results.json, TUM trajectories and
# the error plot land in ${DEMO_OUT:-build/demo}.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
# Only the three tools the demo runs (scripts/test.sh builds everything, tests included).
BUILD_TARGETS="freedog-sim freedog-inspect freedog-bench" bash "$root/scripts/build.sh"
bin="${BUILD_DIR:-$root/build}/bin"
out="${DEMO_OUT:-${BUILD_DIR:-$root/build}/demo}"
mkdir -p "$out"

echo "== simulate walk_straight (seed 0) =="
"$bin/freedog-sim" walk_straight --out "$out/walk_straight_seed0" --seed 0 --force
echo
echo "== dataset =="
"$bin/freedog-inspect" dataset "$out/walk_straight_seed0"
echo
echo "== odometry benchmark (thesis Fig. 4.5) =="
"$bin/freedog-bench" "$out/walk_straight_seed0" --out "$out/bench" --force
echo
echo "plot: $out/bench/walk_straight_seed0/error.png"
