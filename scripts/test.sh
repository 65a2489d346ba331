#!/usr/bin/env bash
# The README's test command: installs what is missing, builds (Release), runs every test.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
start=$(date +%s)
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
build_dir="${BUILD_DIR:-$root/build}"
ctest --test-dir "$build_dir" --output-on-failure -j "${JOBS:-$(nproc)}" --timeout 600
echo "scripts/test.sh: finished in $(( $(date +%s) - start )) s"
