#!/usr/bin/env bash
# Configures (Release by default) and builds freedog into build/; executables land in build/bin/.
# Usage: scripts/build.sh [extra cmake args]
# Environment: BUILD_DIR, BUILD_TYPE, JOBS override the defaults; BUILD_TARGETS (space-separated
# target names) builds only those and what they need (scripts/demo.sh builds its three tools).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
jobs="${JOBS:-$(nproc)}"
# ccache keys on paths relative to the checkout, so a second clone (or CI's) reuses the cache.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
generator=()
if command -v ninja >/dev/null 2>&1 && [ ! -f "$build_dir/Makefile" ]; then generator=(-G Ninja); fi
cmake -S "$root" -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" "$@" >/dev/null
targets=()
for t in ${BUILD_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$build_dir" -j "$jobs" "${targets[@]}"
