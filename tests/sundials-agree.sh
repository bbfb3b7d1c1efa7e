#!/usr/bin/env bash
# The same scenarios under SUNDIALS 6 and SUNDIALS 7: CFII and OTHER are cfii
# built against different SUNDIALS major versions (scripts/test.sh builds
# both, CVODE 6.4.1 and 7.1.1 from Debian's sources). Each of the paper's
# scenarios is run with both; the summaries must name the version each was
# built with, the CSVs must have the same columns and sample times, and the
# tracking errors and outputs must agree to 1e-4 (relative above 1): the
# accuracy at which cfii's default tolerances hold e against a tight
# solution (docs/accuracy.md). Prints the largest difference of each
# scenario, in those and in every other column.
#   tests/sundials-agree.sh CFII OTHER SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
other=$2
start_test "$1" "$3"
version() { "$1" --version | sed -n 's/.*(SUNDIALS \([0-9.]*\)).*/\1/p'; }
va=$(version "$cfii")
vb=$(version "$other")
echo "sundials-agree: $cfii: SUNDIALS $va; $other: SUNDIALS $vb"
[ -n "$va" ] && [ -n "$vb" ] && [ "${va%%.*}" != "${vb%%.*}" ] && ok ||
    { bad "want two SUNDIALS major versions, have '$va' and '$vb'"; finish; }
# compare DIR NAME VERSION_A VERSION_B: a.csv and a.json against b.csv and b.json.
cat >"$dir/compare.py" <<'PY'
import csv, json, math, sys
d, name, va, vb = sys.argv[1:]
for f, v in (("a", va), ("b", vb)):
    got = json.load(open(f"{d}/{f}.json"))["sundials_version"]
    if got != v:
        sys.exit(f"{name}: the summary names SUNDIALS {got}, the program {v}")
a = list(csv.reader(open(f"{d}/a.csv")))
b = list(csv.reader(open(f"{d}/b.csv")))
if a[0] != b[0] or len(a) != len(b):
    sys.exit(f"{name}: columns or rows differ ({len(a)} and {len(b)} rows)")
# The tracking errors and outputs (s1.e, s1.y, ...) to 1e-4 (relative above
# 1): the accuracy at which the defaults hold e against a tight solution.
# Inside the sliding layer v, w and the inputs move far more with the path
# of the integration; their largest difference is printed, not bounded.
worst = {True: (0.0, ""), False: (0.0, "")}
for ra, rb in zip(a[1:], b[1:]):
    if ra[0] != rb[0]:
        sys.exit(f"{name}: sample times differ: {ra[0]} and {rb[0]}")
    for col, x, y in zip(a[0], ra, rb):
        x, y = float(x), float(y)
        r = abs(x - y) / max(1.0, abs(x), abs(y))
        bounded = col.endswith((".e", ".y"))
        if math.isnan(r) or (bounded and r > 1e-4):
            sys.exit(f"{name}: {col} at t = {ra[0]}: {x} and {y}")
        if r > worst[bounded][0]:
            worst[bounded] = (r, f"{col} at t = {ra[0]}")
for bounded, what in ((True, "e and y"), (False, "the other columns")):
    r, where = worst[bounded]
    print(f"sundials-agree: {name}: {what}: largest difference {r:.3g}" + (f" ({where})" if where else ""))
PY
for s in example1 example1_nussbaum example2_usv; do
    expect 0 "$s under SUNDIALS $va" "$cfii" run "$src/scenarios/$s.yaml" -q -o "$dir/a.csv" --summary "$dir/a.json"
    expect 0 "$s under SUNDIALS $vb" "$other" run "$src/scenarios/$s.yaml" -q -o "$dir/b.csv" --summary "$dir/b.json"
    python3 "$dir/compare.py" "$dir" "$s" "$va" "$vb" && ok || bad "$s: SUNDIALS $va and $vb disagree"
done
# The comparison can fail: Example 1 at rtol 1e-4 instead of 1e-6, with the
# same SUNDIALS, is refused.
expect 0 "example1 at rtol 1e-4" "$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/b.csv" \
    --summary "$dir/b.json" --set solver.rtol=1e-4
"$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/a.csv" --summary "$dir/a.json" || bad "example1"
python3 "$dir/compare.py" "$dir" example1 "$va" "$va" >"$dir/out" 2>&1 &&
    bad "rtol 1e-4 against 1e-6 passed the comparison" ||
    if grep -q '^example1: s[0-9]*\.[ey] at t = ' "$dir/out"; then
        ok
        echo "sundials-agree: rtol 1e-4 refused: $(tail -n 1 "$dir/out")"
    else
        bad "rtol 1e-4 refused, but not for e or y: $(tail -n 3 "$dir/out")"
    fi
finish
