#!/usr/bin/env bash
# Benchmark of the scale scenario (not a test): the chain of
# dev/chain-scenario.py for M = 1, 2, 3, 4, 5, 7, 10, 14, 20 subsystems of
# order 4, each run R times (default 3) with cfii's defaults; prints a
# table of states, Jacobian entries and column groups, the linear solver
# auto picked, steps, the fastest whole-process wall time (CSV written) and
# the worst tracking error after 10 s, and plots the time against M into
# docs/figures/chain-scaling.png. With M = 20 it also times dense LU.
#   dev/bench-chain.sh [R]
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/cfii ] || scripts/build.sh >/dev/null
py=python3
[ -x .venv/bin/python ] && py=.venv/bin/python
"$py" - "${1:-3}" <<'PY'
import json, subprocess, sys, tempfile, time
reps = int(sys.argv[1])
d = tempfile.mkdtemp()
ms = [1, 2, 3, 4, 5, 7, 10, 14, 20]
rows = []
def timed(scn, extra=()):
    best = None
    for _ in range(reps):
        t = time.perf_counter()
        subprocess.run(["./build/cfii", "run", scn, "-q", "-o", f"{d}/r.csv", "--summary",
                        f"{d}/r.json", *extra], check=False)
        dt = time.perf_counter() - t
        best = dt if best is None else min(best, dt)
    return best, json.load(open(f"{d}/r.json"))
print("| M | states | Jacobian entries | groups | linear solver | steps | wall time (s) | max abs e after 10 s |")
print("|---|---|---|---|---|---|---|---|")
for m in ms:
    scn = f"{d}/chain{m}.yaml"
    subprocess.run(["dev/chain-scenario.py", "-m", str(m), "-o", scn], check=True)
    best, j = timed(scn)
    s = j["solver"]
    ny = s["jacobian_nonzeros"]
    states = int(subprocess.run(["./build/cfii", "check", scn], capture_output=True,
                                text=True).stdout.split(" closed-loop states")[0].split()[-1])
    e = max(v["max_abs_e_after_settle"] for v in j["subsystems"].values())
    rows.append((m, states, best))
    print(f"| {m} | {states} | {s['jacobian_nonzeros']} | {s['jacobian_groups']} | "
          f"{s['linear_solver']} | {s['steps']} | {best:.3f} | {e:.4f} |", flush=True)
dense, _ = timed(f"{d}/chain20.yaml", ["--set", "solver.linear_solver=dense"])
print(f"\nM = 20 with solver.linear_solver=dense: {dense:.2f} s")
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("(no matplotlib: no plot; scripts/setup-debian.sh makes .venv)")
    sys.exit(0)
fig, ax = plt.subplots(figsize=(5, 3.4))
ax.plot([r[0] for r in rows], [r[2] for r in rows], "o-", label="cfii defaults")
ax.plot([20], [dense], "s", label="M = 20, dense LU")
ax.set_xlabel("subsystems M (order 4 each)")
ax.set_ylabel("wall time for 20 s (s)")
ax.set_yscale("log")
ax.set_title("Chain scenario: time against size")
ax.grid(alpha=0.3)
ax.legend()
sec = ax.secondary_xaxis("top", functions=(lambda m: 26 * m, lambda n: n / 26))
sec.set_xlabel("closed-loop states")
fig.tight_layout()
fig.savefig("docs/figures/chain-scaling.png", dpi=130)
print("plot: docs/figures/chain-scaling.png")
PY
