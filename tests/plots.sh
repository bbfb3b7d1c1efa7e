#!/usr/bin/env bash
# The plot scripts on real runs: every paper figure and the generic plot are
# written, non-empty, 1200 x 900 pixels, each with its PDF; and what
# plot.py and plot-sweep.py draw (--dump-data: each line's x and y, each heat
# map's grid) is the CSV's and summary.csv's own values, read here with
# Python's csv module and combined with its statistics module: the data
# lines, the input limits at +-uM, the expect bounds at +-max_abs over their
# windows, a sweep's metric per point, a Monte Carlo band's median and
# percentiles, the runs that did not end ok left out.
# The limits and bounds are cfii's own (cfii check --json): an expression
# (log is muparser's ln), a file with a byte-order mark, a sweep whose runs
# differ in them (warned, cfii asked at most 21 times), cfii's refusal as
# one line.
#   tests/plots.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
cfii=$(readlink -f "$cfii")
export CFII="$cfii" # the scripts ask this cfii, the one under test
py="$src/.venv/bin/python"
if [ ! -x "$py" ]; then
    bad "no $py: run scripts/setup-debian.sh"
    finish
fi
mkdir -p "$dir/csv"
"$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/csv/example1.csv" && ok || bad "example1"
"$cfii" run "$src/scenarios/example1_nussbaum.yaml" -q -o "$dir/csv/example1_nussbaum.csv"
[ -s "$dir/csv/example1_nussbaum.csv" ] && ok || bad "example1_nussbaum"
"$cfii" run "$src/scenarios/example2_usv.yaml" -q -o "$dir/csv/usv_c1.csv" --set controller.adaptation=lyapunov && ok || bad "usv c1"
"$cfii" run "$src/scenarios/example2_usv.yaml" -q -o "$dir/csv/usv_c2.csv" && ok || bad "usv c2"
"$py" "$src/scripts/paper_figures.py" "$dir/csv" "$dir/fig" >"$dir/log" 2>&1 && ok || bad "paper_figures: $(cat "$dir/log")"
"$py" "$src/scripts/plot.py" "$dir/csv/example1.csv" s1.e s2.e -o "$dir/fig/generic.png" >"$dir/log" 2>&1 && ok || bad "plot.py: $(cat "$dir/log")"

# Short runs of Example 1: one run (its first bound moved into the run,
# where it holds), a grid sweep with the runs' CSV, and a sweep of which
# two runs fail (solver.max_steps=2). The scenario's windows start at 10 s,
# after the end: cfii warns and does not check them.
ex1="$src/scenarios/example1.yaml"
short=(--set time.end=2 --set expect.0.after=1 --set expect.0.max_abs=2)
expect 0 "short run" "$cfii" run "$ex1" -q "${short[@]}" -o "$dir/csv/short.csv"
expect 0 "sweep" "$cfii" sweep "$ex1" -d "$dir/sweep" --set time.end=2 \
    --grid controller.defaults.k=4,5,6 --grid controller.defaults.eps=1.5,2 --keep-csv -q
expect 1 "sweep with failures" "$cfii" sweep "$ex1" -d "$dir/swf" --set time.end=2 \
    --grid controller.defaults.k=5,6 --grid solver.max_steps=2,50000 --keep-csv -q
plot() {
    "$py" "$src/scripts/plot.py" "$@" >"$dir/out" 2>"$dir/err" && ok || bad "plot.py $*: $(cat "$dir/err")"
}
sweep() {
    "$py" "$src/scripts/plot-sweep.py" "$@" >"$dir/out" 2>"$dir/err" && ok ||
        bad "plot-sweep.py $*: $(cat "$dir/err")"
}
plot "$dir/csv/short.csv" --panel s1.e,s2.e --panel s1.u,s2.u --panel s1.v --scenario "$ex1" \
    "${short[@]:2}" --bound s2.e=0.5@0.5:1.5 -o "$dir/fig/panels.svg" --dump-data "$dir/panels.json"
plot "$dir/csv/short.csv" s1.e s2.e --panel s1.u,s2.u --limit s1.u=80 --limit s2.u=170 \
    --bound s1.e=2@1 --xlim 0.5:1.5 -o "$dir/fig/zoom.pdf" --dump-data "$dir/zoom.json"
sweep line "$dir/sweep" --metric s1.iae --metric s2.max_abs_e -o "$dir/fig/line.png" \
    --dump-data "$dir/line.json"
sweep heat "$dir/sweep/summary.csv" --metric s2.iae -o "$dir/fig/heat.png" --dump-data "$dir/heat.json"
sweep band "$dir/sweep" --signal s1.e --signal s1.u --scenario "$ex1" -o "$dir/fig/band.png" \
    --dump-data "$dir/band.json"
grep -q "lies outside the data's t range \[0, 2\]; not drawn" "$dir/err" && ok ||
    bad "band: no word on the bounds outside the run: $(cat "$dir/err")"
sweep heat "$dir/swf" --metric s1.iae -o "$dir/fig/heat-failed.svg" --dump-data "$dir/heat-failed.json"
grep -q "left out 2 of 4 runs whose status is not ok (solver failure: 2)" "$dir/err" && ok ||
    bad "heat: failed runs not counted: $(cat "$dir/err")"
sweep band "$dir/swf" --all --signal s1.e -o "$dir/fig/band-all.svg" --dump-data "$dir/band-all.json"
grep -q "left out" "$dir/err" && bad "band --all left runs out: $(cat "$dir/err")" || ok

# The limits and bounds drawn are cfii's (cfii check --json): a scenario
# that begins with a UTF-8 byte-order mark and has an expect bound of
# log(100) (muparser's log is ln: 4.605..., not log10's 2), drawn below.
{ printf '\357\273\277'; sed 's/max_abs: 0.02}/max_abs: log(100)}/' "$ex1"; } >"$dir/bom-log.yaml"
grep -q "max_abs: log(100)}" "$dir/bom-log.yaml" && ok || bad "no log(100) in bom-log.yaml"
# cfii refuses the scenario: its message in one line, exit 2.
# refused WANT COMMAND...: exit 2, one line on stderr that matches WANT.
refused() {
    local want=$1
    shift
    "$@" >"$dir/out" 2>"$dir/err"
    local rc=$?
    [ "$rc" = 2 ] && [ "$(wc -l <"$dir/err")" = 1 ] && grep -q -- "$want" "$dir/err" && ok ||
        bad "${*:2}: exit $rc, want 2 and one line with '$want': $(head -c 600 "$dir/err")"
}
refused "^cfii plot: --set plant=5: plant must be a mapping" "$py" "$src/scripts/plot.py" \
    "$dir/csv/short.csv" s1.e --scenario "$ex1" --set plant=5 -o "$dir/x.png"
refused "^cfii plot-sweep: --set plant=5: plant must be a mapping" "$py" "$src/scripts/plot-sweep.py" \
    band "$dir/sweep" --signal s1.e --scenario "$ex1" --set plant=5 -o "$dir/x.png"
printf 'plant: {states: [}\n' >"$dir/broken.yaml"
refused "^cfii plot: $dir/broken.yaml:1:" "$py" "$src/scripts/plot.py" "$dir/csv/short.csv" s1.e \
    --scenario "$dir/broken.yaml" -o "$dir/x.png"
refused "^cfii plot: .*nosuch.yaml" "$py" "$src/scripts/plot.py" "$dir/csv/short.csv" s1.e \
    --scenario "$dir/nosuch.yaml" -o "$dir/x.png"
[ ! -e "$dir/x.png" ] && ok || bad "a figure written though the scenario was refused"
# Which cfii: $CFII; else the source tree's build/cfii (the installed one:
# tests/install.sh); else cfii on the PATH; else a message. The cfii found
# here refuses, and says which it is.
mkdir -p "$dir/tree/build" "$dir/pathbin"
cp -r "$src/scripts" "$dir/tree/scripts"
for where in pathbin tree/build; do
    printf '#!/bin/sh\necho "cfii: this is %s/cfii" >&2\nexit 3\n' "$where" >"$dir/$where/cfii.sh"
    chmod +x "$dir/$where/cfii.sh"
done
args=("$dir/csv/short.csv" s1.u --scenario "$ex1" -o "$dir/x.png")
refused "^cfii plot: --scenario needs cfii, which is neither" env -u CFII PATH=/nonexistent \
    "$py" "$dir/tree/scripts/plot.py" "${args[@]}"
refused "^cfii plot: cannot run cfii ($dir/nosuch): No such file" env CFII="$dir/nosuch" \
    "$py" "$dir/tree/scripts/plot.py" "${args[@]}"
mv "$dir/pathbin/cfii.sh" "$dir/pathbin/cfii"
refused "^cfii plot: this is pathbin/cfii$" env -u CFII PATH="$dir/pathbin" \
    "$py" "$dir/tree/scripts/plot.py" "${args[@]}"
mv "$dir/tree/build/cfii.sh" "$dir/tree/build/cfii"
refused "^cfii plot: this is tree/build/cfii$" env -u CFII PATH="$dir/pathbin" \
    "$py" "$dir/tree/scripts/plot.py" "${args[@]}"
refused "^cfii plot: this is pathbin/cfii$" env CFII="$dir/pathbin/cfii" \
    "$py" "$dir/tree/scripts/plot.py" "${args[@]}"
plot "$dir/csv/short.csv" --panel s1.e --panel s1.u,s2.u --scenario "$dir/bom-log.yaml" \
    --set expect.0.after=1 -o "$dir/fig/bom-log.svg" --dump-data "$dir/bom-log.json"

# A sweep whose limit of s1.u, 60 + 20 theta1, varies with its random
# theta1: a warning that names it (not s2.u's, which does not vary), cfii
# asked 21 times: for the lines drawn and at 20 of the 25 points.
expect 0 "sweep of the limit" "$cfii" sweep "$ex1" -d "$dir/swl" --set time.end=0.2 \
    --set 'plant.inputs.u1.limit=60+20*theta1' --random parameters.theta1=0.5:1.5 --samples 25 \
    --seed 3 --keep-csv -q
printf '#!/bin/sh\necho "$*" >>"%s"\nexec "%s" "$@"\n' "$dir/calls" "$cfii" >"$dir/counting-cfii"
chmod +x "$dir/counting-cfii"
CFII="$dir/counting-cfii" sweep band "$dir/swl" --signal s1.u --signal s2.u --scenario "$ex1" \
    -o "$dir/fig/band-limit.svg" --dump-data "$dir/band-limit.json"
grep -q "the runs drawn differ in their limits or bounds (limit of s1.u: [0-9.]* to [0-9.]*; compared at 20 of the 25 swept points drawn (at most 20 are))" "$dir/err" &&
    [ "$(wc -l <"$dir/err")" = 1 ] && ok || bad "band over a varying limit: $(cat "$dir/err")"
[ "$(wc -l <"$dir/calls")" = 21 ] && ok || bad "cfii asked $(wc -l <"$dir/calls") times, want 21"
grep -qF -- "--set time.end=0.2 --set plant.inputs.u1.limit=60+20*theta1 -- $ex1" "$dir/calls" && ok ||
    bad "the lines' cfii check: $(head -n 1 "$dir/calls")"
# --limit replaces the varying one: nothing differs (and it says how much it compared).
sweep band "$dir/swl" --signal s1.u --signal s2.u --scenario "$ex1" --limit s1.u=70 \
    -o "$dir/fig/band-hand.svg"
grep -qx "cfii plot-sweep: the runs drawn have the same limits and bounds (compared at 20 of the 25 swept points drawn (at most 20 are))" "$dir/err" &&
    ok || bad "band with --limit: $(cat "$dir/err")"
# One run (--where): nothing to compare.
theta=$(sed -n 2p "$dir/swl/summary.csv" | cut -d, -f2)
rm -f "$dir/calls"
CFII="$dir/counting-cfii" sweep band "$dir/swl" --signal s1.u --scenario "$ex1" \
    --where "parameters.theta1=$theta" -o "$dir/fig/band-one.svg"
[ ! -s "$dir/err" ] && [ "$(wc -l <"$dir/calls")" = 1 ] && ok ||
    bad "band of one run: $(cat "$dir/err"), $(wc -l <"$dir/calls") calls"

"$py" - "$dir" "$cfii" "$src" >"$dir/checks" 2>&1 <<'PY'
import csv, json, math, os, statistics, subprocess, sys
d, cfii, src = sys.argv[1:]

def check(cond, what):
    print("ok" if cond else f"FAIL: {what}")

def columns(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {n: [float(r[i]) for r in rows[1:]] for i, n in enumerate(rows[0])}

def summary(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))

def load(name):
    with open(os.path.join(d, name)) as f:
        return json.load(f)

def lines(ax):
    return {ln["gid"]: ln for ln in ax["lines"]}

def close(a, b, tol=1e-12):
    return len(a) == len(b) and all(
        (x is None and y is None) or (x is not None and y is not None
                                      and abs(x - y) <= tol * max(1.0, abs(y)))
        for x, y in zip(a, b))

# plot.py: three panels over the whole run.
run = columns(os.path.join(d, "csv", "short.csv"))
t = run["t"]
p = load("panels.json")
check(len(p["axes"]) == 3, f"panels: {len(p['axes'])} axes, want 3")
want = [["s1.e", "s2.e"], ["s1.u", "s2.u"], ["s1.v"]]
for ax, cols in zip(p["axes"], want):
    ls = lines(ax)
    check([g for g in ls if g.startswith("data:")] == [f"data:{c}" for c in cols],
          f"panel {cols}: data lines {list(ls)}")
    for c in cols:
        ln = ls.get(f"data:{c}", {"x": [], "y": []})
        check(ln["x"] == t and ln["y"] == run[c], f"panel {cols}: {c} is not the CSV's")
check(p["axes"][-1]["xlabel"] == "t (s)", f"x label {p['axes'][-1]['xlabel']!r}")
check(p["axes"][0]["xlim"] == [t[0], t[-1]], f"x range {p['axes'][0]['xlim']}")
# The limits: +-uM over the run, uM the largest |u| of a saturated input.
ls1, ls2 = lines(p["axes"][1]), lines(p["axes"][2])
for c, um in (("s1.u", 80), ("s2.u", 170)):
    check(max(abs(v) for v in run[c]) == um, f"{c} does not reach {um}")
    for s in "+-":
        ln = ls1.get(f"limit:{c}:{s}")
        check(ln is not None and ln["y"] == [float(f"{s}{um}")] * 2 and ln["x"] == [t[0], t[-1]],
              f"limit {s}{um} of {c}: {ln}")
for s in "+-":
    ln = ls2.get(f"limit:s1.v:{s}")
    check(ln is not None and ln["y"] == [float(f"{s}80")] * 2, f"limit of s1.v: {ln}")
check(not any(g.startswith("bound:") for g in list(ls1) + list(ls2)), "a bound on an input panel")
# The bounds: the scenario's first (moved by --set to |s1.e| <= 2 after 1),
# which holds, and --bound's |s2.e| <= 0.5 on [0.5, 1.5].
ls0 = lines(p["axes"][0])
inside = [abs(e) for tt, e in zip(t, run["s1.e"]) if 1 <= tt <= 2]
check(inside and max(inside) <= 2 < max(abs(e) for e in run["s1.e"]),
      "the test's bound |s1.e| <= 2 after 1 s does not hold, or holds everywhere")
for c, b, w in (("s1.e", 2.0, [1.0, t[-1]]), ("s2.e", 0.5, [0.5, 1.5])):
    for s in (1, -1):
        ln = ls0.get(f"bound:{c}:{'+' if s == 1 else '-'}")
        check(ln is not None and ln["y"] == [s * b] * 2 and ln["x"] == w, f"bound of {c}: {ln}")
with open(os.path.join(d, "fig", "panels.svg")) as f:
    check("<svg" in f.read(2000), "panels.svg is not SVG")
check(not os.path.exists(os.path.join(d, "fig", "panels.pdf")), "a PDF beside an SVG")
# --xlim: the range, limit lines cut to it, each panel's y fitted to what it shows there.
z = load("zoom.json")
check(all(ax["xlim"] == [0.5, 1.5] for ax in z["axes"]), "zoom: x range")
zl = lines(z["axes"][1])
check(zl.get("limit:s1.u:+", {}).get("x") == [0.5, 1.5], f"zoom: limit line {zl.get('limit:s1.u:+')}")
shown = [v for c in ("s1.e", "s2.e") for tt, v in zip(t, run[c]) if 0.5 <= tt <= 1.5] + [2, -2]
lo, hi = z["axes"][0]["ylim"]
check(lo <= min(shown) and hi >= max(shown) and hi - lo < 1.2 * (max(shown) - min(shown)),
      f"zoom: y range {lo, hi} for the values {min(shown), max(shown)}")
with open(os.path.join(d, "fig", "zoom.pdf"), "rb") as f:
    check(f.read(5) == b"%PDF-", "zoom.pdf is not PDF")

# log(100) is ln 100; the byte-order mark does not hide the limits.
ls = lines(load("bom-log.json")["axes"][0])
check(ls.get("bound:s1.e:+", {}).get("y") == [math.log(100)] * 2
      and ls.get("bound:s1.e:-", {}).get("y") == [-math.log(100)] * 2,
      f"log(100): {ls.get('bound:s1.e:+')}")
ls = lines(load("bom-log.json")["axes"][1])
check(all(ls.get(f"limit:{c}:{s}", {}).get("y") == [v, v] for c, um in (("s1.u", 80.0), ("s2.u", 170.0))
          for s, v in (("+", um), ("-", -um))), f"the BOM scenario's limits: {sorted(ls)}")
# A sweep's limit varying with theta1: the lines drawn are the scenario's
# with the sweep's --set (theta1 = 1: 80).
ls = lines(load("band-limit.json")["axes"][0])
check(ls.get("limit:s1.u:+", {}).get("y") == [80.0, 80.0], f"band's limit: {ls.get('limit:s1.u:+')}")

# plot-sweep.py line: per eps, the metric against k, each point its run's.
rows = summary(os.path.join(d, "sweep", "summary.csv"))
ks, epss = ["4", "5", "6"], ["1.5", "2"]
val = {(r["controller.defaults.k"], r["controller.defaults.eps"]): r for r in rows}
check(len(rows) == 6 and set(val) == {(k, e) for k in ks for e in epss}, "sweep: not 6 runs")
ln = load("line.json")
check(len(ln["axes"]) == 2, "line: not 2 panels")
for ax, m in zip(ln["axes"], ("s1.iae", "s2.max_abs_e")):
    ls = lines(ax)
    check(sorted(ls) == sorted(f"{m}|{e}" for e in epss), f"line {m}: lines {list(ls)}")
    for e in epss:
        l1 = ls.get(f"{m}|{e}", {})
        check(l1.get("x") == [4.0, 5.0, 6.0] and l1.get("y") == [float(val[k, e][m]) for k in ks],
              f"line {m}, eps {e}: {l1}")
    check(ax["ylabel"] == m, f"line: y label {ax['ylabel']}")
check(ln["axes"][-1]["xlabel"] == "controller.defaults.k", "line: x label")
# heat: the grid, rows eps, columns k.
h = load("heat.json")["axes"][0]["grids"]
check(len(h) == 1 and h[0]["x"] == ks and h[0]["y"] == epss
      and h[0]["z"] == [[float(val[k, e]["s2.iae"]) for k in ks] for e in epss], f"heat: {h}")
# band: median and 5-95 % of the six runs' CSV at every sample time, the limit +-80.
runs = [columns(os.path.join(d, "sweep", "runs", r["run"] + ".csv")) for r in rows]
b = load("band.json")
check(sorted(b["runs"]["all"]) == sorted(r["run"] for r in rows), f"band: runs {b['runs']}")
for ax, sig in zip(b["axes"], ("s1.e", "s1.u")):
    ls = lines(ax)
    per_t = list(zip(*(r[sig] for r in runs)))
    q = [statistics.quantiles(v, n=20, method="inclusive") for v in per_t]
    for gid, want in ((f"median:{sig}", [statistics.median(v) for v in per_t]),
                      (f"p5:{sig}", [x[0] for x in q]), (f"p95:{sig}", [x[18] for x in q])):
        got = ls.get(gid, {})
        check(got.get("x") == runs[0]["t"] and close(got.get("y", []), want), f"band: {gid}")
    check(not any(g.startswith("bound:") for g in ls), "band: a bound outside the run drawn")
bl = lines(b["axes"][1])
check(all(bl.get(f"limit:s1.u:{s}", {}).get("y") == [v, v] for s, v in (("+", 80.0), ("-", -80.0))),
      "band: the limit of s1.u")
# The failed runs: their cells without a value, the others' their runs';
# with --all, every run in the band, the partial CSVs too.
rows = summary(os.path.join(d, "swf", "summary.csv"))
st = {(r["controller.defaults.k"], r["solver.max_steps"]): r for r in rows}
check(sorted(r["status"] for r in rows) == ["ok", "ok", "solver failure", "solver failure"]
      and all(r["status"] == "ok" for (_, m), r in st.items() if m == "50000"),
      f"swf: statuses {[r['status'] for r in rows]}")
h = load("heat-failed.json")["axes"][0]["grids"][0]
check(h["x"] == ["5", "6"] and h["y"] == ["2", "50000"]
      and h["z"] == [[None, None], [float(st[k, "50000"]["s1.iae"]) for k in ("5", "6")]],
      f"heat of the failed sweep: {h}")
b = load("band-all.json")
check(sorted(b["runs"]["all"]) == ["r0000", "r0001", "r0002", "r0003"], f"band --all: {b['runs']}")
PY
while IFS= read -r line; do
    case $line in
    ok) ok ;;
    *) bad "${line#FAIL: }" ;;
    esac
done <"$dir/checks"
grep -q "^ok$" "$dir/checks" || bad "the checks did not run"

for name in fig2 fig3 fig4 fig5 fig6 usv_path generic line heat band; do
    png="$dir/fig/$name.png"
    size=$("$py" - "$png" <<'PY'
import struct, sys
with open(sys.argv[1], "rb") as f:
    head = f.read(24)
assert head[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
print("%dx%d" % struct.unpack(">II", head[16:24]))
PY
)
    [ "$size" = 1200x900 ] && ok || bad "$name.png: size '$size'"
    [ "$(stat -c %s "$png" 2>/dev/null || echo 0)" -gt 20000 ] && ok || bad "$name.png is (nearly) empty"
    [ -s "$dir/fig/$name.pdf" ] && ok || bad "$name.pdf missing"
done
# Clear errors, not tracebacks: a missing column, a metric that is not one,
# a band without the runs' CSV, an output format that is not known.
"$py" "$src/scripts/plot.py" "$dir/csv/example1.csv" nosuch -o "$dir/x.png" 2>"$dir/err"
[ $? != 0 ] && grep -q "has no column 'nosuch'" "$dir/err" && ok || bad "missing column: $(cat "$dir/err")"
"$py" "$src/scripts/plot.py" "$dir/csv/example1.csv" s1.e -o "$dir/x.jpg" 2>"$dir/err"
[ $? != 0 ] && grep -q "extension chooses its format" "$dir/err" && ok || bad ".jpg: $(cat "$dir/err")"
"$py" "$src/scripts/plot-sweep.py" heat "$dir/sweep" --metric nosuch -o "$dir/x.png" 2>"$dir/err"
[ $? != 0 ] && grep -q "not a metric of" "$dir/err" && ok || bad "no metric: $(cat "$dir/err")"
mkdir "$dir/nocsv" && cp "$dir/sweep/summary.csv" "$dir/nocsv/"
"$py" "$src/scripts/plot-sweep.py" band "$dir/nocsv" --signal s1.e 2>"$dir/err"
[ $? != 0 ] && grep -q "keep-csv" "$dir/err" && ok || bad "band without CSV: $(cat "$dir/err")"

# A file a script cannot use is one line, FILE: reason, and exit 2, before
# anything is drawn: plot.py on each of tests/lib.sh's bad_csv_files,
# plot-sweep.py on a damaged summary.csv, run CSV or sweep.def.
while IFS=$'\t' read -r f want; do
    one_line "cfii plot: $want" "plot.py $(basename "$f")" "$py" "$src/scripts/plot.py" "$f" e -o "$dir/x.png"
done < <(bad_csv_files "$dir/bad")
printf 't,e\n3,1\n' >"$dir/one.csv"
one_line "cfii plot: $dir/one.csv: one sample (t = 3): a plot needs two or more" "one sample" \
    "$py" "$src/scripts/plot.py" "$dir/one.csv" e -o "$dir/x.png"
printf 't,e\n3,1\n3,2\n' >"$dir/same.csv"
one_line "cfii plot: $dir/same.csv: t is 3 in every sample: no range to draw over" "one time" \
    "$py" "$src/scripts/plot.py" "$dir/same.csv" e -o "$dir/x.png"
printf 't,e\nnan,1\ninf,2\n' >"$dir/nan-t.csv"
one_line "cfii plot: $dir/nan-t.csv: t has no finite value" "no finite time" \
    "$py" "$src/scripts/plot.py" "$dir/nan-t.csv" e -o "$dir/x.png"
printf 't,e\n0,1\n1,one\n' >"$dir/text-e.csv"
one_line "cfii plot: $dir/text-e.csv:3: e: 'one' is not a number" "text in a column drawn" \
    "$py" "$src/scripts/plot.py" "$dir/text-e.csv" e -o "$dir/x.png"
# Sizes: 10 dpi and more, 1 to 200 in a side, at most 16384 pixels a side
# (also for the default size of many panels).
for o in "--size 100000x100000|--size 100000x100000: each side from 1 to 200 inches" \
    "--size 0.1x5|--size 0.1x5: each side from 1 to 200 inches" \
    "--size=-8x6|--size -8x6: each side from 1 to 200 inches" \
    "--dpi 0|--dpi 0: at least 10" "--dpi -150|--dpi -150: at least 10" "--dpi nan|--dpi nan: at least 10" \
    "--dpi inf|--dpi inf: at least 10" "--dpi 1e9|--dpi 1e+09: 8000000000 x 6000000000 pixels" \
    "--size 100x100 --dpi 300|--size 100x100: 30000 x 30000 pixels at --dpi 300, more than 16384 a side"; do
    # shellcheck disable=SC2086
    one_line "cfii plot: ${o#*|}" "${o%%|*}" "$py" "$src/scripts/plot.py" "$dir/csv/short.csv" s1.e \
        -o "$dir/x.png" ${o%%|*}
done
panels=()
for i in $(seq 60); do panels+=(--panel s1.e); done
one_line "cfii plot: 60 panels make the figure 120 in high: 1200 x 18000 pixels" "60 panels" \
    "$py" "$src/scripts/plot.py" "$dir/csv/short.csv" "${panels[@]}" -o "$dir/x.png"
# Outputs that cannot be written.
one_line "cfii plot: $dir/csv/short.csv/x.png: cannot write: $dir/csv/short.csv is not a folder" \
    "-o under a file" "$py" "$src/scripts/plot.py" "$dir/csv/short.csv" s1.e -o "$dir/csv/short.csv/x.png"
one_line "cfii plot: $dir/csv: cannot write: Is a directory" "--dump-data a folder" \
    "$py" "$src/scripts/plot.py" "$dir/csv/short.csv" s1.e -o "$dir/x.svg" --dump-data "$dir/csv"
[ ! -e "$dir/x.png" ] && ok || bad "a figure written by a refused plot"
# A column named like TeX, a title with $: drawn as written.
printf 't,$\\foo$\n0,1\n1,2\n' >"$dir/tex.csv"
expect 0 "a column named \$\\foo\$" "$py" "$src/scripts/plot.py" "$dir/tex.csv" '$\foo$' --title '$\bar$' \
    -o "$dir/tex.svg" --dump-data "$dir/tex.json"
grep -q '"label": "\$\\\\foo\$"' "$dir/tex.json" && ok || bad "tex.json: $(head -c 300 "$dir/tex.json")"

# plot-sweep.py: summary.csv damaged (a copy of the sweep, 6 runs).
cp -r "$dir/sweep" "$dir/swd"
sum="$dir/swd/summary.csv"
cp "$sum" "$dir/summary.good"
sweep_refused() {
    one_line "cfii plot-sweep: $1" "plot-sweep.py: $1" "$py" "$src/scripts/plot-sweep.py" "${@:2}" -o "$dir/x.png"
}
{ head -n 2 "$dir/summary.good"; sed -n 3p "$dir/summary.good" | cut -d, -f1-5; } >"$sum"
sweep_refused "$sum:3: 5 fields, the header has $(head -n 1 "$sum" | tr , '\n' | wc -l)" line "$dir/swd" --metric s1.iae
{ cat "$dir/summary.good"; printf 'r9,caf\351\n'; } >"$sum"
sweep_refused "$sum:8: not UTF-8 text (byte 0xe9 at column 7)" heat "$dir/swd" --metric s1.iae
head -n 1 "$dir/summary.good" >"$sum"
sweep_refused "$sum: a header but no runs" heat "$dir/swd" --metric s1.iae
: >"$sum"
sweep_refused "$sum: empty, not a sweep's summary.csv" heat "$dir/swd" --metric s1.iae
printf '\0\0\0\n' >"$sum"
sweep_refused "$sum:1: a NUL byte: not a text file" line "$dir/swd" --metric s1.iae
rm "$sum" && mkdir "$sum"
sweep_refused "$sum: Is a directory" line "$dir/swd" --metric s1.iae
rmdir "$sum" && cp "$dir/summary.good" "$sum"
# A metric or an empty value that no log scale can colour.
awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "s1.iae") c = i } NR > 1 { $c = "" } 1' \
    "$dir/summary.good" >"$sum"
sweep_refused "--log: s1.iae has no finite value to colour" heat "$dir/swd" --metric s1.iae --log
cp "$dir/summary.good" "$sum"
# A run's CSV damaged (band): each of some bad_csv_files as r0000.csv.
while IFS=$'\t' read -r f want; do
    case $f in */short-row.csv | */nul.csv | */latin1.csv | */text.csv | */folder.csv) ;; *) continue ;; esac
    rm -rf "$dir/swd/runs/r0000.csv"
    cp -r "$f" "$dir/swd/runs/r0000.csv"
    sweep_refused "${want/$f/$dir/swd/runs/r0000.csv}" band "$dir/swd" --signal e
done < <(bad_csv_files "$dir/bad")
rm -rf "$dir/swd/runs/r0000.csv"
printf 't,s1.e\n0,1\n1,2\n0.5,3\n' >"$dir/swd/runs/r0000.csv"
sweep_refused "$dir/swd/runs/r0000.csv:4: t goes back (1, then 0.5)" band "$dir/swd" --signal s1.e
for r in "$dir"/swd/runs/*.csv; do printf 't,s1.e\n0,1\n' >"$r"; done
sweep_refused "$dir/swd/runs/r0000.csv: one sample (t = 0): a plot needs two or more" band "$dir/swd" --signal s1.e
printf 'set=caf\351\n' >>"$dir/swd/sweep.def"
sweep_refused "$dir/swd/sweep.def: not UTF-8 text" band "$dir/swd" --signal s1.e --scenario "$ex1"
finish
