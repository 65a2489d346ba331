#!/usr/bin/python3
"""Subscribes to freedog-estimator's output and prints the fused state and the health.

  examples/python/freedog_subscribe.py [--output ipc:///tmp/freedog-output] [--every 100]
                                       [--until-finished] [--latency]

The wire schema is online/proto/freedog.proto; its Python module is generated here with
protoc (Debian: protobuf-compiler, python3-protobuf, python3-zmq). --latency prints the
input-to-output latency (the sensor message's send time to this receive, both on the host's
monotonic clock) when the stream finishes or on Ctrl-C.
"""
import argparse
import importlib
import os
import subprocess
import sys
import tempfile
import time

import zmq


def load_schema():
    proto_dir = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "online", "proto")
    out = tempfile.mkdtemp(prefix="freedog_pb_")
    subprocess.run(["protoc", "-I", proto_dir, "--python_out", out, os.path.join(proto_dir, "freedog.proto")],
                   check=True)
    sys.path.insert(0, out)
    return importlib.import_module("freedog_pb2")


def wait_for_subscription(pb, endpoint, timeout_s=30.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        request = zmq.Context.instance().socket(zmq.REQ)
        request.setsockopt(zmq.LINGER, 0)
        request.setsockopt(zmq.RCVTIMEO, 500)
        request.connect(endpoint)
        command = pb.Command()
        command.header.schema_version = 1
        command.status.SetInParent()
        request.send(command.SerializeToString())
        try:
            reply = pb.Reply()
            reply.ParseFromString(request.recv())
            if reply.ok and reply.state_subscribers >= 1:
                print("subscribed", flush=True)
                return
        except zmq.Again:
            pass
        finally:
            request.close()
        time.sleep(0.05)
    sys.exit("freedog-estimator at %s did not count this subscriber within %.0f s" % (endpoint, timeout_s))


def percentile(values, p):
    values = sorted(values)
    return values[min(len(values) - 1, int(p * len(values)))] if values else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--output", default="ipc:///tmp/freedog-output", help="freedog-estimator's --output")
    parser.add_argument("--every", type=int, default=100, help="print every N-th state")
    parser.add_argument("--until-finished", action="store_true", help="exit after the health says finished")
    parser.add_argument("--latency", action="store_true", help="print latency statistics at the end")
    parser.add_argument("--timeout", type=float, default=0, help="exit after this many seconds without a message")
    parser.add_argument("--tum", help="also write the states as a TUM trajectory (t x y z qx qy qz qw)")
    parser.add_argument("--command", help="freedog-estimator's --command: wait until it counts this subscriber, "
                                          "then print 'subscribed' (so that a replay started after loses nothing)")
    args = parser.parse_args()
    pb = load_schema()
    socket = zmq.Context().socket(zmq.SUB)
    socket.setsockopt(zmq.SUBSCRIBE, b"")
    socket.setsockopt(zmq.RCVHWM, 100000)
    if args.timeout > 0:
        socket.setsockopt(zmq.RCVTIMEO, int(args.timeout * 1000))
    socket.connect(args.output)
    if args.command:
        wait_for_subscription(pb, args.command)
    latencies, states = [], 0
    tum = open(args.tum, "w") if args.tum else None
    try:
        while True:
            try:
                data = socket.recv()
            except zmq.Again:
                print("no message for %.0f s" % args.timeout, file=sys.stderr)
                break
            received = time.monotonic_ns()
            message = pb.OutputMessage()
            message.ParseFromString(data)
            if message.header.schema_version != 1:
                print("unknown schema version %d" % message.header.schema_version, file=sys.stderr)
                continue
            if message.HasField("state"):
                s = message.state
                latencies.append(1e-6 * (received - s.input_sent_ns))
                if tum:
                    tum.write("%.9f %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n" % (
                        1e-9 * s.t_ns, s.p_w_b.x, s.p_w_b.y, s.p_w_b.z, s.q_w_b.x, s.q_w_b.y, s.q_w_b.z, s.q_w_b.w))
                if states % args.every == 0:
                    print("t %9.3f s  p %+.4f %+.4f %+.4f m  q %+.4f %+.4f %+.4f %+.4f  v %+.3f %+.3f %+.3f m/s  feet %s"
                          % (1e-9 * s.t_ns, s.p_w_b.x, s.p_w_b.y, s.p_w_b.z, s.q_w_b.w, s.q_w_b.x, s.q_w_b.y,
                             s.q_w_b.z, s.v_w_b.x, s.v_w_b.y, s.v_w_b.z,
                             "".join("x" if c else "." for c in s.contact)))
                states += 1
            elif message.HasField("health"):
                h = message.health
                print("health: %d states, received %s, rejected %s, %d lost, latency p50 %.3f ms, solve p50 %.2f ms%s"
                      % (h.states, dict(h.received), dict(h.rejected), h.lost, h.latency_p50_ms, h.solve_p50_ms,
                         ", finished" if h.finished else ""))
                if h.finished and args.until_finished:
                    break
    except KeyboardInterrupt:
        pass
    if tum:
        tum.close()
    if args.latency and latencies:
        print("input-to-output latency over %d states: median %.3f ms, p99 %.3f ms, max %.3f ms"
              % (len(latencies), percentile(latencies, 0.5), percentile(latencies, 0.99), max(latencies)))


if __name__ == "__main__":
    main()
