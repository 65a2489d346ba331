#!/usr/bin/env bash
# The README's demo command: installs what is missing, builds (Release), and runs the main
# job end to end on the embedded defaults.
#
# Main job for now: load the shipped LittleDog model and print it, then write a small
# example dataset in the on-disk format, read it back, verify the round trip is lossless
# and summarise it. Output goes to ${DEMO_OUT:-build/demo}.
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
echo "== dataset round trip =="
"$bin/freedog-inspect" example --out "$out/example_dataset" --seconds 5 --seed 0 --force
