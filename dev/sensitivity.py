#!/usr/bin/env python3
"""How sensitive a scenario's tracking errors are to its initial state (not a
test): runs the scenario tightly (rtol 1e-11, atol 1e-13), then once more for
each plant state with its initial value moved by R max(|x(0)|, 1) (R = 1e-6
unless --rel says otherwise), and prints, for each, the largest change of
any e_j over the output samples, where it happens, and that change divided
by the move. A local error of rtol in one state at t = 0 moves e by about
rtol times that factor, and a run makes such errors at every step: a factor
of 30 or more means that no integrator held to rtol can promise e to much
better than 30 rtol (docs/solver.md, the Nussbaum variant). Runs two at a
time; a few seconds for the paper's examples.

    dev/sensitivity.py [--cfii BIN] [--rel R] SCENARIO [PATH=VALUE]...
"""
import os
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts"))
from cfiimetrics import (TIGHT, check_settings, e_deviation, plant_states, run_cfii,  # noqa: E402
                         run_ok, script_fail)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
USAGE = "usage: dev/sensitivity.py [--cfii BIN] [--rel R] SCENARIO [PATH=VALUE]..."


def fail(msg, code=2):
    script_fail("sensitivity.py", msg, code)


def main():
    args = sys.argv[1:]
    cfii = os.path.join(ROOT, "build", "cfii")
    rel = 1e-6
    while args[:1] in (["--cfii"], ["--rel"]):
        if len(args) < 2:
            fail(f"{args[0]} needs a value ({USAGE})")
        if args[0] == "--cfii":
            cfii = args[1]
        else:
            try:
                rel = float(args[1])
            except ValueError:
                rel = float("nan")
            if not 0 < rel < 1:
                fail(f"--rel {args[1]}: not a number in (0, 1) ({USAGE})")
        args = args[2:]
    if not args or args[0].startswith("-"):
        fail(f"no scenario ({USAGE})")
    scn, sets = args[0], args[1:]
    check_settings("sensitivity.py", USAGE, cfii, scn, sets)
    with tempfile.TemporaryDirectory() as d:
        data, tight = run_cfii(cfii, scn, sets + TIGHT, d, "tight")
        if not run_ok(data, tight):
            fail(f"the tight run failed: {data['message'] if data else 'no summary'}", 1)
        names = plant_states(cfii, scn, sets, tight[0])

        def one(name):
            x0 = tight[0][name]
            move = rel * max(abs(x0), 1.0)
            with tempfile.TemporaryDirectory() as dd:
                res, rows = run_cfii(cfii, scn, sets + TIGHT +
                                     [f"plant.states.{name}.init={x0 + move!r}"], dd, "moved")
            if not run_ok(res, rows):
                fail(f"the run with {name}(0) moved failed: "
                     f"{res['message'] if res else 'no summary'}", 1)
            dev, t, col = e_deviation(rows, tight)
            return name, x0, move, dev, t, col

        with ThreadPoolExecutor(2) as ex:
            res = list(ex.map(one, names))
    print(f"{scn} {' '.join(sets)}: each plant state's initial value moved by "
          f"{rel:g} max(|x(0)|, 1), against the unmoved run (both at rtol 1e-11, atol 1e-13)")
    print("| state | x(0) | move | largest change of e | where | change / move |")
    print("|---|---|---|---|---|---|")
    for name, x0, move, dev, t, col in res:
        print(f"| {name} | {x0:g} | {move:.1e} | {dev:.1e} | {col} at t = {t:.3g} | "
              f"{dev / move:.1f} |")
    worst = max(res, key=lambda r: r[3] / r[2])
    print(f"largest factor: {worst[3] / worst[2]:.1f} ({worst[0]}(0))")


if __name__ == "__main__":
    main()
