#!/usr/bin/env bash
# Benchmark of sweeps (not a test): a 200-run grid over Example 1 (k in 10
# values, eps in 10, gamma in 2), run with --jobs 1 and with --jobs 2; prints
# the wall time, runs per second and the speed-up.
#   dev/bench-sweep.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -gt 0 ] || { [ -x build/cfii ] || scripts/build.sh >/dev/null; set -- build/cfii; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
grid=(--grid controller.defaults.k=4,4.5,5,5.5,6,6.5,7,7.5,8,8.5
      --grid controller.defaults.eps=1.5,1.6,1.7,1.8,1.9,2,2.1,2.2,2.3,2.4
      --grid controller.defaults.gamma=2,3)
declare -A wall
for cfii in "$@"; do
echo "$cfii:"
for jobs in 1 2; do
    rm -rf "$dir/j$jobs"
    s=$(date +%s.%N)
    "$cfii" sweep scenarios/example1.yaml -d "$dir/j$jobs" "${grid[@]}" --jobs "$jobs" -q || true
    e=$(date +%s.%N)
    wall[$jobs]=$(python3 -c "print($e - $s)")
    ok=$(grep -c ',ok,' "$dir/j$jobs/summary.csv")
    python3 -c "print(f'--jobs $jobs: 200 runs ($ok ok) in {${wall[$jobs]}:.2f} s, {200 / ${wall[$jobs]}:.1f} runs per second')"
done
python3 -c "print(f'speed-up with 2 jobs: {${wall[1]} / ${wall[2]}:.2f}')"
done
