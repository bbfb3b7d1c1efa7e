#!/usr/bin/env python3
"""How Example 1's accuracy spreads over initial states, with the settings
given (not a test): for x11(0) = 0.970, 0.971, ..., 1.030 it runs Example 1
with the settings and against its own tight run (rtol 1e-11, atol 1e-13),
and prints, over the 25 states 0.988 to 1.012 and over all 61, the mean
steps, the median, 90th percentile and largest deviation of any e_j from
the tight run over all output samples, and how many are above 1e-4; then
x11(0) = 1 itself. With --wide, 241 states x11(0) = 0.940 to 1.060 in steps
of 0.0005 instead (about 16 s): fine enough to tell two settings' tails
apart, where which of 61 runs land above 1e-4 is partly chance.
One run's deviation at rtol 1e-6 is a draw from this spread
(docs/solver.md), which is what a change of the solver should be judged by.
Runs two at a time; about 4 s on this machine.

    scripts/spread.py [--cfii BIN] [--wide] [PATH=VALUE]...
"""
import os
import statistics
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cfiimetrics import TIGHT, e_deviation, run_cfii  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIO = os.path.join(ROOT, "scenarios", "example1.yaml")


def one(cfii, sets, x):
    """(x11(0), steps, largest abs(e_j - e_j tight)) of one initial state."""
    with tempfile.TemporaryDirectory() as d:
        x0 = [f"plant.states.x11.init={x:.4f}"]
        _, tight = run_cfii(cfii, SCENARIO, x0 + TIGHT, d, "tight")
        data, rows = run_cfii(cfii, SCENARIO, x0 + sets, d, "run")
        if data is None or data["status"] not in ("ok", "bound failed") or not tight:
            sys.exit(f"cfii: spread.py: the run at x11(0) = {x:.4f} failed: "
                     f"{data['message'] if data else 'no summary'}")
        return x, data["solver"]["steps"], e_deviation(rows, tight)[0]


def main():
    args = sys.argv[1:]
    usage = "usage: scripts/spread.py [--cfii BIN] [--wide] [PATH=VALUE]..."
    cfii = os.path.join(ROOT, "build", "cfii")
    wide = False
    while args[:1] in (["--cfii"], ["--wide"]):
        if args[0] == "--wide":
            wide, args = True, args[1:]
            continue
        if len(args) < 2:
            print(f"cfii: spread.py: --cfii needs a program ({usage})", file=sys.stderr)
            sys.exit(2)
        cfii, args = args[1], args[2:]
    bad = [a for a in args if "=" not in a or a.startswith("-")]
    if bad:
        print(f"cfii: spread.py: not a PATH=VALUE setting: {bad[0]} ({usage})", file=sys.stderr)
        sys.exit(2)
    if not (os.path.isfile(cfii) and os.access(cfii, os.X_OK)):
        print(f"cfii: spread.py: {cfii} is not an executable file (scripts/build.sh builds it)",
              file=sys.stderr)
        sys.exit(2)
    # The settings checked once, with cfii's own message (exit 2).
    sets = [a for kv in args for a in ("--set", kv)]
    chk = subprocess.run([cfii, "check", SCENARIO, *sets], capture_output=True, text=True)
    if chk.returncode != 0:
        sys.stderr.write(chk.stderr)
        sys.exit(2)
    if wide:
        xs = [round(0.940 + 0.0005 * k, 4) for k in range(241)]
        groups = [("x11(0) = 0.940 to 1.060", lambda x: True)]
    else:
        xs = [round(0.970 + 0.001 * k, 3) for k in range(61)]
        groups = [("x11(0) = 0.988 to 1.012", lambda x: 0.9875 < x < 1.0125),
                  ("x11(0) = 0.970 to 1.030", lambda x: True)]
    with ThreadPoolExecutor(2) as ex:
        res = list(ex.map(lambda x: one(cfii, args, x), xs))
    print(f"Example 1 with {' '.join(args) or 'the defaults'} ({cfii}):")
    for label, keep in groups:
        rs = [r for r in res if keep(r[0])]
        devs = sorted(r[2] for r in rs)
        p90 = devs[round(0.9 * (len(devs) - 1))]
        print(f"  {label}: {len(rs)} runs, mean steps {statistics.mean(r[1] for r in rs):.0f}, "
              f"median deviation {statistics.median(devs):.1e}, 90th percentile {p90:.1e}, "
              f"largest {devs[-1]:.1e}, {sum(d > 1e-4 for d in devs)} above 1e-4")
    x, steps, dev = next(r for r in res if r[0] == 1.0)
    print(f"  x11(0) = 1: {steps} steps, deviation {dev:.1e}")


if __name__ == "__main__":
    main()
