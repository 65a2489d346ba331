#!/usr/bin/env bash
# examples/python/freedog_subscribe.py against the real processes: a 16-s walk replayed at
# 10x (what the estimator sustains with room to spare; --rate 0 would be a flood, which the
# estimator's queue cuts); the Python subscriber (schema compiled by protoc for Python) must
# receive every state, and the TUM trajectory it writes must equal freedog-bench's
# fused_leg_imu pose for pose (to the 17 significant digits both print).
#   python_example_test.sh BIN_DIR SOURCE_DIR
set -euo pipefail
bin="$1"; src="$2"
tmp="$(mktemp -d /tmp/freedog_python_example.XXXXXX)"
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$tmp"' EXIT
"$bin/freedog-sim" walk_straight --seed 0 --set steps=12 --out "$tmp/walk" > "$tmp/sim.log" 2>&1
"$bin/freedog-bench" "$tmp/walk" --estimators fused_leg_imu --no-plots \
    --set estimator.fused_leg_imu.window.max_solver_time_s=1e9 --out "$tmp/bench" > "$tmp/bench.log" 2>&1
ep="ipc://$tmp/"
"$bin/freedog-estimator" --setup "$tmp/walk" --set window.max_solver_time_s=1e9 --exit-on-end --live-view-port -1 \
    --sensors "${ep}s" --output "${ep}o" --command "${ep}c" > "$tmp/estimator.log" 2>&1 &
/usr/bin/python3 "$src/examples/python/freedog_subscribe.py" --output "${ep}o" --command "${ep}c" \
    --until-finished --timeout 30 --every 1000000 --tum "$tmp/online.tum" > "$tmp/subscriber.log" 2>&1 &
subscriber=$!
for _ in $(seq 1 300); do grep -q subscribed "$tmp/subscriber.log" && break; sleep 0.1; done
grep -q subscribed "$tmp/subscriber.log" || { echo "subscriber did not subscribe"; cat "$tmp"/*.log; exit 1; }
"$bin/freedog-replay" "$tmp/walk" --rate 10 --to "${ep}s" > "$tmp/replay.log" 2>&1
wait $subscriber || { echo "subscriber failed"; cat "$tmp/subscriber.log"; exit 1; }
/usr/bin/python3 - "$tmp/online.tum" "$tmp/bench/walk/fused_leg_imu.tum" <<'PY'
import sys
def rows(path):
    return [[float(x) for x in l.split()] for l in open(path) if l.strip() and not l.startswith('#')]
online, bench = rows(sys.argv[1]), rows(sys.argv[2])
assert len(online) == len(bench) and len(bench) > 1000, (len(online), len(bench))
worst = max(abs(a - b) for r, s in zip(online, bench) for a, b in zip(r, s))
assert worst < 1e-12, worst
print("python subscriber: %d states, equal to freedog-bench's (max difference %g)" % (len(online), worst))
PY
