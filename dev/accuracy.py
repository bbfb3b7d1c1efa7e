#!/usr/bin/env python3
"""Accuracy of cfii's settings on every paper scenario (docs/solver.md):
Example 1 with the bounding and the Nussbaum last step, and the USV with
Controller 2 (I&I) and Controller 1 (Lyapunov), each at rtol 1e-6 and 1e-7
with Newton convergence coefficients 0.1 (the default) and 1e-3, and with
v_j's tolerance relative to |v_j| (solver.v_scale: state) instead of to the
input it commands (limit, the default), the rest at cfii's defaults, and
once as shipped (the scenario's own solver settings). For each run: steps,
Newton iterations, wall time, and the largest deviation of every e_j from a
tight run (rtol 1e-11, atol 1e-13) over all output samples, with where it
happens. Then the spread of that deviation for Example 1 over 25 initial
states x11(0) = 0.988 to 1.012, at both tolerances, both v_scale rules, and
with and without the BDF restarts at saturation events; and over 61 initial
states x11(0) = 0.970 to 1.030 with the defaults at rtol 1e-6 and 1e-7.
Writes docs/accuracy.md (or the file given). Takes about half a minute.

    dev/accuracy.py [OUT.md]
"""
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts"))
from cfiimetrics import TIGHT, e_deviation, run_cfii, write_doc  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CFII = os.path.join(ROOT, "build", "cfii")
CASES = [
    ("Example 1", "example1.yaml", []),
    ("Example 1, Nussbaum", "example1_nussbaum.yaml", []),
    ("USV, I&I", "example2_usv.yaml", []),
    ("USV, Lyapunov", "example2_usv.yaml", ["controller.adaptation=lyapunov"]),
]


def spread_runs(path, x0, variants, d):
    """The tight run of path with the settings x0, then one run per variant (a
    list of more settings): [(its summary, its largest abs(e_j - e_j tight))]."""
    _, tight = run_cfii(CFII, path, x0 + TIGHT, d, "tight")
    out = []
    for v in variants:
        data, r = run_cfii(CFII, path, x0 + v, d, "r")
        out.append((data, e_deviation(r, tight)[0]))
    return out


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs", "accuracy.md")
    rows = ["| scenario | rtol | coef | v_scale | status | steps | Newton iterations | "
            "wall time (s) | max abs(e - e_tight) | at |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as d:
        for label, scn, extra in CASES:
            path = os.path.join(ROOT, "scenarios", scn)
            _, tight = run_cfii(CFII, path, extra + TIGHT, d, "tight")
            for rtol, coef, vs in [(r, c, v) for r in ["1e-6", "1e-7"]
                                   for c, v in [("0.1", "limit"), ("1e-3", "limit"),
                                                ("0.1", "state")]] + [(None, "0.1", "limit")]:
                if rtol is None:  # the scenario file as shipped, cfii's defaults for the rest
                    data, r = run_cfii(CFII, path, extra, d, "r")
                    rtol = f"{data['solver']['rtol']:.0e}".replace("e-0", "e-") + " (as shipped)"
                else:
                    data, r = run_cfii(CFII, path, extra + [f"solver.rtol={rtol}",
                                                            f"solver.nonlin_conv_coef={coef}",
                                                            f"solver.v_scale={vs}"], d, "r")
                dev, t, c = e_deviation(r, tight)
                s = data["solver"]
                rows.append(f"| {label} | {rtol} | {coef} | {vs} | {data['status']} | {s['steps']} | "
                            f"{s['nonlin_iters']} | {data['wall_time_s']:.3f} | {dev:.1e} | "
                            f"{c} at t = {t:g} |")
                print(rows[-1], flush=True)
        spread = ["| rtol | v_scale | saturation_restart | mean steps | median deviation | "
                  "largest deviation | runs above 1e-4 |", "|---|---|---|---|---|---|---|"]
        path = os.path.join(ROOT, "scenarios", "example1.yaml")
        res = {}
        keys = [(r, v, x) for r in ["1e-6", "1e-7"] for v in ["limit", "state"]
                for x in ["true", "false"]]
        for k in range(25):
            x0 = [f"plant.states.x11.init={0.988 + 0.001 * k:.3f}"]
            runs = spread_runs(path, x0, [[f"solver.rtol={r}", f"solver.v_scale={v}",
                                           f"solver.saturation_restart={x}"] for r, v, x in keys], d)
            for key, (data, dev) in zip(keys, runs):
                res.setdefault(key, []).append((dev, data["solver"]["steps"]))
        for (rtol, vs, sr), v in res.items():
            devs = sorted(x[0] for x in v)
            spread.append(f"| {rtol} | {vs} | {sr} | {statistics.mean(x[1] for x in v):.0f} | "
                          f"{statistics.median(devs):.1e} | {devs[-1]:.1e} | "
                          f"{sum(x > 1e-4 for x in devs)} of {len(devs)} |")
            print(spread[-1], flush=True)
        # Further from the paper's initial state, the defaults and rtol 1e-7 only.
        wide = ["| rtol | median deviation | 90th percentile | largest deviation | "
                "runs above 1e-4 |", "|---|---|---|---|---|"]
        wres = {}
        for k in range(61):
            x0 = [f"plant.states.x11.init={0.970 + 0.001 * k:.3f}"]
            runs = spread_runs(path, x0, [["solver.rtol=1e-6"], ["solver.rtol=1e-7"]], d)
            for rtol, (_, dev) in zip(["1e-6", "1e-7"], runs):
                wres.setdefault(rtol, []).append(dev)
        for rtol, devs in wres.items():
            devs.sort()
            wide.append(f"| {rtol} | {statistics.median(devs):.1e} | "
                        f"{devs[int(0.9 * len(devs))]:.1e} | {devs[-1]:.1e} | "
                        f"{sum(x > 1e-4 for x in devs)} of {len(devs)} |")
            print(wide[-1], flush=True)
    text = ("# Accuracy on the paper's scenarios\n\n"
            "Generated by `dev/accuracy.py`; atol 1e-8 and the other settings at cfii's "
            "defaults. The deviation is the largest difference of any tracking error e_j from "
            "a run at rtol 1e-11 over all output samples (\"bound failed\" is the scenario's own "
            "`expect` verdict, not a solver failure). docs/solver.md discusses it.\n\n"
            + "\n".join(rows) + "\n\n"
            "## Example 1 over 25 initial states\n\n"
            "x11(0) = 0.988, 0.989, ..., 1.012, each against its own tight run: how the "
            "deviation spreads, with v_j's tolerance relative to the input it commands "
            "(limit) or to |v_j| (state), and with and without the restarts at saturation "
            "events.\n\n"
            + "\n".join(spread) + "\n\n"
            "## Example 1 over 61 initial states\n\n"
            "x11(0) = 0.970, 0.971, ..., 1.030, each against its own tight run, with the "
            "defaults (v_scale limit, restarts, plant_tol 0.1) at rtol 1e-6 and 1e-7: "
            "further from the paper's x11(0) = 1 the start-up transient is harder "
            "(`dev/spread.py` gives the same spread for any settings).\n\n"
            + "\n".join(wide) + "\n")
    write_doc(out, text, echo=False)


if __name__ == "__main__":
    main()
