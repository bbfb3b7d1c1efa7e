#!/usr/bin/env bash
# scripts/check_bounds.py on a real run of Example 1 and on CSV files that
# break the bound, including one written by another tool; every file it
# cannot use (tests/lib.sh's bad_csv_files, a time not finite) is one line
# and exit 2, never 1.
#   tests/bounds.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
cb="$src/scripts/check_bounds.py"
"$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/e1.csv" || bad "run example1"
# The largest |e| on the window, from the CSV itself: what check_bounds.py
# must report (the model's own accuracy is the reference test's business).
largest() {
    python3 - "$dir/e1.csv" "$1" "$2" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
m = max((abs(float(r[sys.argv[2]])), float(r["t"])) for r in rows if float(r["t"]) >= float(sys.argv[3]))
print(f"{m[0]:.6g} {m[1]:g}")
PY
}
read -r e1 t1 <<<"$(largest s1.e 10)"
read -r e2 t2 <<<"$(largest s2.e 10)"
expect 0 "the paper's bound holds" python3 "$cb" "$dir/e1.csv" --signal s1.e --after 10 --max-abs 0.02
grep -q "holds: the largest is $e1 at t = $t1" "$dir/out" && ok || bad "holds message (want $e1 at $t1): $(cat "$dir/out")"
expect 1 "a tighter bound breaks" python3 "$cb" "$dir/e1.csv" --signal s2.e --after 10 --before 20 --max-abs 0.005
by=$(python3 -c "print(f'{$e2 - 0.005:.3g}')")
grep -q "broken: it reaches $e2 at t = $t2 (by $by)" "$dir/out" && ok || bad "broken message (want $e2 at $t2 by $by): $(cat "$dir/out")"
# Another tool's CSV: other column names, a bound broken once at t = 2.5.
printf 'time,err\n0,5\n1,0.01\n2,-0.015\n2.5,0.3\n3,0.001\n' >"$dir/other.csv"
expect 1 "other tool's CSV" python3 "$cb" "$dir/other.csv" --time time --signal err --after 1 --max-abs 0.02
grep -q "reaches 0.3 at time = 2.5 (by 0.28); 1 of 4 samples" "$dir/out" && ok || bad "message: $(cat "$dir/out")"
expect 0 "the same before the spike" python3 "$cb" "$dir/other.csv" --time time --signal err --after 1 --before 2 --max-abs 0.02
printf 't,e\n0,0.001\n1,nan\n' >"$dir/nan.csv"
expect 1 "NaN breaks the bound" python3 "$cb" "$dir/nan.csv" --signal e --max-abs 1
expect 2 "unknown column" python3 "$cb" "$dir/e1.csv" --signal s9.e --max-abs 1
grep -q "has no column 's9.e'" "$dir/err" && ok || bad "column message: $(cat "$dir/out")"
expect 2 "empty window" python3 "$cb" "$dir/e1.csv" --signal s1.e --after 30 --max-abs 1
expect 2 "missing file" python3 "$cb" "$dir/none.csv" --signal s1.e --max-abs 1
expect 2 "no bound given" python3 "$cb" "$dir/e1.csv" --signal s1.e
# A file it cannot use: one line, FILE: reason, exit 2 (1 is a broken bound).
while IFS=$'\t' read -r f want; do
    one_line "check_bounds: $want" "$(basename "$f")" python3 "$cb" "$f" --signal e --max-abs 1
done < <(bad_csv_files "$dir/bad")
printf 't,e\nnan,1\n1,2\n' >"$dir/nan-t.csv"
one_line "check_bounds: $dir/nan-t.csv:2: t is nan, not a time" "NaN time" \
    python3 "$cb" "$dir/nan-t.csv" --signal e --max-abs 9
printf 't,e\n0,1\n-inf,2\n' >"$dir/inf-t.csv"
one_line "check_bounds: $dir/inf-t.csv:3: t is -inf, not a time" "infinite time" \
    python3 "$cb" "$dir/inf-t.csv" --signal e --max-abs 9
one_line "check_bounds: --after and --before must be numbers" "--after nan" \
    python3 "$cb" "$dir/e1.csv" --signal s1.e --max-abs 1 --after nan
one_line "check_bounds: --after 5 is later than --before 1" "--after > --before" \
    python3 "$cb" "$dir/e1.csv" --signal s1.e --max-abs 1 --after 5 --before 1
one_line "check_bounds: --max-abs must be a number >= 0" "--max-abs nan" \
    python3 "$cb" "$dir/e1.csv" --signal s1.e --max-abs nan
# What it can use: a byte-order mark, one sample, text in another column,
# an infinite value (which breaks the bound), blank lines.
printf '\357\273\277t,e,note\n0,0.5,start\n\n1,0.25,"a, b"\n' >"$dir/bom.csv"
expect 0 "a BOM, text, a blank line" python3 "$cb" "$dir/bom.csv" --signal e --max-abs 1
grep -q "holds: the largest is 0.5 at t = 0 (2 samples)" "$dir/out" && ok || bad "bom.csv: $(cat "$dir/out")"
printf 't,e\n3,0.5\n' >"$dir/one.csv"
expect 0 "one sample" python3 "$cb" "$dir/one.csv" --signal e --max-abs 1
grep -q "holds: the largest is 0.5 at t = 3 (1 sample)$" "$dir/out" && ok || bad "one.csv: $(cat "$dir/out")"
printf 't,e\n0,0.5\n1,-inf\n' >"$dir/inf.csv"
expect 1 "an infinite value" python3 "$cb" "$dir/inf.csv" --signal e --max-abs 1
grep -q "reaches inf at t = 1 (by inf); 1 of 2 samples is above" "$dir/out" && ok || bad "inf.csv: $(cat "$dir/out")"
finish
