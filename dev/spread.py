#!/usr/bin/env python3
"""How a scenario's accuracy spreads over initial states, with the settings
given (not a test): for 61 initial values of one plant state, its own
x(0) (1 + 0.001 k) for k = -30 ... 30 (Example 1's x11(0) = 0.970, 0.971,
..., 1.030 by default), it runs the scenario with the settings and against
its own tight run (rtol 1e-11, atol 1e-13), and prints, over the 25 values
within 1.2 % of x(0) and over all 61, the mean steps, the median, 90th
percentile and largest deviation of any e_j from the tight run over all
output samples, and how many are above 1e-4; then x(0) itself. With --wide,
241 values within 6 % (steps of 0.05 %) instead, about 16 s for Example 1:
fine enough to tell two settings' tails apart, where which of 61 runs land
above 1e-4 is partly chance. One run's deviation at rtol 1e-6 is a draw
from this spread (docs/solver.md), which is what a change of the solver
should be judged by. Runs two at a time; about 4 s for Example 1.

    dev/spread.py [--cfii BIN] [--wide] [--scenario FILE --state NAME] [PATH=VALUE]...
"""
import os
import statistics
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts"))
from cfiimetrics import (TIGHT, check_settings, e_deviation, plant_states, run_cfii,  # noqa: E402
                         run_ok, script_fail)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
USAGE = ("usage: dev/spread.py [--cfii BIN] [--wide] [--scenario FILE --state NAME] "
         "[PATH=VALUE]...")


def fail(msg, code=2):
    script_fail("spread.py", msg, code)


def one(cfii, scn, state, sets, k, x):
    """(k, steps, largest abs(e_j - e_j tight)) with state(0) = x."""
    with tempfile.TemporaryDirectory() as d:
        x0 = [f"plant.states.{state}.init={x!r}"]
        _, tight = run_cfii(cfii, scn, x0 + sets + TIGHT, d, "tight")
        data, rows = run_cfii(cfii, scn, x0 + sets, d, "run")
        if not run_ok(data, rows) or not tight:
            fail(f"the run at {state}(0) = {x:.6g} failed: "
                 f"{data['message'] if data else 'no summary'}", 1)
        return k, data["solver"]["steps"], e_deviation(rows, tight)[0]


def main():
    args = sys.argv[1:]
    cfii = os.path.join(ROOT, "build", "cfii")
    scn, state, wide = os.path.join(ROOT, "scenarios", "example1.yaml"), "x11", False
    while args[:1] in (["--cfii"], ["--wide"], ["--scenario"], ["--state"]):
        if args[0] == "--wide":
            wide, args = True, args[1:]
            continue
        if len(args) < 2:
            fail(f"{args[0]} needs a value ({USAGE})")
        if args[0] == "--cfii":
            cfii = args[1]
        elif args[0] == "--scenario":
            scn = args[1]
        else:
            state = args[1]
        args = args[2:]
    check_settings("spread.py", USAGE, cfii, scn, args)
    with tempfile.TemporaryDirectory() as d:
        data, rows = run_cfii(cfii, scn, args + ["time.end=1e-6", "output.settle=0"], d, "x0")
    if not run_ok(data, rows):
        fail(f"the run for the initial state failed: {data['message'] if data else 'no summary'}",
             1)
    names = plant_states(cfii, scn, args, rows[0])
    if state not in names:
        fail(f"--state {state}: not a plant state of {scn} (its plant states: "
             f"{', '.join(names)})")
    x0 = rows[0][state]
    if wide:
        ks, inner = range(-120, 121), None
        scale = 0.0005
    else:
        ks, inner = range(-30, 31), 12
        scale = 0.001
    with ThreadPoolExecutor(2) as ex:
        res = list(ex.map(lambda k: one(cfii, scn, state, args, k, round(x0 * (1 + scale * k), 12)),
                          ks))
    name = os.path.basename(scn)
    print(f"{name} with {' '.join(args) or 'the defaults'} ({cfii}):")
    groups = [(lambda k: True, len(ks) // 2)]
    if inner:
        groups.insert(0, (lambda k: abs(k) <= inner, inner))
    for keep, half in groups:
        rs = [r for r in res if keep(r[0])]
        devs = sorted(r[2] for r in rs)
        p90 = devs[round(0.9 * (len(devs) - 1))]
        print(f"  {state}(0) = {x0 * (1 - scale * half):.6g} to {x0 * (1 + scale * half):.6g}: "
              f"{len(rs)} runs, mean steps {statistics.mean(r[1] for r in rs):.0f}, median "
              f"deviation {statistics.median(devs):.1e}, 90th percentile {p90:.1e}, largest "
              f"{devs[-1]:.1e}, {sum(d > 1e-4 for d in devs)} above 1e-4")
    _, steps, dev = next(r for r in res if r[0] == 0)
    print(f"  {state}(0) = {x0:.6g}: {steps} steps, deviation {dev:.1e}")


if __name__ == "__main__":
    main()
