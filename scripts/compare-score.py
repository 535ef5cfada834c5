#!/usr/bin/env python3
"""Side by side: `BIN score --gt GT --pred PRED --threads T` for several builds.

Usage: scripts/compare-score.py GT PRED BIN [BIN ...] [--runs N] [--threads 2,1]

Runs the builds alternately (so that each sees the same minutes of a shared
machine), times each process from spawn to exit, and prints per build and
thread count the median and the minimum wall time and the largest peak
memory (ru_maxrss of the child). The reports must agree: a build whose
report differs from the first build's is named and the script exits 1.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("gt")
    parser.add_argument("pred")
    parser.add_argument("builds", nargs="+")
    parser.add_argument("--runs", type=int, default=21)
    parser.add_argument("--threads", default="2,1")
    args = parser.parse_args()
    status = 0
    out_fd, out_path = tempfile.mkstemp(prefix="compare-score.")
    os.close(out_fd)
    try:
        status = compare(args, out_path)
    finally:
        os.unlink(out_path)
    return status


def compare(args, out_path: str) -> int:
    status = 0
    for threads in [int(t) for t in args.threads.split(",")]:
        walls = {b: [] for b in args.builds}
        peaks = {b: 0 for b in args.builds}
        reports = {}
        for _ in range(args.runs):
            for build in args.builds:
                command = [build, "score", "--gt", args.gt, "--pred", args.pred, "--threads", str(threads)]
                start = time.perf_counter()
                pid = os.posix_spawn(command[0], command, os.environ,
                                     file_actions=[(os.POSIX_SPAWN_OPEN, 1, out_path,
                                                    os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)])
                _, code, usage = os.wait4(pid, 0)
                walls[build].append(time.perf_counter() - start)
                if code != 0:
                    print(f"{build}: exit status {code}", file=sys.stderr)
                    return 1
                peaks[build] = max(peaks[build], usage.ru_maxrss)
                with open(out_path) as f:
                    reports.setdefault(build, f.read())
        for build in args.builds:
            w = walls[build]
            print(f"{build}  threads {threads}  median {1000 * statistics.median(w):.1f} ms  "
                  f"min {1000 * min(w):.1f} ms  peak {peaks[build] / 1024:.1f} MiB")
            if reports[build] != reports[args.builds[0]]:
                print(f"{build}: its report differs from {args.builds[0]}'s", file=sys.stderr)
                status = 1
    return status


if __name__ == "__main__":
    sys.exit(main())
