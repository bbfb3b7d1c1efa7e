#!/usr/bin/env bash
# The summary's metrics against a second computation from the CSV alone
# (tests/check_metrics.py, written from docs/metrics.md): every shipped
# scenario (as shipped and with 17 digits), the reference cases of
# tests/data/ref/cases.txt (at the defaults and at rtol 1e-10), runs that stop
# short (solver failures, a sample not finite, SIGTERM while the CSV goes to a
# FIFO), settle times and expect windows between samples, before the start,
# on and after the end, a start other than 0, other precisions, inputs
# saturated most of the run; then summaries altered by hand (a metric off by
# 1e-6, formulas changed: no 0.5, the left-endpoint rule, the whole run's
# maximum, another denominator, another column, another endpoint rule for the
# time saturated, `at` not the first) that the check must refuse.
#   tests/metrics.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
cm="$src/tests/check_metrics.py"
export CFII=$cfii
comparisons=0
# metrics WANT_EXIT NAME SCENARIO [--set P=V]...: runs it into $dir/NAME.csv
# (or NAME.csv.partial) and NAME.json, then the check, which must agree.
metrics() {
    local want=$1 name=$2 scn=$3
    shift 3
    local sets=()
    while [ $# -gt 0 ]; do sets+=(--set "$2"); shift 2; done
    "$cfii" run "$scn" -q -o "$dir/$name.csv" --summary "$dir/$name.json" "${sets[@]}" 2>"$dir/err"
    local rc=$?
    [[ " $want " == *" $rc "* ]] && ok || bad "$name: cfii exit $rc, want $want: $(head -c 300 "$dir/err")"
    local csv=$dir/$name.csv
    [ -e "$csv" ] || csv=$dir/$name.csv.partial
    agree "$name" "$csv" "$dir/$name.json"
}
# agree NAME CSV JSON [options]: the check exits 0.
agree() {
    local name=$1 csv=$2 json=$3
    shift 3
    python3 "$cm" "$csv" "$json" "$@" >"$dir/out" 2>&1
    local rc=$?
    if [ "$rc" = 0 ]; then
        ok
        comparisons=$((comparisons + $(sed -n 's/.*: \([0-9]*\) comparisons agree.*/\1/p' "$dir/out")))
    else
        bad "$name: check_metrics exit $rc: $(head -c 1500 "$dir/out")"
    fi
}
# disagree NAME CSV JSON: the check exits 1, naming a mismatch.
disagree() {
    python3 "$cm" "$2" "$3" >"$dir/out" 2>&1
    local rc=$?
    [ "$rc" = 1 ] && grep -q '^MISMATCH' "$dir/out" && ok || bad "$1: not caught: exit $rc: $(head -c 600 "$dir/out")"
}

# Every shipped scenario, as shipped and with every digit of the doubles.
for s in "$src"/scenarios/*.yaml; do
    n=$(basename "$s" .yaml)
    metrics "0 1" "$n" "$s"
    metrics "0 1" "$n-p17" "$s" -s output.precision=17
done

# The reference cases (tests/check_reference.c): their scenarios and
# overrides, at cfii's defaults and at the tight tolerances it uses.
while read -r case scn rest; do
    [ -z "$case" ] || [ "${case:0:1}" = "#" ] && continue
    read -r -a words <<<"$rest"
    sets=()
    for w in "${words[@]}"; do [ "$w" = --set ] || sets+=(-s "$w"); done
    metrics "0 1" "ref-$case" "$src/$scn" "${sets[@]}"
    metrics "0 1" "ref-$case-tight" "$src/$scn" "${sets[@]}" -s solver.rtol=1e-10 -s solver.atol=1e-12
done <"$src/tests/data/ref/cases.txt"

e1=$src/scenarios/example1.yaml
# Runs that stop short: the summary's metrics are those of the samples
# written (docs/metrics.md, "The samples"), in NAME.partial.
metrics 4 fail-first "$e1" -s solver.max_steps=2
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['status'] == 'solver failure' and d['rows'] == 1" \
    "$dir/fail-first.json" && [ -e "$dir/fail-first.csv.partial" ] && ok || bad "a solver failure at the first step: $(cat "$dir/err")"
metrics 4 fail-first-settle0 "$e1" -s solver.max_steps=2 -s output.settle=0
metrics "0 4" fail-later "$e1" -s solver.max_steps=80
metrics 4 blowup "$src/tests/data/blowup.yaml"
metrics 4 blowup-p17 "$src/tests/data/blowup.yaml" -s output.precision=17 -s output.settle=0.1
metrics 4 nan-at-row "$src/tests/data/nan-at-row.yaml" -s output.settle=1
[ "$(tail -n 1 "$dir/nan-at-row.csv.partial" | cut -d, -f1)" = 1.49 ] && ok || bad "nan-at-row: the CSV should end at 1.49"
# Inputs saturated long: Example 1 with a limit of 5 (saturated to the end of
# a run that fails), and a ramp that a limit of 1 cannot follow, ending off
# the grid (a last step of 0.005, saturated).
metrics "0 4" limit5 "$e1" -s plant.inputs.u1.limit=5 -s plant.inputs.u2.limit=5 -s output.settle=1
cat >"$dir/ramp.yaml" <<'EOF'
plant:
  states:
    x1: {init: 0, rate: "u"}
  inputs:
    u: {limit: 1}
controller:
  subsystems:
    - name: s1
      input: u
      yr: "2*t"
      yr_dot: "2"
      channels:
        - state: x1
time: {end: 5.005, step: 0.01}
expect:
  - {signal: s1.u, max_abs: 1}
  - {signal: s1.v, after: 4, max_abs: 30}
EOF
metrics "0 1" ramp "$dir/ramp.yaml"
metrics "0 1" ramp-p17 "$dir/ramp.yaml" -s output.precision=17
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['subsystems']['s1']['time_saturated'] > 3" \
    "$dir/ramp.json" && ok || bad "ramp: the input should be saturated more than 3 s"

# SIGTERM while the CSV goes into a FIFO: the reader sends it after 300 rows
# and reads on to the end; the summary must describe the rows it got.
mkfifo "$dir/fifo"
term_run() {
    local name=$1
    shift
    python3 - "$dir/fifo" "$dir/$name.csv" "$cfii" run "$e1" -q -o "$dir/fifo" --summary "$dir/$name.json" \
        --set time.end=1000 "$@" <<'PY' 2>"$dir/err"
import os, select, signal, subprocess, sys
fifo, out, cmd = sys.argv[1], sys.argv[2], sys.argv[3:]
fd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # a reader before cfii opens it
p = subprocess.Popen(cmd)
data, sent, opened = b"", False, False
while True:
    ready, _, _ = select.select([fd], [], [], 0.05)
    if not ready:
        if not opened and p.poll() is not None:
            break  # cfii ended without opening the FIFO
        continue
    try:
        chunk = os.read(fd, 65536)
    except BlockingIOError:
        continue
    if not chunk:
        break  # the writer has closed it
    opened = True
    data += chunk
    if not sent and data.count(b"\n") >= 301:
        p.send_signal(signal.SIGTERM)
        sent = True
open(out, "wb").write(data)
sys.exit(p.wait())
PY
    local rc=$?
    [ "$rc" = 143 ] && ok || bad "$name: exit $rc, want 143: $(head -c 300 "$dir/err")"
    python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['status'] == 'interrupted', d['status']" \
        "$dir/$name.json" && ok || bad "$name: not an interrupted run's summary"
    agree "$name" "$dir/$name.csv" "$dir/$name.json"
}
term_run term
term_run term-settle --set output.settle=1 --set output.precision=17

# The settle time between two samples, before the start, on the end (a
# maximum but no RMS) and after it (neither); a start other than 0, whose
# middle (7) is the default settle time; other precisions.
for p in 10 17; do
    metrics 0 "settle-between-$p" "$e1" -s output.settle=10.005 -s output.precision=$p
    metrics 0 "settle-before-$p" "$e1" -s output.settle=-5 -s output.precision=$p
    metrics 0 "settle-end-$p" "$e1" -s output.settle=20 -s output.precision=$p
    metrics 0 "settle-after-$p" "$e1" -s output.settle=25 -s output.precision=$p
    metrics "0 1" "start2-$p" "$e1" -s time.start=2 -s time.end=12 -s output.precision=$p
done
python3 -c "
import json, sys
d = json.load(open(sys.argv[1] + '/start2-10.json'))
assert d['settle_time'] == 7, d['settle_time']
d = json.load(open(sys.argv[1] + '/settle-before-10.json'))
assert d['settle_time'] == 0, d['settle_time']
s = d['subsystems']['s1']
assert s['max_abs_e_after_settle'] == s['max_abs_e'], s
d = json.load(open(sys.argv[1] + '/settle-end-10.json'))
s = d['subsystems']['s1']
assert s['max_abs_e_after_settle'] is not None and s['rms_e_after_settle'] is None, s
d = json.load(open(sys.argv[1] + '/settle-after-10.json'))
s = d['subsystems']['s1']
assert s['max_abs_e_after_settle'] is None and s['rms_e_after_settle'] is None, s" "$dir" && ok ||
    bad "settle times: the default middle, the start, the end and after it"
# t printed with more digits than the rest (13 at 1e9), a step that does not
# divide the run (a last step of 0.01).
metrics 0 big-t "$e1" -s time.start=1e9 -s time.end=1000000002 -s 'expect=[]'
metrics 0 step003 "$e1" -s time.step=0.03 -s time.end=1 -s output.precision=17 -s output.settle=0.5
for p in 1 4 6 12; do
    metrics 0 "precision-$p" "$e1" -s output.precision=$p -s output.settle=10.005
done
# Expect windows: starting and ending between samples, holding no sample,
# outside the run, reaching past its end, of one sample, of an input held at
# its limit (the maximum reached first at 0.01 and many times after).
windows='expect=[{signal: s1.e, after: 10.0049, before: 10.0151, max_abs: 0.001},
  {signal: s2.e, after: 3.333, before: 7.777, max_abs: 1},
  {signal: s1.e, after: 10.001, before: 10.009, max_abs: 1},
  {signal: s1.e, after: 25, max_abs: 1}, {signal: s1.u, after: -5, before: -1, max_abs: 1},
  {signal: s2.u, max_abs: 170}, {signal: s1.u, max_abs: 80},
  {signal: s1.e, after: 19.995, before: 30, max_abs: 1}, {signal: x11, before: 0, max_abs: 1},
  {signal: s2.y, after: 1, before: 2, max_abs: 0.5}]'
for p in 10 17; do
    metrics 1 "windows-$p" "$e1" -s "$windows" -s output.precision=$p
done
metrics 1 windows-start2 "$e1" -s "${windows/before: 0/before: 2}" -s time.start=2 -s time.end=12.005

# What the check refuses to use: exit 2, one line.
"$cfii" run "$e1" -q -o "$dir/cols.csv" --summary "$dir/cols.json" --set 'output.columns=[t, s1.*]' --set 'expect=[]'
python3 "$cm" "$dir/cols.csv" "$dir/cols.json" >"$dir/out" 2>"$dir/err"
[ $? = 2 ] && grep -q "no column 's2.e'" "$dir/err" && ok || bad "a CSV without a subsystem's columns: $(cat "$dir/err")"
head -n 1 "$dir/example1.csv" >"$dir/header.csv"
python3 "$cm" "$dir/header.csv" "$dir/example1.json" >"$dir/out" 2>"$dir/err"
[ $? = 2 ] && [ "$(wc -l <"$dir/err")" = 1 ] && ok || bad "a CSV without samples: $(cat "$dir/err")"
python3 "$cm" "$dir/example1.csv" "$dir/example1.csv" >"$dir/out" 2>"$dir/err"
[ $? = 2 ] && [ "$(wc -l <"$dir/err")" = 1 ] && ok || bad "a CSV as the summary: $(cat "$dir/err")"
python3 "$cm" "$dir/example1.csv" "$dir/chain3.json" >"$dir/out" 2>"$dir/err"
[ $? = 1 ] && grep -q '^MISMATCH' "$dir/out" && ok || bad "another run's summary: $(cat "$dir/err" "$dir/out")"

# Summaries altered by hand must be refused: each alteration is a copy of a
# summary that agrees, with one value replaced (printed as cfii prints, 10
# digits), the CSV unchanged, and the check must name the value altered.
# perturb.py makes them and runs the check on each in one process (the CSV
# read once), after the unaltered summary (which must agree); an alteration
# that happens to give the same value on this run (within 1e-9) is left out.
# It prints each one the check lets through, and how many it refused.
cat >"$dir/perturb.py" <<'PY'
import contextlib, csv, io, json, math, os, subprocess, sys
tests, cfii, csvf, jsonf, outdir = sys.argv[1:6]
sys.path.insert(0, tests)
import check_metrics
rows = list(csv.reader(open(csvf)))
col = {n: i for i, n in enumerate(rows[0])}
data = [[float(x) for x in r] for r in rows[1:]]
t = [r[0] for r in data]
N = len(t) - 1
d = json.load(open(jsonf))
ts = d["settle_time"]
os.makedirs(outdir, exist_ok=True)
chk = os.path.join(outdir, "check.json")
cmd = [cfii, "check", d["scenario"], "--json", chk, "-q"]
for o in d["overrides"]:
    cmd += ["--set", o]
subprocess.run(cmd, check=True)
def c(name): return [r[col[name]] for r in data]
def trap(f, K=0): return math.fsum((t[k + 1] - t[k]) * (f[k] + f[k + 1]) / 2 for k in range(K, N))
def left(f): return math.fsum((t[k + 1] - t[k]) * f[k] for k in range(N))
K = next((k for k in range(N + 1) if t[k] >= ts), N + 1)
tried = caught = 0
def check(f):
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        try:
            rc = check_metrics.main([csvf, f, "--check", chk])
        except check_metrics.Unusable as e:
            print(e)
            rc = 2
    return rc, out.getvalue()
def emit(what, path, value):
    global tried, caught
    dd = json.loads(json.dumps(d))
    node = dd
    for p in path[:-1]:
        node = node[p]
    old = node[path[-1]]
    if isinstance(old, (int, float)) and not isinstance(old, bool) and isinstance(value, (int, float)) \
            and not isinstance(value, bool):
        value = float(f"{value:.10g}")
        if abs(value - old) <= 1e-9 * max(abs(old), 1e-300):
            if os.environ.get("PERTURB_VERBOSE"):
                print(f"the same on this run: {what}")
            return  # the same on this run
    elif value == old:
        return
    node[path[-1]] = value
    tried += 1
    f = os.path.join(outdir, f"p{tried:03d}.json")
    with open(f, "w") as o:
        json.dump(dd, o)
    rc, out = check(f)
    if rc == 1 and f" {path[-1]}: cfii " in out:
        caught += 1
    else:
        print(f"not caught: {what} ({old} -> {value}): exit {rc}: {out.strip()[:300]}")
# The control: the same summary rewritten by Python agrees.
f = os.path.join(outdir, "same.json")
with open(f, "w") as o:
    json.dump(d, o)
rc, out = check(f)
if rc != 0:
    sys.exit(f"the unaltered summary does not agree: exit {rc}: {out}")
for S, m in d["subsystems"].items():
    e, y, yr, v, u = c(S + ".e"), c(S + ".y"), c(S + ".yr"), c(S + ".v"), c(S + ".u")
    uM = max(abs(x) for x in u)  # the limit, if this run reaches it
    for name, val in m.items():
        if val is None:
            emit(f"{S}.{name} a value where none", ("subsystems", S, name), 0.0)
            continue
        emit(f"{S}.{name} no value", ("subsystems", S, name), None)
        for r in (1e-6, -1e-6):
            emit(f"{S}.{name} x (1 {r:+g})", ("subsystems", S, name), val * (1 + r))
    a = lambda name: ("subsystems", S, name)
    ae, e2, u2 = [abs(x) for x in e], [x * x for x in e], [x * x for x in u]
    emit(f"{S}.iae without the 0.5", a("iae"), 2 * trap(ae))
    emit(f"{S}.iae left endpoint", a("iae"), left(ae))
    emit(f"{S}.iae of y", a("iae"), trap([abs(x) for x in y]))
    emit(f"{S}.iae of yr", a("iae"), trap([abs(x) for x in yr]))
    emit(f"{S}.ise left endpoint", a("ise"), left(e2))
    emit(f"{S}.ise of |e|", a("ise"), trap(ae))
    emit(f"{S}.control_energy left endpoint", a("control_energy"), left(u2))
    emit(f"{S}.control_energy of v", a("control_energy"), trap([x * x for x in v]))
    emit(f"{S}.control_energy without the 0.5", a("control_energy"), 2 * trap(u2))
    emit(f"{S}.max_abs_e of y", a("max_abs_e"), max(abs(x) for x in y))
    if m["max_abs_e_after_settle"] is not None:
        emit(f"{S}.max_abs_e_after_settle over the whole run", a("max_abs_e_after_settle"), m["max_abs_e"])
        if K > 0:
            emit(f"{S}.max_abs_e_after_settle from the sample before", a("max_abs_e_after_settle"),
                 max(ae[K - 1:]))
    if m["rms_e_after_settle"] is not None and K <= N:
        I = trap(e2, K)
        emit(f"{S}.rms over t_N - t_K", a("rms_e_after_settle"), math.sqrt(I / (t[N] - t[K])) if t[N] > t[K] else 0)
        emit(f"{S}.rms over the whole run", a("rms_e_after_settle"), math.sqrt(trap(e2) / (t[N] - t[0])))
        emit(f"{S}.rms per sample", a("rms_e_after_settle"), math.sqrt(sum(e2[K:]) / (N + 1 - K)))
        if K > 0:
            emit(f"{S}.rms from the sample before", a("rms_e_after_settle"), math.sqrt(trap(e2, K - 1) / (t[N] - ts)))
        emit(f"{S}.rms without the sqrt", a("rms_e_after_settle"), I / (t[N] - ts))
    sat = [abs(x) >= uM for x in v]
    emit(f"{S}.time_saturated right endpoint", a("time_saturated"),
         math.fsum(t[k + 1] - t[k] for k in range(N) if sat[k + 1]))
    emit(f"{S}.time_saturated both endpoints", a("time_saturated"),
         math.fsum(t[k + 1] - t[k] for k in range(N) if sat[k] and sat[k + 1]))
    emit(f"{S}.time_saturated |u| > uM", a("time_saturated"),
         math.fsum(t[k + 1] - t[k] for k in range(N) if abs(u[k]) > uM))
    emit(f"{S}.time_saturated in samples times the step", a("time_saturated"), sum(sat) * (t[1] - t[0]))
for i, it in enumerate(d["expect"]):
    if it["observed"] is None:
        emit(f"expect[{i}] an observed value where none", ("expect", i, "observed"), 1.0)
        emit(f"expect[{i}] pass true", ("expect", i, "pass"), True)
        continue
    emit(f"expect[{i}] observed x (1 + 1e-6)", ("expect", i, "observed"), it["observed"] * (1 + 1e-6))
    emit(f"expect[{i}] observed x (1 - 1e-6)", ("expect", i, "observed"), it["observed"] * (1 - 1e-6))
    emit(f"expect[{i}] pass flipped", ("expect", i, "pass"), not it["pass"])
    emit(f"expect[{i}] no observed value", ("expect", i, "observed"), None)
    x = [abs(v) for v in c(it["signal"])]
    win = [k for k in range(N + 1) if it["after"] - 1e-12 <= t[k] <= it["before"] + 1e-12]
    top = max(x[k] for k in win)
    at = [k for k in win if x[k] == top]
    emit(f"expect[{i}] at the last time reached", ("expect", i, "at"), t[at[-1]])
    if at[0] < N:
        emit(f"expect[{i}] at the next sample", ("expect", i, "at"), t[at[0] + 1])
    emit(f"expect[{i}] the whole run's maximum", ("expect", i, "observed"), max(x))
emit("rows one more", ("rows",), d["rows"] + 1)
emit("t_reached a step later", ("t_reached",), d["t_reached"] + 0.01)
print(f"refused {caught} of {tried}")
PY
perturbed=0
perturb() {
    local name=$1 csv=$dir/$1.csv
    [ -e "$csv" ] || csv=$dir/$1.csv.partial
    python3 "$dir/perturb.py" "$src/tests" "$cfii" "$csv" "$dir/$name.json" "$dir/pert-$name" >"$dir/out" 2>&1
    local rc=$? n
    [ -n "${PERTURB_VERBOSE:-}" ] && { echo "== $name"; cat "$dir/out"; }
    n=$(sed -n 's/^refused \([0-9]*\) of \1$/\1/p' "$dir/out")
    if [ "$rc" = 0 ] && [ -n "$n" ] && [ "$n" -gt 0 ]; then
        ok
        perturbed=$((perturbed + n))
    else
        bad "$name: altered summaries let through: $(head -c 2000 "$dir/out")"
    fi
}
perturb example1
perturb example1-p17
perturb example2_usv
perturb settle-between-10
perturb start2-17
perturb ramp-p17
perturb windows-17
perturb fail-later
perturb limit5
echo "check_metrics: $comparisons comparisons agreed, $perturbed altered summaries refused"
finish
