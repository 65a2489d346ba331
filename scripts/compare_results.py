#!/usr/bin/python3
"""Compares two freedog-bench results.json files field for field.

Usage: scripts/compare_results.py BEFORE.json AFTER.json [--ignore REGEX ...]

Wall-clock fields (keys matching wall|time_s|realtime|latency|_ms|solve_p), the effective
options of each record ("options") and the run's configuration ("config") are skipped by default: they differ run to run or are new. Every
other value must be equal exactly (numbers bit for bit as printed). Prints each difference with
its JSON path and exits 1 when there is one, 0 otherwise.
"""
import argparse
import json
import re
import sys

DEFAULT_IGNORE = [r"wall", r"time_s$", r"realtime", r"latency", r"_ms$", r"^solve_p", r"^options$", r"^config$"]


def compare(a, b, path, ignore, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if any(r.search(key) for r in ignore):
                continue
            if key not in a or key not in b:
                out.append(f"{path}/{key}: only in {'after' if key not in a else 'before'}")
                continue
            compare(a[key], b[key], f"{path}/{key}", ignore, out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} entries before, {len(b)} after")
        for i, (x, y) in enumerate(zip(a, b)):
            compare(x, y, f"{path}[{i}]", ignore, out)
    elif a != b:
        out.append(f"{path}: {a!r} -> {b!r}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--ignore", action="append", default=[],
                        help="extra key regex to skip (repeatable)")
    args = parser.parse_args()
    ignore = [re.compile(r) for r in DEFAULT_IGNORE + args.ignore]
    with open(args.before) as f:
        before = json.load(f)
    with open(args.after) as f:
        after = json.load(f)
    diffs = []
    compare(before, after, "", ignore, diffs)
    records = len(before.get("records", [])) if isinstance(before, dict) else 0
    for d in diffs[:200]:
        print(d)
    if diffs:
        print(f"{len(diffs)} differences over {records} records")
        return 1
    print(f"identical: {records} records (wall-clock fields and options skipped)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
