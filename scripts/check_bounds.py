#!/usr/bin/env python3
"""Checks a tracking-error bound on any CSV with a header row (cfii's, or one
written by another tool): |SIGNAL| <= B for every sample with AFTER <= t <=
BEFORE. Exit status 0 when the bound holds, 1 when it is broken (saying where
and by how much), 2 for a usage error or a file it cannot use.

    scripts/check_bounds.py CSV --signal s1.e --after 10 --max-abs 0.02 [--before 20] [--time t]
"""
import argparse
import csv
import math
import sys


def fail(msg):
    print(f"check_bounds: {msg}", file=sys.stderr)
    sys.exit(2)


def main():
    ap = argparse.ArgumentParser(prog="check_bounds.py", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--signal", required=True, help="the column to bound")
    ap.add_argument("--max-abs", type=float, required=True, help="the bound B")
    ap.add_argument("--after", type=float, default=-math.inf, help="window start (default: all)")
    ap.add_argument("--before", type=float, default=math.inf, help="window end (default: all)")
    ap.add_argument("--time", default="t", help="the time column (default t)")
    a = ap.parse_args()
    if not a.max_abs >= 0:
        fail("--max-abs must be a number >= 0")
    try:
        f = open(a.csv, newline="")
    except OSError as e:
        fail(f"cannot read {a.csv}: {e.strerror}")
    with f:
        reader = csv.reader(f)
        header = next(reader, None)
        if not header:
            fail(f"{a.csv} is empty")
        for col in (a.time, a.signal):
            if col not in header:
                fail(f"{a.csv} has no column '{col}' (columns: {', '.join(header[:12])}"
                     f"{', ...' if len(header) > 12 else ''})")
        it, isig = header.index(a.time), header.index(a.signal)
        n = above = 0
        worst = worst_t = first_t = None
        for line, row in enumerate(reader, 2):
            try:
                t, v = float(row[it]), float(row[isig])
            except (ValueError, IndexError):
                fail(f"{a.csv}:{line}: not a number in '{a.time}' or '{a.signal}'")
            if not (a.after <= t <= a.before):
                continue
            n += 1
            if not abs(v) <= a.max_abs:  # NaN breaks the bound too
                above += 1
                first_t = t if first_t is None else first_t
            if worst is None or not abs(v) <= worst:
                worst, worst_t = abs(v), t
    window = f"[{a.after:g}, {a.before:g}]"
    if n == 0:
        fail(f"no sample of {a.signal} with {a.time} in {window}")
    if above:
        print(f"check_bounds: |{a.signal}| <= {a.max_abs:g} on {window} is broken: it reaches "
              f"{worst:.6g} at {a.time} = {worst_t:g} (by {worst - a.max_abs:.3g}); {above} of "
              f"{n} samples are above the bound, the first at {a.time} = {first_t:g}")
        sys.exit(1)
    print(f"check_bounds: |{a.signal}| <= {a.max_abs:g} on {window} holds: the largest is "
          f"{worst:.6g} at {a.time} = {worst_t:g} ({n} samples)")


if __name__ == "__main__":
    main()
