#!/usr/bin/env bash
# Benchmark of a scenario (not a test; default Example 1): runs it N times
# (default 11) with cfii's defaults and prints the median whole-process wall
# time (CSV written), the solver statistics, the split of the integration
# time (one more run with solver.timing=true), and the largest deviation of
# the tracking errors e_j from a tight run (rtol 1e-11), and the start-up: the
# median of N runs that stop at t0 + 1e-6 s, and of N /bin/true.
#   dev/bench.sh [N] [SCENARIO] [--set PATH=VALUE]...
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/cfii ] || scripts/build.sh >/dev/null
n=${1:-11}
scn=${2:-scenarios/example1.yaml}
shift $(($# < 2 ? $# : 2))
python3 - "$n" "$scn" "$@" <<'PY'
import csv, json, statistics, subprocess, sys, tempfile, time
n, scn, sets = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
d = tempfile.mkdtemp()
def run(out, extra=()):
    return subprocess.run(["./build/cfii", "run", scn, "-q", "-o", f"{d}/{out}.csv", "--summary",
                           f"{d}/{out}.json", *sets, *extra], check=False)
run("tight", ["--set", "solver.rtol=1e-11", "--set", "solver.atol=1e-13",
              "--set", "solver.max_steps=10000000"])
t = []
for _ in range(n):
    s = time.perf_counter()
    run("run")
    t.append(time.perf_counter() - s)
t.sort()
def median_wall(cmd):
    w = []
    for _ in range(n):
        s = time.perf_counter()
        subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        w.append(time.perf_counter() - s)
    return statistics.median(w)
t0 = float(list(csv.DictReader(open(f"{d}/tight.csv")))[0]["t"])
short = median_wall(["./build/cfii", "run", scn, "-q", "-o", f"{d}/short.csv", *sets, "--set",
                     f"time.end={t0 + 1e-6!r}"])
true = median_wall(["/bin/true"])
run("timed", ["--set", "solver.timing=true"])
s = json.load(open(f"{d}/run.json"))["solver"]
p = json.load(open(f"{d}/timed.json"))["solver"]
a = list(csv.DictReader(open(f"{d}/run.csv")))
b = list(csv.DictReader(open(f"{d}/tight.csv")))
cols = [c for c in a[0] if c.endswith(".e")]
dev = max(abs(float(x[c]) - float(y[c])) for x, y in zip(a, b) for c in cols)
print(f"{scn} {' '.join(sets)}: {n} runs, median wall time {statistics.median(t)*1000:.1f} ms "
      f"(min {t[0]*1000:.1f}, max {t[-1]*1000:.1f}), whole process, CSV written")
print(f"steps {s['steps']}, RHS evaluations {s['rhs_evals']} (+{s['rhs_evals_jacobian']} "
      f"for Jacobians), Jacobian evaluations {s['jac_evals']} ({s['jacobian_groups']} column "
      f"groups, {s['jacobian_nonzeros']} entries), Newton-matrix setups {s['lin_setups']}, "
      f"Newton iterations {s['nonlin_iters']}, actuator-row solves {s['projections']}, "
      f"restarts {s['restarts']}, linear solver {s['linear_solver']}")
tot = p["time_total"]
parts = [("right-hand side", p["time_rhs"]), ("Jacobian", p["time_jacobian"]),
         ("Newton matrix and factorisation", p["time_setup"]), ("linear solves", p["time_solve"]),
         ("actuator-row solves", p["time_projection"])]
rest = tot - sum(v for _, v in parts)
print(f"integration {tot*1000:.1f} ms (timed run): " +
      ", ".join(f"{k} {v*1000:.1f} ms ({100*v/tot:.0f} %)" for k, v in parts) +
      f", the rest (CVODE's own work, output rows, CSV) {rest*1000:.1f} ms ({100*rest/tot:.0f} %)")
print(f"largest |e_j - e_j(rtol 1e-11)| over all samples: {dev:.2e}")
print(f"start-up: a run to t0 + 1e-6 s {short*1000:.1f} ms (median of {n}), "
      f"of which any process (/bin/true) {true*1000:.1f} ms")
PY
