#!/usr/bin/env bash
# Benchmark of a scenario (not a test; default Example 1): runs it N times
# (default 11) with cfii's defaults and prints the median whole-process wall
# time, the solver statistics, and the largest deviation of the tracking
# errors e_j from a tight run (rtol 1e-11).
#   scripts/bench.sh [N] [SCENARIO]
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/cfii ] || scripts/build.sh >/dev/null
python3 - "${1:-11}" "${2:-scenarios/example1.yaml}" <<'PY'
import csv, json, statistics, subprocess, sys, tempfile, time
n, scn = int(sys.argv[1]), sys.argv[2]
d = tempfile.mkdtemp()
subprocess.run(["./build/cfii", "run", scn, "-q", "-o", f"{d}/tight.csv",
                "--set", "solver.rtol=1e-11", "--set", "solver.atol=1e-13"], check=True)
t = []
for _ in range(n):
    s = time.perf_counter()
    subprocess.run(["./build/cfii", "run", scn, "-q", "-o", f"{d}/run.csv",
                    "--summary", f"{d}/run.json"], check=False)
    t.append(time.perf_counter() - s)
t.sort()
s = json.load(open(f"{d}/run.json"))["solver"]
a = list(csv.DictReader(open(f"{d}/run.csv")))
b = list(csv.DictReader(open(f"{d}/tight.csv")))
cols = [c for c in a[0] if c.endswith(".e")]
dev = max(abs(float(x[c]) - float(y[c])) for x, y in zip(a, b) for c in cols)
print(f"{scn}: {n} runs, median wall time {statistics.median(t)*1000:.1f} ms "
      f"(min {t[0]*1000:.1f}, max {t[-1]*1000:.1f})")
print(f"steps {s['steps']}, RHS evaluations {s['rhs_evals']} (+{s['rhs_evals_jacobian']} "
      f"for Jacobians), Jacobian evaluations {s['jac_evals']}, Newton iterations "
      f"{s['nonlin_iters']}, actuator-row solves {s['projections']}")
print(f"largest |e_j - e_j(rtol 1e-11)| over all samples: {dev:.2e}")
PY
