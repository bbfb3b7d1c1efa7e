#!/usr/bin/env python3
"""Regenerate everything under tests/data/ref/ with the reference ref.py.

  /path/to/python tests/reference/generate.py [--only NAME]... [--skip-rhs] [--skip-traj]

Deterministic: fixed seeds, fixed solver settings, gzip without a time stamp.
Prints how long each case took. Run from anywhere; paths are relative to the
repository root (two levels above this file).
"""

import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import ref  # noqa: E402

OUT = os.path.join(ROOT, "tests", "data", "ref")
RTOL, ATOL = 1e-10, 1e-12

# name, scenario (relative to the root), --set overrides, --every
TRAJECTORIES = [
    ("third_order", "tests/data/ref/third_order.yaml", [], 5),
    ("inertia", "tests/data/ref/inertia.yaml", [], 5),
    ("example1_bounding", "scenarios/example1.yaml", [], 5),
    ("example1_nussbaum", "scenarios/example1.yaml", ["controller.last_step=nussbaum"], 5),
    ("usv_ii", "scenarios/example2_usv.yaml", [], 10),
    ("usv_lyapunov", "scenarios/example2_usv.yaml", ["controller.adaptation=lyapunov"], 10),
]

RHS_SCENARIOS = ["tests/data/ref/rhs_n1.yaml", "tests/data/ref/rhs_n2.yaml",
                 "tests/data/ref/rhs_n3.yaml", "tests/data/ref/rhs_n4.yaml"]
COMBOS = [("ii", "bounding"), ("ii", "nussbaum"), ("lyapunov", "bounding"), ("lyapunov", "nussbaum")]
N_STATES = 5


def random_states(model, seed):
    """N_STATES (t, y) pairs: values of order 1, v inside the saturation limit
    in samples 0, 2, 4 and beyond it in 1, 3 (either sign), chihat (or X) in
    [0.5, 2] or [-2, -0.5]."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(N_STATES):
        t = float(rng.uniform(0.0, 5.0))
        y = rng.uniform(-1.0, 1.0, size=model.N)
        for s in model.subs:
            sign = 1.0 if rng.uniform() < 0.5 else -1.0
            frac = rng.uniform(0.2, 0.9) if k % 2 == 0 else rng.uniform(1.1, 2.0)
            y[s.i_v] = sign * frac * s.uM
            mag = rng.uniform(0.5, 2.0)
            y[s.i_chi] = mag if (k != 3) else -mag
        out.append((t, y))
    return out


def gen_rhs():
    lines = []
    t0 = time.time()
    ncase = 0
    for si, scen in enumerate(RHS_SCENARIOS):
        base = os.path.splitext(os.path.basename(scen))[0]
        states = None
        for adapt, last in COMBOS:
            sets = ["controller.adaptation=" + adapt, "controller.last_step=" + last]
            model = ref.build(os.path.join(ROOT, scen), sets)
            if states is None:
                states = random_states(model, 1000 + si)
            for k, (t, y) in enumerate(states):
                ydot, vals = ref.rhs_block(model, t, y)
                lines.append("case %s_%s_%s_%d" % (base, adapt, last, k))
                lines.append("scenario " + scen)
                for s in sets:
                    lines.append("set " + s)
                lines.append("t %.17g" % t)
                lines.append("y " + " ".join("%.17g" % v for v in y))
                lines.append("ydot " + " ".join("%.17g" % v for v in ydot))
                for c, v in vals:
                    lines.append("value %s %.17g" % (c, v))
                lines.append("end")
                ncase += 1
    with open(os.path.join(OUT, "rhs.txt"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print("rhs.txt: %d cases, %.1f s" % (ncase, time.time() - t0), flush=True)


def gen_traj(only):
    manifest = []
    # How many times an input enters or leaves saturation in each run: cfii
    # restarts its integration at each (its summary's solver.restarts).
    spath = os.path.join(OUT, "switches.txt")
    switches = {}
    if os.path.exists(spath):
        for line in open(spath):
            if line.strip() and not line.startswith("#"):
                k, v = line.split()
                switches[k] = int(v)
    for name, scen, sets, every in TRAJECTORIES:
        manifest.append(" ".join([name, scen] + ["--set " + s for s in sets]))
        if only and name not in only:
            continue
        t0 = time.time()
        model = ref.build(os.path.join(ROOT, scen), sets)
        cols, rows, it = ref.simulate(model, RTOL, ATOL, every)
        path = os.path.join(OUT, name + ".csv.gz")
        ref.write_csv(path, cols, rows, 12)
        switches[name] = it.nevents
        print("%s: t in [%g, %g], %d rows (every %d), %d steps, %d rhs, %d switchings, "
              "%.1f s, %d bytes" % (name, model.t0, model.t_end, len(rows), every, it.nsteps,
                                    it.nfev, it.nevents, time.time() - t0, os.path.getsize(path)),
              flush=True)
    with open(spath, "w") as fh:
        fh.write("# <case> <times an input enters or leaves saturation>\n")
        for name, _, _, _ in TRAJECTORIES:
            if name in switches:
                fh.write("%s %d\n" % (name, switches[name]))
    if not only:
        with open(os.path.join(OUT, "cases.txt"), "w") as fh:
            fh.write("\n".join(manifest) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", action="append", default=[])
    ap.add_argument("--skip-rhs", action="store_true")
    ap.add_argument("--skip-traj", action="store_true")
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    t0 = time.time()
    if not a.skip_rhs and not a.only:
        gen_rhs()
    if not a.skip_traj:
        gen_traj(a.only)
    print("total %.1f s" % (time.time() - t0))


if __name__ == "__main__":
    main()
