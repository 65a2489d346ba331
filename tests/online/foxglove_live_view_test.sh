#!/usr/bin/env bash
# The Foxglove live view with a real client: node drives @foxglove/ws-protocol's
# FoxgloveClient (tests/online/foxglove_client/, installed by scripts/install-deps.sh from
# its lockfile) against freedog-estimator while a 16-s walk plays at 10x. The client must see
# the four channels with their well-known schemas, receive and decode every message, and the
# poses it decodes must equal, state for state, what the process publishes on its ZeroMQ
# output (the Python subscriber's TUM file).
#   foxglove_live_view_test.sh BIN_DIR SOURCE_DIR
set -euo pipefail
bin="$1"; src="$2"
client="$src/tests/online/foxglove_client"
[ -d "$client/node_modules/@foxglove/ws-protocol" ] || { echo "run scripts/install-deps.sh (npm ci in $client)"; exit 1; }
tmp="$(mktemp -d /tmp/freedog_live_view.XXXXXX)"
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$tmp"' EXIT
"$bin/freedog-sim" walk_straight --seed 0 --set steps=12 --out "$tmp/walk" > "$tmp/sim.log" 2>&1
ep="ipc://$tmp/"
"$bin/freedog-estimator" --setup "$tmp/walk" --exit-on-end --live-view-port 0 \
    --sensors "${ep}s" --output "${ep}o" --command "${ep}c" > "$tmp/estimator.log" 2>&1 &
for _ in $(seq 1 100); do grep -q "live view ws://" "$tmp/estimator.log" && break; sleep 0.1; done
url="$(grep -o 'ws://127.0.0.1:[0-9]*' "$tmp/estimator.log" | head -n 1)"
[ -n "$url" ] || { echo "no live view announced"; cat "$tmp/estimator.log"; exit 1; }
(cd "$client" && node check_live_view.mjs "$url" "$tmp/foxglove.tum" 60) > "$tmp/node.log" 2>&1 &
node_pid=$!
/usr/bin/python3 "$src/examples/python/freedog_subscribe.py" --output "${ep}o" --command "${ep}c" \
    --until-finished --timeout 30 --every 1000000 --tum "$tmp/zmq.tum" > "$tmp/subscriber.log" 2>&1 &
subscriber=$!
for _ in $(seq 1 300); do grep -q subscribed "$tmp/subscriber.log" && grep -q subscribed "$tmp/node.log" && break; sleep 0.1; done
# The Foxglove subscriptions reach the server's thread by themselves: wait until it counts all four.
d="$(mktemp -d)"
protoc -I "$src/online/proto" --python_out="$d" "$src/online/proto/freedog.proto"
/usr/bin/python3 - "$d" "${ep}c" <<'PY'
import sys, time, zmq
sys.path.insert(0, sys.argv[1])
import freedog_pb2 as pb
for _ in range(100):
    s = zmq.Context.instance().socket(zmq.REQ); s.setsockopt(zmq.LINGER, 0); s.setsockopt(zmq.RCVTIMEO, 500)
    s.connect(sys.argv[2])
    c = pb.Command(); c.header.schema_version = 1; c.status.SetInParent()
    s.send(c.SerializeToString())
    r = pb.Reply(); r.ParseFromString(s.recv()); s.close()
    if r.live_view_subscriptions >= 4: sys.exit(0)
    time.sleep(0.1)
sys.exit("the live view never counted four subscriptions")
PY
"$bin/freedog-replay" "$tmp/walk" --rate 10 --to "${ep}s" > "$tmp/replay.log" 2>&1
wait $subscriber || { echo "subscriber failed"; cat "$tmp/subscriber.log"; exit 1; }
wait $node_pid || { echo "foxglove client failed"; cat "$tmp/node.log"; exit 1; }
/usr/bin/python3 - "$tmp/foxglove.tum" "$tmp/zmq.tum" "$tmp/node.log" <<'PY'
import json, sys
def rows(path):
    return [[float(x) for x in l.split()] for l in open(path) if l.strip()]
fox, zmq_states = rows(sys.argv[1]), rows(sys.argv[2])
summary = json.loads(open(sys.argv[3]).read().strip().splitlines()[-1])
assert len(fox) == len(zmq_states) > 1000, (len(fox), len(zmq_states))
worst = max(abs(a - b) for r, s in zip(fox, zmq_states) for a, b in zip(r[1:], s[1:]))
assert worst == 0.0, worst
assert max(abs(r[0] - s[0]) for r, s in zip(fox, zmq_states)) < 1e-9
counts = summary["counts"]
assert counts["/trajectory"] >= 30 and counts["/footholds"] >= 150 and counts["/covariance"] >= 15, counts
print("foxglove client: %d poses equal to the ZeroMQ output; %s" % (len(fox), counts))
PY
