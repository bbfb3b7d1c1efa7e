#!/usr/bin/env bash
# Where a run's work goes (not a test): runs one scenario (default Example 1,
# cfii's defaults, CSV written) under valgrind's callgrind and prints the
# share of all executed instructions spent inside each part, inclusive of
# what it calls. Instructions are not time (a cache miss or a division costs
# more than an add), but the count is exact and the same on every machine.
# The expressions' share is their evaluation (expr_eval: the memo and
# muparser's mupEval) wherever it is called: plant rates, regressors,
# references, signals. A run with a CSV takes its output rows (signals,
# metrics, formatting) in a thread of its own, which builds a closed loop of
# its own for them; callgrind counts both threads, and both builds.
#   dev/profile.sh [SCENARIO] [--set PATH=VALUE]...
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/cfii ] || scripts/build.sh >/dev/null
command -v valgrind >/dev/null || { echo "cfii: profile.sh needs valgrind" >&2; exit 1; }
scn=${1:-scenarios/example1.yaml}
[ $# -gt 0 ] && shift
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# Both from another directory: from the top of the checkout callgrind's
# annotation splits a function between the absolute and the relative name of
# its source file.
top=$(pwd)
scn=$(realpath "$scn")
(cd "$dir" && valgrind --tool=callgrind --callgrind-out-file="$dir/cg" "$top/build/cfii" run "$scn" \
    -q -o "$dir/run.csv" "$@" 2>"$dir/log") || true
(cd "$dir" && callgrind_annotate --inclusive=yes --threshold=100 cg >annotated 2>/dev/null)
python3 - "$dir/annotated" "$scn" <<'PY'
import re, sys
text = open(sys.argv[1]).read().split("Auto-annotated source")[0]
total = int(re.search(r"([\d,]+) \(100\.0%\)\s+PROGRAM TOTALS", text).group(1).replace(",", ""))
inc = {}
for m in re.finditer(r"^\s*([\d,]+) \([\d. ]+%\)\s+(\S.*)$", text, re.M):
    name = m.group(2)
    fn = re.search(r":([A-Za-z_][\w:]*)(?: \[|\(|$)", name)
    if not fn:
        continue
    inc.setdefault(fn.group(1), int(m.group(1).replace(",", "")))
parts = [
    ("whole run", None),
    ("  loading the scenario (scn_load)", "scn_load"),
    ("  building the closed loops (cl_build, both threads)", "cl_build"),
    ("  integration (integ_run)", "integ_run"),
    ("    the Newton iterations, all in (pn_solve)", "pn_solve"),
    ("    right-hand sides asked by CVODE (rhs_fn)", "rhs_fn"),
    ("    Jacobians (cl_jac)", "cl_jac"),
    ("    Newton-matrix setups (SUNLinSolSetup)", "SUNLinSolSetup"),
    ("    linear solves (SUNLinSolSolve)", "SUNLinSolSolve"),
    ("    output rows, handed to the writer (on_output)", "on_output"),
    ("  output rows in the writer thread (writer_main)", "writer_main"),
    ("    their signals (cl_signals)", "cl_signals"),
    ("  all right-hand sides (cl_rhs)", "cl_rhs"),
    ("  expressions (expr_eval, with muparser's mupEval)", "expr_eval"),
]
print(f"{sys.argv[2]}: {total:,} instructions")
for label, fn in parts:
    v = total if fn is None else inc.get(fn)
    print(f"{label:52s} {'-' if v is None else f'{100 * v / total:5.1f} %'}")
if "expr_eval" in inc and "cl_rhs" in inc:
    print(f"expressions within the right-hand side: {100 * inc['expr_eval'] / inc['cl_rhs']:.0f} % "
          "(expr_eval is also called for the output signals)")
PY
