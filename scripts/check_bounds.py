#!/usr/bin/env python3
"""Checks a tracking-error bound on any CSV with a header row (cfii's, or one
written by another tool): |SIGNAL| <= B for every sample with AFTER <= t <=
BEFORE. Exit status 0 when the bound holds, 1 when it is broken (saying where
and by how much; a NaN or an infinite value breaks it), 2 for a usage error
or a file it cannot use (missing, not UTF-8 text, a row without every
column, a time that is not a finite number, no sample in the window).

    scripts/check_bounds.py CSV --signal s1.e --after 10 --max-abs 0.02 [--before 20] [--time t]
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from cfiicsv import CSVError, Reader, check_width, columns, header_of, number, shown  # noqa: E402


def fail(msg):
    print(f"check_bounds: {msg}", file=sys.stderr)
    sys.exit(2)


def check(a):
    """(samples in the window, samples above the bound, the largest |value|
    and its time, the first time above the bound)."""
    rows = iter(Reader(a.csv))
    header = header_of(a.csv, rows)
    for col in (a.time, a.signal):
        if col not in header:
            fail(f"{shown(a.csv, 400)} has no column '{shown(col)}' (columns: {columns(header)})")
    it, isig = header.index(a.time), header.index(a.signal)
    n = above = rows_read = 0
    worst = worst_t = first_t = None
    for line, row in rows:
        rows_read += 1
        check_width(a.csv, header, line, row)
        t = number(a.csv, line, a.time, row[it])
        if not math.isfinite(t):
            fail(f"{shown(a.csv, 400)}:{line}: {shown(a.time)} is {t}, not a time")
        v = number(a.csv, line, a.signal, row[isig])
        if not (a.after <= t <= a.before):
            continue
        n += 1
        if not abs(v) <= a.max_abs:  # NaN breaks the bound too
            above += 1
            first_t = t if first_t is None else first_t
        if worst is None or not abs(v) <= worst:
            worst, worst_t = abs(v), t
    if not rows_read:
        fail(f"{shown(a.csv, 400)}: a header but no data rows")
    return n, above, worst, worst_t, first_t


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
    if math.isnan(a.after) or math.isnan(a.before):
        fail("--after and --before must be numbers")
    if not a.after <= a.before:
        fail(f"--after {a.after:g} is later than --before {a.before:g}")
    try:
        n, above, worst, worst_t, first_t = check(a)
    except CSVError as e:
        fail(str(e))
    window = f"[{a.after:g}, {a.before:g}]"
    if n == 0:
        fail(f"no sample of {shown(a.signal)} with {shown(a.time)} in {window}")
    samples = f"{n} sample{'s' if n != 1 else ''}"
    if above:
        print(f"check_bounds: |{a.signal}| <= {a.max_abs:g} on {window} is broken: it reaches "
              f"{worst:.6g} at {a.time} = {worst_t:g} (by {worst - a.max_abs:.3g}); {above} of "
              f"{samples} {'are' if above != 1 else 'is'} above the bound, the first at "
              f"{a.time} = {first_t:g}")
        sys.exit(1)
    print(f"check_bounds: |{a.signal}| <= {a.max_abs:g} on {window} holds: the largest is "
          f"{worst:.6g} at {a.time} = {worst_t:g} ({samples})")


if __name__ == "__main__":
    main()
