#!/usr/bin/env bash
# Draws the example figures of plot.py and plot-sweep.py from Example 1 into
# docs/figures/: example-panels.png (a run: errors, errors near the bound,
# inputs with their limits), sweep-heat.png (a 5 x 4 grid of gains k and
# eps: the largest |e1| after 10 s) and sweep-band.png (a Monte Carlo
# sweep, theta1 and x11(0) drawn at random, 50 runs for each of k = 5 and
# 8: median and 5-95 % of e1 and u1). The runs go to OUTDIR (default
# out/figures).
#   scripts/example-figures.sh [OUTDIR]
set -eu
cd "$(dirname "$0")/.."
out=${1:-out/figures}
cfii=${CFII:-build/cfii}
py=${CFII_PYTHON:-.venv/bin/python}
s=scenarios/example1.yaml
mkdir -p "$out" docs/figures

"$cfii" run $s -q -o "$out/example1.csv"
"$py" scripts/plot.py "$out/example1.csv" --panel s1.e,s2.e --panel s1.e,s2.e --panel s1.u,s2.u \
    --ylim 2=-0.03:0.03 --scenario $s --no-pdf -o docs/figures/example-panels.png \
    --title "Example 1: tracking errors (middle: near the bound), inputs and their limits"

"$cfii" sweep $s -d "$out/k-eps" -q --fresh \
    --grid controller.defaults.k=3,4,5,6,8 --grid controller.defaults.eps=1.25,1.5,2,3
"$py" scripts/plot-sweep.py heat "$out/k-eps" --metric s1.max_abs_e_after_settle --no-pdf \
    -o docs/figures/sweep-heat.png \
    --title "Example 1: the largest |e1| on [10, 20] s over the gains k and eps (bound 0.02)"

# Some of these runs break the bound |e1| <= 0.02 (status "bound failed",
# exit status 1): --all keeps them in the band.
"$cfii" sweep $s -d "$out/monte-carlo" -q --fresh --keep-csv --grid controller.defaults.k=5,8 \
    --random parameters.theta1=0.5:1.5 --random plant.states.x11.init=0.5:1.5 \
    --samples 50 --seed 1 || [ $? = 1 ]
"$py" scripts/plot-sweep.py band "$out/monte-carlo" --all --by controller.defaults.k \
    --signal s1.e --signal s1.e --signal s1.u --ylim 2=-0.08:0.08 --scenario $s --no-pdf \
    -o docs/figures/sweep-band.png \
    --title "Example 1, theta1 and x11(0) at random, 50 runs per k: median and 5–95 %"
