#!/usr/bin/env bash
# Runs every paper scenario and draws every figure of the paper's simulation
# section, as PNG and PDF, into one folder (default out/paper); copies them to
# docs/figures/ and regenerates docs/results.md with the figures linked.
#   scripts/reproduce-paper.sh [OUTDIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/paper}
scripts/build.sh >/dev/null
mkdir -p "$out/csv" "$out/figures" docs/figures
run() { # name scenario [--set ...]
    local name=$1 scn=$2
    shift 2
    ./build/cfii run "$scn" -q -o "$out/csv/$name.csv" --summary "$out/csv/$name.json" "$@" || {
        rc=$?
        # 1: a bound failed on a complete run, which the figures still show.
        [ "$rc" = 1 ] || { echo "cfii: $scn failed (exit $rc)" >&2; exit "$rc"; }
    }
}
run example1 scenarios/example1.yaml
run example1_nussbaum scenarios/example1_nussbaum.yaml
run usv_c1 scenarios/example2_usv.yaml --set controller.adaptation=lyapunov
run usv_c2 scenarios/example2_usv.yaml
.venv/bin/python scripts/paper_figures.py "$out/csv" "$out/figures"
cp "$out"/figures/*.png "$out"/figures/*.pdf docs/figures/
python3 scripts/results.py docs/results.md >/dev/null
echo "cfii: figures in $out/figures and docs/figures, results in docs/results.md"
