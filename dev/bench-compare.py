#!/usr/bin/env python3
"""Interleaved comparison of cfii builds (not a test): runs each binary N times
on the same scenario, alternating them run for run, and prints the 10th
percentile, median and mean whole-process wall time of each. Interleaving
keeps the drift of a shared virtual machine (20 to 30 % within minutes) out
of the comparison. Every run writes its CSV and summary into a temporary
folder; the default run is Example 1 with cfii's defaults.

    dev/bench-compare.py N BINARY [BINARY...] [-- RUN-ARGUMENTS...]

e.g. dev/bench-compare.py 300 /tmp/old/build/cfii build/cfii
     dev/bench-compare.py 100 A/cfii B/cfii -- scenarios/example1.yaml --set time.end=1e-6
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    argv = sys.argv[1:]
    if len(argv) < 2 or not argv[0].isdigit():
        print("cfii: usage: dev/bench-compare.py N BINARY [BINARY...] [-- RUN-ARGUMENTS...]",
              file=sys.stderr)
        sys.exit(2)
    n = int(argv[0])
    rest = argv[1:]
    if "--" in rest:
        k = rest.index("--")
        bins, args = rest[:k], rest[k + 1:]
    else:
        bins, args = rest, []
    if not args:
        args = [os.path.join(ROOT, "scenarios", "example1.yaml")]
    for b in bins:
        if not (os.path.isfile(b) and os.access(b, os.X_OK)):
            print(f"cfii: bench-compare.py: {b} is not an executable file", file=sys.stderr)
            sys.exit(2)
    if n < 1:
        print("cfii: bench-compare.py: N must be at least 1", file=sys.stderr)
        sys.exit(2)
    times = {b: [] for b in bins}
    with tempfile.TemporaryDirectory() as d:
        for _ in range(n):
            for i, b in enumerate(bins):
                cmd = [b, "run", *args[:1], "-q", "-o", f"{d}/{i}.csv", "--summary", f"{d}/{i}.json",
                       *args[1:]]
                s = time.perf_counter()
                subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                times[b].append(time.perf_counter() - s)
    for b in bins:
        v = sorted(times[b])
        print(f"{b}: {n} runs, 10th percentile {v[len(v) // 10] * 1e3:.2f} ms, median "
              f"{statistics.median(v) * 1e3:.2f} ms, mean {statistics.mean(v) * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
