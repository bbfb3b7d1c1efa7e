#!/usr/bin/env bash
# End-to-end test of the command line: cfii on scenarios/example1.yaml (CSV
# header, row count, exit codes 0 and 1), usage errors (2), invalid scenarios
# (3), and no output file left behind when a run does not complete.
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"

expect 0 "run example1" "$cfii" run "$src/scenarios/example1.yaml" -o "$dir/e1.csv" --summary "$dir/e1.json" -q
want_header="t,x11,x12,x21,x22,d1,d2,s1.yr,s1.y,s1.e,s1.v,s1.u,s1.w,s1.chihat,s1.est1_1,s1.dhat2,s2.yr,s2.y,s2.e,s2.v,s2.u,s2.w,s2.chihat,s2.est2_1,s2.dhat1"
if [ "$(head -n 1 "$dir/e1.csv")" = "$want_header" ]; then ok; else bad "header: $(head -n 1 "$dir/e1.csv")"; fi
rows=$(($(wc -l <"$dir/e1.csv") - 1))
if [ "$rows" = 2001 ]; then ok; else bad "rows: $rows, want 2001"; fi
if [ "$(tail -n 1 "$dir/e1.csv" | cut -d, -f1)" = 20 ]; then ok; else bad "last t: $(tail -n 1 "$dir/e1.csv" | cut -c1-20)"; fi
if grep -q '"status": "ok"' "$dir/e1.json" && grep -q '"scenario_sha256": "[0-9a-f]\{64\}"' "$dir/e1.json"; then ok; else bad "summary: $(head -c 300 "$dir/e1.json")"; fi
if python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['subsystems']['s1']['max_abs_e_after_settle'] <= 0.02 and d['solver']['steps'] > 0" "$dir/e1.json"; then ok; else bad "summary metrics"; fi
[ -e "$dir/e1.csv.partial" ] && bad "partial file left behind" || ok
# A rerun replaces the outputs as new files: the old ones are removed, never
# written in place (a hard link to the old CSV keeps its old rows).
ln "$dir/e1.csv" "$dir/e1-old.csv"
expect 0 "rerun example1 over its outputs" "$cfii" run "$src/scenarios/example1.yaml" -o "$dir/e1.csv" --summary "$dir/e1.json" -q --set time.end=1
[ "$(wc -l <"$dir/e1.csv")" = 102 ] && [ "$(wc -l <"$dir/e1-old.csv")" = 2002 ] && grep -q '"t_end": 1,' "$dir/e1.json" && ok || bad "rerun: $(wc -l <"$dir/e1.csv") and $(wc -l <"$dir/e1-old.csv") lines"
[ ! -e "$dir/e1.csv.partial" ] && [ ! -e "$dir/e1.json.partial" ] && ok || bad "partial file left behind by the rerun"
expect 0 "run example1 again" "$cfii" run "$src/scenarios/example1.yaml" -o "$dir/e1.csv" --summary "$dir/e1.json" -q

# A device as the output is written in place, a symbolic link to a file
# through its target: a rename would replace either (as root, cfii -o
# /dev/null used to turn /dev/null into a regular file).
ln -s /dev/null "$dir/null.csv"
ln -s /dev/null "$dir/null.json"
expect 0 "run into a link to /dev/null" "$cfii" run "$src/scenarios/example1.yaml" -o "$dir/null.csv" --summary "$dir/null.json" -q
[ -L "$dir/null.csv" ] && [ -L "$dir/null.json" ] && [ -c /dev/null ] && ok || bad "output link or device replaced"
[ ! -e "$dir/null.csv.partial" ] && [ ! -e /dev/null.partial ] && ok || bad "a partial file next to a device"
mkdir "$dir/real"
ln -s real/e1.csv "$dir/link.csv"
expect 0 "run into a link to a file" "$cfii" run "$src/scenarios/example1.yaml" -o "$dir/link.csv" -q
[ -L "$dir/link.csv" ] && cmp -s "$dir/real/e1.csv" "$dir/e1.csv" && ok || bad "a link's target not written, or the link replaced"
expect 0 "run into a link to a file again" "$cfii" run "$src/scenarios/example1.yaml" -o "$dir/link.csv" -q --set time.end=1
[ -L "$dir/link.csv" ] && [ "$(wc -l <"$dir/real/e1.csv")" = 102 ] && ok || bad "an existing link's target not replaced"

expect 1 "tightened bound" "$cfii" run "$src/scenarios/example1.yaml" -o "$dir/t.csv" -q --set expect.0.max_abs=0.001
grep -q "bound failed: |s1.e| reaches" "$dir/err" && ok || bad "bound message: $(cat "$dir/err")"
[ -e "$dir/t.csv" ] && ok || bad "a complete run with a failed bound keeps its CSV"

expect 1 "bound on a column" "$cfii" run "$src/scenarios/example1.yaml" -o - -q --set time.end=12 --set expect.1.max_abs=1e-6
[ "$(wc -l <"$dir/out")" = 1202 ] && ok || bad "stdout CSV rows: $(wc -l <"$dir/out")"

expect 0 "check" "$cfii" check "$src/scenarios/example1.yaml"
grep -q "is valid" "$dir/out" && ok || bad "check output: $(cat "$dir/out")"
# check --json: the values cfii uses, each as the number itself (what the
# plot scripts draw): muparser's log is ln, 1/3 is not 0.3333333333.
expect 0 "check --json" "$cfii" check "$src/scenarios/example1.yaml" --json - \
    --set 'expect.0.max_abs=log(100)' --set 'time.end=1/3' --set expect.0.after=0
python3 -c '
import json, math, sys
d = json.load(open(sys.argv[1]))
assert d["expect"][0]["max_abs"] == math.log(100), d["expect"][0]
assert d["t_end"] == 1 / 3 and d["expect"][0]["before"] == 1 / 3, d["t_end"]
assert d["limits"] == {"s1.u": 80, "s1.v": 80, "s2.u": 170, "s2.v": 170}, d["limits"]
' "$dir/out" && ok || bad "check --json: $(cat "$dir/out")"
expect 0 "help" "$cfii" --help
grep -q "Exit status" "$dir/out" && ok || bad "help text"
expect 0 "version" "$cfii" --version
# The SUNDIALS it was built with, the same in -V and in the summary.
version=$(sed -n 's/^cfii [0-9.]* (SUNDIALS \([0-9]*\.[0-9]*\.[0-9]*\))$/\1/p' "$dir/out")
[ -n "$version" ] && ok || bad "version names no SUNDIALS: $(cat "$dir/out")"
cp "$dir/out" "$dir/version"
expect 0 "run -V" "$cfii" run -V
cmp -s "$dir/out" "$dir/version" && ok || bad "run -V: $(cat "$dir/out")"
expect 0 "summary" "$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/v.csv" --summary "$dir/v.json" --set time.end=0.01
grep -q "\"sundials_version\": \"$version\"" "$dir/v.json" && ok || bad "summary's SUNDIALS is not $version"

# muparser's comma and assignment, given by --set: refused, not run.
expect 3 "a comma in a rate" "$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/c.csv" \
    --set 'plant.states.x11.rate=1000, x12 + x11^2'
grep -q "2 values separated by commas" "$dir/err" && ok || bad "comma message: $(cat "$dir/err")"
[ -e "$dir/c.csv" ] && bad "a CSV after a refused --set" || ok
expect 3 "an assignment in a reference" "$cfii" check "$src/scenarios/example1.yaml" \
    --set 'controller.subsystems.0.yr=0.5*sin(t = 0)'
grep -q "assignment '=' at position 11" "$dir/err" && ok || bad "assignment message: $(cat "$dir/err")"

# A diverging closed loop is named as such (the signal that ran away, and
# the gains as the hint); a run that is only too long for max_steps keeps
# the solver's hint.
expect 4 "a diverging loop" "$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/div.csv" \
    --set controller.defaults.k=200 --set time.end=5
grep -q "the closed loop diverges: s1.v reached .* (its limit is 80) by t = " "$dir/err" &&
    grep -q "hint: the gains, not the solver" "$dir/err" && ok || bad "divergence: $(cat "$dir/err")"
expect 4 "too few steps" "$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/div.csv" \
    --set solver.max_steps=20 --set time.end=5
grep -q "CV_TOO_MUCH_WORK .*hint: raise solver.max_steps" "$dir/err" && ! grep -q diverges "$dir/err" && ok ||
    bad "max_steps: $(cat "$dir/err")"

# --set takes a list or a mapping in YAML's brackets; output.columns are
# written in the order given (t first, each once).
expect 0 "--set a list" "$cfii" run "$src/scenarios/example1.yaml" -q -o - --set time.end=0.02 \
    --set 'output.columns=[s2.e, x11, "s1.*", x11]' --set 'controller.defaults.c=[5, 5, 5]'
[ "$(head -n 1 "$dir/out")" = "t,s2.e,x11,s1.yr,s1.y,s1.e,s1.v,s1.u,s1.w,s1.chihat,s1.est1_1,s1.dhat2" ] && ok ||
    bad "columns in the order given: $(head -n 1 "$dir/out")"
expect 3 "--set a list of the wrong length" "$cfii" check "$src/scenarios/example1.yaml" \
    --set 'controller.defaults.c=[4, 6, 4, 1]'
grep -q -- "--set controller.defaults.c=\[4, 6, 4, 1\]: subsystem 's1': c has 4 values" "$dir/err" && ok ||
    bad "list --set message: $(cat "$dir/err")"
expect 3 "--set a scalar over a list" "$cfii" check "$src/scenarios/example1.yaml" --set disturbances.d1.W=5
grep -q -- "--set disturbances.d1.W=5: W must be a list, not a scalar" "$dir/err" && ok || bad "scalar over a list: $(cat "$dir/err")"
expect 0 "--set a gain list to one number" "$cfii" check "$src/tests/data/mimo3.yaml" --set controller.subsystems.2.c=3
expect 3 "--set broken brackets" "$cfii" check "$src/scenarios/example1.yaml" --set 'disturbances.d1.W=[[0, 2], [-2, 0]'
grep -q "the value is not a YAML list or mapping" "$dir/err" && ok || bad "broken brackets: $(cat "$dir/err")"

# A run shortened by --set below output.settle warns (the metrics after it
# have no value, null in the summary) as an expect window outside the run
# does, and both say where the run's end came from.
expect 0 "settle after the end" "$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/st.csv" \
    --summary "$dir/st.json" --set time.end=5 --set output.settle=8
grep -q -- "--set output.settle=8: warning: output.settle (8) is after the run's end (5) (time.end from --set time.end=5)" "$dir/err" &&
    grep -q "lies outside the run \[0, 5\] (time.end from --set time.end=5); it is not checked" "$dir/err" && ok ||
    bad "settle warning: $(cat "$dir/err")"
grep -q '"max_abs_e_after_settle": null' "$dir/st.json" && ok || bad "metric after a settle past the end: $(grep after_settle "$dir/st.json")"

# Channels out of the strict-feedback order (the residual grows fivefold)
# are accepted with a warning at the channel; the shipped scenarios give none.
expect 0 "channels out of order" "$cfii" check "$src/scenarios/example1.yaml" \
    --set controller.subsystems.0.channels.0.state=x12 --set controller.subsystems.0.channels.1.state=x11
grep -q -- "--set controller.subsystems.0.channels.0.state=x12: warning: subsystem 's1', channel 1: the rate of x12 does not use x11, the state of the next channel" "$dir/err" &&
    grep -q "channel 2: the rate of x11 does not use u1, the subsystem's input" "$dir/err" && ok || bad "order warning: $(cat "$dir/err")"
for f in "$src"/scenarios/*.yaml "$src"/tests/data/*.yaml; do
    "$cfii" check "$f" 2>&1 | grep -q "strict-feedback order" && bad "an order warning for $(basename "$f")"
done
ok

# A warning caused by an override points at the override: an observer made
# unstable by --set (one item of its Gamma), c made non-Hurwitz by --set.
expect 0 "a warning from --set" "$cfii" check "$src/scenarios/example1.yaml" \
    --set 'controller.subsystems.0.channels.1.disturbance.Gamma.0=-2' --set 'controller.defaults.c=[1, -1, 1]'
grep -q -- "^cfii: --set controller.subsystems.0.channels.1.disturbance.Gamma.0=-2: warning: .*W - Gamma C is not Hurwitz" "$dir/err" &&
    grep -q -- "^cfii: --set controller.defaults.c=\[1, -1, 1\]: warning: subsystem 's1': the polynomial s^3 + 1 s^2 - 1 s + 1" "$dir/err" &&
    ! grep -q "example1.yaml:[0-9]*:[0-9]*: warning" "$dir/err" && ok || bad "warnings from --set: $(cat "$dir/err")"

# --set with an empty value is a lost value, not the default: refused, at
# the --set argument.
expect 3 "--set with an empty value" "$cfii" check "$src/scenarios/example1.yaml" --set controller.defaults.k=
grep -q -- "--set controller.defaults.k=: controller.defaults.k needs a value" "$dir/err" && ok || bad "empty --set: $(cat "$dir/err")"

# --set through a YAML alias changes the path it names, not every node that
# shares the anchor: the plant's exosystem W is the observer's W by alias
# here, and setting the plant's must leave the observer's as written (the
# same output as the file with the alias written out, and the same --set).
sed -e '0,/W: \[\[0, 1\], \[-1, 0\]\]/s//W: \&w [[0, 1], [-1, 0]]/' \
    -e '0,/disturbance: {W: \[\[0, 1\], \[-1, 0\]\]/s//disturbance: {W: *w/' \
    "$src/scenarios/example1.yaml" >"$dir/alias.yaml"
grep -q 'W: &w' "$dir/alias.yaml" && grep -q 'W: \*w' "$dir/alias.yaml" && ok || bad "alias scenario not made"
for f in alias example1; do
    [ $f = alias ] && sc="$dir/alias.yaml" || sc="$src/scenarios/example1.yaml"
    expect 0 "--set on a node shared by an alias ($f)" "$cfii" run "$sc" -q -o "$dir/$f-set.csv" \
        --set time.end=2 --set disturbances.d1.W.1.0=-4 --set disturbances.d1.W.0.1=4
done
cmp -s "$dir/alias-set.csv" "$dir/example1-set.csv" && ok || bad "--set through an alias changed the alias too"
expect 0 "--set on a node shared by an alias (the other one)" "$cfii" run "$dir/alias.yaml" -q \
    -o "$dir/alias-set2.csv" --set time.end=2 --set controller.subsystems.0.channels.1.disturbance.W.0.1=4
cmp -s "$dir/alias-set2.csv" "$dir/alias-set.csv" && bad "setting the observer's W changed nothing" || ok
cmp -s "$dir/alias-set2.csv" "$dir/example1-set.csv" && bad "setting the observer's W set the plant's" || ok

# What run refuses as an invalid scenario, check refuses too (a value that
# is not finite at the start used to pass check).
for f in "$src"/tests/data/bad/*.yaml; do
    [ "$(sed -n 's/^# expect-status: //p' "$f")" = 3 ] || continue
    "$cfii" check "$f" >/dev/null 2>&1
    rc=$?
    [ "$rc" = 3 ] || bad "check $(basename "$f"): exit $rc, want 3"
done
ok

# A FIFO as the scenario, the CSV or the summary, with no one at its other
# end: SIGTERM ends the wait (exit 143), and nothing is left under a final
# name. /dev/zero and a file of 257 MiB are refused by their size (exit 3),
# read no further than the cap.
mkfifo "$dir/fifo"
fifo_term() {
    local what=$1 want=$2
    shift 2
    "$cfii" "$@" 2>"$dir/err" &
    local p=$!
    wait_asleep "$p"
    kill -TERM "$p"
    wait "$p"
    local rc=$?
    [ "$rc" = 143 ] && grep -q "$want" "$dir/err" && ok || bad "$what: exit $rc: $(cat "$dir/err")"
}
fifo_term "SIGTERM while opening a FIFO scenario" "fifo: interrupted while opening" run "$dir/fifo" -q -o "$dir/never.csv"
fifo_term "SIGTERM while opening a FIFO as the CSV" "interrupted while opening $dir/fifo" \
    run "$src/scenarios/example1.yaml" -q -o "$dir/fifo" --set time.end=1
fifo_term "SIGTERM while opening a FIFO as the summary" "interrupted while opening $dir/fifo" \
    run "$src/scenarios/example1.yaml" -q -o "$dir/fifo-run.csv" --summary "$dir/fifo" --set time.end=1
[ ! -e "$dir/never.csv" ] && ok || bad "a CSV of an interrupted read"
grep -q "the CSV was complete before that" "$dir/err" && [ -e "$dir/fifo-run.csv" ] && ok || bad "CSV before the summary: $(cat "$dir/err")"
# A FIFO opened by a writer that sends nothing: the read waits, SIGTERM ends it.
sleep 1000 >"$dir/fifo" &
writer=$!
fifo_term "SIGTERM while reading a FIFO scenario" "fifo: interrupted while reading" run "$dir/fifo" -q -o "$dir/never.csv"
kill "$writer"
wait "$writer" 2>/dev/null
# A run into a FIFO that is stopped: its rows so far went to the reader, and
# the message says that they are all there is, not that the CSV is complete.
: >"$dir/fifo-rows.csv" # before the reader's shell makes it: the wait below reads it
cat "$dir/fifo" >>"$dir/fifo-rows.csv" &
reader=$!
"$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/fifo" --set time.end=100000 2>"$dir/err" &
p=$!
while [ "$(wc -l <"$dir/fifo-rows.csv")" -lt 2 ] && kill -0 "$p" 2>/dev/null; do sleep 0.01; done
kill -TERM "$p"
wait "$p"
rc=$?
kill "$reader" 2>/dev/null # had the run died before it opened the FIFO, cat would wait on
wait "$reader" 2>/dev/null
[ "$rc" = 143 ] && grep -q "the samples up to the interruption are in $dir/fifo" "$dir/err" && ok ||
    bad "a run into a FIFO stopped: exit $rc: $(cat "$dir/err")"
expect 3 "/dev/zero as a scenario" "$cfii" check /dev/zero
grep -q "larger than 256 MiB, the most a scenario may hold" "$dir/err" && ok || bad "/dev/zero: $(cat "$dir/err")"
truncate -s 257M "$dir/big.yaml"
expect 3 "a scenario of 257 MiB" "$cfii" check "$dir/big.yaml"
grep -q "big.yaml: larger than 256 MiB" "$dir/err" && ok || bad "257 MiB: $(cat "$dir/err")"

# Outputs over the scenario or over each other are refused (exit 2), by
# name, through a symbolic or a hard link, or by the default name; the
# scenario is left as it was. /dev/null takes both.
mkdir "$dir/ow"
cp "$src/scenarios/example1.yaml" "$dir/ow/s.yaml"
cp "$dir/ow/s.yaml" "$dir/ow/e1.csv"
ln -s s.yaml "$dir/ow/link.yaml"
ln "$dir/ow/s.yaml" "$dir/ow/hard.yaml"
sum=$(cat "$dir/ow/s.yaml" | cksum)
for args in "s.yaml -o s.yaml" "s.yaml -o ./s.yaml" "s.yaml -o link.yaml" "s.yaml -o hard.yaml" \
    "e1.csv" "s.yaml --summary s.yaml" "s.yaml -o out.csv --summary out.csv"; do
    # shellcheck disable=SC2086
    (cd "$dir/ow" && exec "$cfii" run $args -q --set time.end=0.01) >"$dir/out" 2>"$dir/err"
    rc=$?
    [ "$rc" = 2 ] && grep -q "the scenario itself\|meet (the same file" "$dir/err" && ok ||
        bad "run $args: exit $rc: $(cat "$dir/err")"
done
[ "$(cat "$dir/ow/s.yaml" | cksum)" = "$sum" ] && [ "$(cat "$dir/ow/e1.csv" | cksum)" = "$sum" ] &&
    [ ! -e "$dir/ow/out.csv" ] && ok || bad "a refused run wrote something"
expect 0 "/dev/null for both outputs" "$cfii" run "$dir/ow/s.yaml" -q -o /dev/null --summary /dev/null \
    --set time.end=0.01

# --summary - is standard output, as -o - is; not both; empty names refused.
(cd "$dir" && "$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/s.csv" --summary - \
    --set time.end=0.1 >"$dir/out" 2>"$dir/err") && ok || bad "--summary -: $(cat "$dir/err")"
python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['rows'] == 11" "$dir/out" && ok ||
    bad "--summary - printed no summary: $(head -c 300 "$dir/out")"
[ -e "$dir/-" ] && bad "--summary - wrote a file named -" || ok
expect 2 "-o - and --summary -" "$cfii" run "$src/scenarios/example1.yaml" -o - --summary -
grep -q "cannot both go to standard output" "$dir/err" && ok || bad "both -: $(cat "$dir/err")"
expect 2 "-o ''" "$cfii" run "$src/scenarios/example1.yaml" -o ""
grep -q "^cfii: -o needs a file name" "$dir/err" && ok || bad "-o '': $(cat "$dir/err")"
expect 2 "--summary ''" "$cfii" run "$src/scenarios/example1.yaml" --summary ""
grep -q "^cfii: --summary needs a file name" "$dir/err" && ok || bad "--summary '': $(cat "$dir/err")"

# A symbolic link at OUT.partial is never followed: the file it names is
# untouched, and OUT (complete) or OUT.partial (interrupted) is a file of
# its own.
echo "not cfii's" >"$dir/victim"
ln -s "$dir/victim" "$dir/sl.csv.partial"
expect 0 "a link at the partial name" "$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/sl.csv" \
    --summary "$dir/sl.json" --set time.end=0.1
[ "$(cat "$dir/victim")" = "not cfii's" ] && [ -f "$dir/sl.csv" ] && [ ! -L "$dir/sl.csv" ] &&
    [ "$(wc -l <"$dir/sl.csv")" = 12 ] && ok || bad "the link at sl.csv.partial was followed"
ln -s "$dir/victim" "$dir/sl.json.partial"
"$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/sl2.csv" --summary "$dir/sl.json" \
    --set time.end=0.1 && [ "$(cat "$dir/victim")" = "not cfii's" ] && ok ||
    bad "the link at sl.json.partial was followed"
# Two runs with the same -o at once each write a file of their own: both
# end well, and the CSV is one whole run's.
"$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/twice.csv" --set time.end=20 &
p1=$!
"$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/twice.csv" --set time.end=20 &
p2=$!
wait "$p1" && wait "$p2" && [ "$(wc -l <"$dir/twice.csv")" = 2002 ] &&
    ! ls "$dir" | grep -q "twice.csv.partial" && ok || bad "two runs on one -o: $(ls "$dir" | grep twice)"

expect 2 "no command" "$cfii"
expect 2 "unknown command" "$cfii" frobnicate x.yaml
expect 2 "no scenario" "$cfii" run
expect 2 "two scenarios" "$cfii" run a.yaml b.yaml
expect 2 "unknown option" "$cfii" run --frobnicate "$src/scenarios/example1.yaml"
expect 2 "missing option value" "$cfii" run "$src/scenarios/example1.yaml" -o
expect 2 "malformed --set" "$cfii" run "$src/scenarios/example1.yaml" --set novalue
grep -q "^cfii: " "$dir/err" && ok || bad "usage messages start with cfii:"

expect 3 "invalid scenario" "$cfii" check "$src/tests/data/bad/04-duplicate-key.yaml"
grep -q "04-duplicate-key.yaml:19:3: duplicate key 'tau'" "$dir/err" && ok || bad "message: $(cat "$dir/err")"
expect 3 "bad --set value" "$cfii" run "$src/scenarios/example1.yaml" -o "$dir/x.csv" --set controller.tau=-2
[ -e "$dir/x.csv" ] || [ -e "$dir/x.csv.partial" ] && bad "output written for an invalid scenario" || ok
expect 5 "missing file" "$cfii" run "$dir/none.yaml" -o "$dir/none.csv"
expect 5 "unwritable output" "$cfii" run "$src/scenarios/example1.yaml" -o "$dir/no/such/dir/x.csv"
# A reader that stops early: cfii ends by SIGPIPE, silently, like any filter
# (or, where the environment ignores SIGPIPE, with exit 5 and the error).
"$cfii" run "$src/scenarios/example1.yaml" -q -o - 2>"$dir/err" | head -n 1 >/dev/null
rc=${PIPESTATUS[0]}
if { [ "$rc" = 141 ] && [ ! -s "$dir/err" ]; } || { [ "$rc" = 5 ] && grep -q "Broken pipe" "$dir/err"; }; then ok; else bad "early reader: exit $rc, $(cat "$dir/err")"; fi
if [ -c /dev/full ]; then
    # A write that fails part-way (the CSV's rows go through a writer thread).
    expect 5 "full device" "$cfii" run "$src/scenarios/example1.yaml" -o /dev/full -q
    grep -q "cannot write /dev/full: No space left on device" "$dir/err" && ok || bad "full device message: $(cat "$dir/err")"
    expect 5 "summary on a full device" "$cfii" run "$src/scenarios/example1.yaml" -o "$dir/full.csv" --summary /dev/full -q
    [ -c /dev/full ] && ok || bad "/dev/full replaced"
fi

# What cfii prints on standard output is checked as written: --version,
# --help and check's "is valid" line into a full device exit 5 with the
# error (they exited 0); check -q writes nothing and succeeds.
if [ -c /dev/full ]; then
    for args in --version --help -V "run -V" "run --help" "check $src/scenarios/example1.yaml"; do
        # shellcheck disable=SC2086
        "$cfii" $args >/dev/full 2>"$dir/err"
        rc=$?
        [ "$rc" = 5 ] && grep -q "^cfii: cannot write standard output: No space left on device$" "$dir/err" && ok ||
            bad "cfii $args >/dev/full: exit $rc: $(cat "$dir/err")"
    done
    "$cfii" check -q "$src/scenarios/example1.yaml" >/dev/full 2>"$dir/err" && ok || bad "check -q >/dev/full: $(cat "$dir/err")"
fi

expect 4 "solver failure" "$cfii" run "$src/tests/data/blowup.yaml" -o "$dir/b.csv"
[ -e "$dir/b.csv" ] && bad "final name used for a failed run" || ok
[ -s "$dir/b.csv.partial" ] && ok || bad "partial CSV not kept"
grep -q "b.csv.partial" "$dir/err" && ok || bad "partial file not named: $(cat "$dir/err")"

# A row whose signals are not finite ends the run there (exit 4), with the
# rows before it kept: with a CSV, on stdout, and without a CSV.
for out in "$dir/nan.csv" -; do
    expect 4 "signal not finite at a row (-o $out)" "$cfii" run "$src/tests/data/nan-at-row.yaml" -q -o "$out" --summary "$dir/nan.json"
    grep -q "a signal is not finite at t = 1.5: the derivative of x11 is not finite" "$dir/err" && ok || bad "message: $(cat "$dir/err")"
    python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['status'] == 'solver failure' and d['rows'] == 150 and d['t_reached'] == 1.49, d" "$dir/nan.json" && ok || bad "summary of the failed run"
done
[ "$(wc -l <"$dir/nan.csv.partial")" = 151 ] && [ "$(tail -n 1 "$dir/nan.csv.partial" | cut -d, -f1)" = 1.49 ] && ok || bad "partial CSV: $(wc -l <"$dir/nan.csv.partial") lines"
[ "$(wc -l <"$dir/out")" = 151 ] && ok || bad "stdout CSV: $(wc -l <"$dir/out") lines"
# The bad row in the CSV writer's last block of rows.
expect 4 "signal not finite in the last block" "$cfii" run "$src/tests/data/nan-at-row.yaml" -q -o "$dir/last.csv" --set parameters.tbad=19.99
grep -q "a signal is not finite at t = 19.99" "$dir/err" && ok || bad "message: $(cat "$dir/err")"
[ ! -e "$dir/last.csv" ] && [ "$(wc -l <"$dir/last.csv.partial")" = 2000 ] && ok || bad "last-block failure: final CSV written, or partial wrong"
# ... in a first block that the writer gets only at the end (row 50), and
# in a run's first 16 rows, which the writer's thread never sees (row 10).
for tb in 0.5 0.1; do
    expect 4 "signal not finite in the first block (t = $tb)" "$cfii" run "$src/tests/data/nan-at-row.yaml" -q -o "$dir/first.csv" --set parameters.tbad=$tb
    grep -q "a signal is not finite at t = $tb: the derivative of x11 is not finite" "$dir/err" && ok || bad "message: $(cat "$dir/err")"
    rows=$(python3 -c "print(round($tb * 100) + 1)")
    [ ! -e "$dir/first.csv" ] && [ "$(wc -l <"$dir/first.csv.partial")" = "$rows" ] && ok || bad "first-block failure at $tb: final CSV written, or partial wrong"
done
expect 4 "signal not finite at a row, no CSV" "$cfii" run "$src/tests/data/nan-at-row.yaml" -q --summary "$dir/nan.json"
grep -q "a signal is not finite at t = 1.5" "$dir/err" && ok || bad "message: $(cat "$dir/err")"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['rows'] == 150, d" "$dir/nan.json" && ok || bad "summary rows without a CSV"

# Interrupted runs: SIGINT, SIGTERM, SIGHUP and SIGPIPE stop cleanly, keeping
# the CSV so far under its partial name, every row whole (exit 128 + signal);
# SIGKILL leaves no final name.
long=(--set time.end=100000 --set time.step=1)
for sig in INT TERM HUP PIPE KILL; do
    rm -f "$dir/long.csv" "$dir/long.csv.partial"
    "$cfii" run "$src/scenarios/example1.yaml" -o "$dir/long.csv" -q "${long[@]}" 2>"$dir/err" &
    pid=$!
    # The run's own file, long.csv.partial.PID, until it ends.
    while [ "$( { cat "$dir"/long.csv.partial.* | wc -l; } 2>/dev/null || echo 0)" -lt 3 ] && kill -0 "$pid" 2>/dev/null; do sleep 0.01; done
    kill -"$sig" "$pid"
    wait "$pid"
    rc=$?
    want=$((128 + $(kill -l "$sig")))
    [ "$rc" = "$want" ] && ok || bad "SIG$sig: exit $rc, want $want: $(cat "$dir/err")"
    [ -e "$dir/long.csv" ] && bad "SIG$sig: the final name exists" || ok
    if [ "$sig" = KILL ]; then
        [ -s "$dir/long.csv.partial.$pid" ] && ok || bad "SIGKILL: no partial CSV: $(ls "$dir")"
        rm -f "$dir/long.csv.partial.$pid"
    else
        [ -s "$dir/long.csv.partial" ] && [ ! -e "$dir/long.csv.partial.$pid" ] && ok ||
            bad "SIG$sig: no partial CSV: $(ls "$dir")"
    fi
    if [ "$sig" != KILL ]; then
        grep -q "interrupted at t = " "$dir/err" && grep -q "long.csv.partial" "$dir/err" && ok || bad "SIG$sig message: $(cat "$dir/err")"
        # every row of the partial file is complete
        awk -F, 'NR == 1 { n = NF } NF != n { exit 1 }' "$dir/long.csv.partial" && ok || bad "SIG$sig: a torn row"
    fi
done
ls "$dir" | grep -q "tmp" && bad "temporary files left: $(ls "$dir")" || ok
# The summary of an interrupted run is whole, under its final name, and
# says so (status and t_reached); the CSV is not under its final name.
rm -f "$dir/long.csv" "$dir/long.csv.partial"
"$cfii" run "$src/scenarios/example1.yaml" -o "$dir/long.csv" --summary "$dir/long.json" -q "${long[@]}" 2>"$dir/err" &
pid=$!
while [ "$( { cat "$dir"/long.csv.partial.* | wc -l; } 2>/dev/null || echo 0)" -lt 3 ] && kill -0 "$pid" 2>/dev/null; do sleep 0.01; done
kill -TERM "$pid"
wait "$pid"
python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
assert d['status'] == 'interrupted' and 0 < d['t_reached'] < d['t_end'], d['status']" "$dir/long.json" &&
    [ ! -e "$dir/long.csv" ] && [ ! -e "$dir/long.json.partial" ] && ok || bad "interrupted run's summary"

# Every time grid gives strictly increasing t and its row count: negative
# times (the end was once doubled), a start of 1e9 with the default step
# (t is printed with the digits that tell its rows apart, 13 there), an end
# off the grid (its own row); a step below the resolution of t there is
# refused at its line.
grid_rows() {
    local want=$1
    shift
    "$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/grid.csv" --set 'expect=[]' "$@" 2>"$dir/err"
    local rc=$?
    python3 - "$dir/grid.csv" "$want" <<'PY' && [ "$rc" = 0 ] && ok || bad "grid $*: exit $rc: $(cat "$dir/err")"
import csv, sys
t = [float(r[0]) for r in list(csv.reader(open(sys.argv[1])))[1:]]
assert len(t) == int(sys.argv[2]), (len(t), t[-3:])
assert all(a < b for a, b in zip(t, t[1:])), [(a, b) for a, b in zip(t, t[1:]) if a >= b][:3]
PY
}
grid_rows 101 --set time.start=-2 --set time.end=-1
grid_rows 11 --set time.start=-0.3 --set time.end=-0.2
grid_rows 102 --set time.start=-2 --set time.end=-0.995
grid_rows 101 --set time.start=1e9 --set time.end=1000000001
grid_rows 102 --set time.start=1e9 --set time.end=1000000001.005
grid_rows 3 --set time.start=-1e9 --set time.end=-999999999.98
expect 3 "a step below the resolution of t" "$cfii" check "$src/scenarios/example1.yaml" \
    --set time.start=1e15 --set time.end=1000000000000001
grep -q "example1.yaml:[0-9]*:[0-9]*: time.step (0.01) is below the resolution of t near 1e+15" "$dir/err" && ok ||
    bad "step below the resolution: $(cat "$dir/err")"
expect 3 "a span below the resolution of t" "$cfii" check "$src/scenarios/example1.yaml" \
    --set time.start=1e9 --set time.end=1000000000.0001
grep -q -- "--set time.end=1000000000.0001: time.end - time.start (.*) is below the resolution of t near 1e+09" "$dir/err" && ok ||
    bad "span below the resolution: $(cat "$dir/err")"

# The summary is UTF-8 whatever the scenario's name: bytes that are not
# UTF-8 (a name's 0xff, 0xfe; here also in the failure's message) are
# written as U+FFFD, with a warning naming the fields; valid UTF-8 passes
# unchanged. A --set that is not UTF-8 is refused at the argument, as such
# a file is (it was reported as out of memory).
utf8_summary() {
    python3 - "$@" <<'PY'
import json, sys
d = json.load(open(sys.argv[1], encoding="utf-8"))
assert d["scenario"] == sys.argv[2], (d["scenario"], sys.argv[2])
if len(sys.argv) > 3:
    assert sys.argv[3] in d["message"], d["message"]
    assert d["overrides"] == sys.argv[4:], d["overrides"]
PY
}
cp "$src/scenarios/example1.yaml" "$dir/e$(printf '\377')1.yaml"
expect 0 "a scenario name with a byte 0xff" "$cfii" run "$dir/e$(printf '\377')1.yaml" -q -o "$dir/u.csv" \
    --summary "$dir/u.json" --set time.end=0.1
utf8_summary "$dir/u.json" "$dir/e"$'\xef\xbf\xbd'"1.yaml" && ok || bad "summary of e\\xff1.yaml: $(head -c 300 "$dir/u.json")"
grep -q "^cfii: warning: the summary's scenario: bytes that are not UTF-8, written as U+FFFD$" "$dir/err" && ok ||
    bad "no warning for e\\xff1.yaml: $(cat "$dir/err")"
cp "$src/tests/data/blowup.yaml" "$dir/b$(printf '\376\300\257')up.yaml"
expect 4 "a failing scenario's name with bytes 0xfe 0xc0 0xaf" "$cfii" run "$dir/b$(printf '\376\300\257')up.yaml" -q \
    -o "$dir/bu.csv" --summary "$dir/bu.json" --set 'description=café'
utf8_summary "$dir/bu.json" "$dir/b"$'\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd'"up.yaml" \
    "$dir/b"$'\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd'"up.yaml: " 'description=café' && ok ||
    bad "summary of a failing b\\xfe\\xc0\\xafup.yaml: $(head -c 600 "$dir/bu.json")"
grep -q "^cfii: warning: the summary's scenario, message: bytes that are not UTF-8, written as U+FFFD$" "$dir/err" && ok ||
    bad "no warning for b\\xfe\\xc0\\xafup.yaml: $(cat "$dir/err")"
cp "$src/scenarios/example1.yaml" "$dir/ü-€-😀.yaml"
expect 0 "a scenario name in UTF-8" "$cfii" run "$dir/ü-€-😀.yaml" -q -o "$dir/v8.csv" --summary "$dir/v8.json" \
    --set time.end=0.1
utf8_summary "$dir/v8.json" "$dir/ü-€-😀.yaml" && ! grep -q "U+FFFD" "$dir/err" && ok ||
    bad "a UTF-8 name changed: $(head -c 300 "$dir/v8.json") $(cat "$dir/err")"
for v in $'description=caf\xe9' $'description=\xed\xa0\x80' $'name=\xf4\x90\x80\x80' $'descr\xffiption=x'; do
    expect 3 "--set $v" "$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/u8.csv" --summary "$dir/u8.json" \
        --set time.end=0.1 --set "$v"
    LC_ALL=C grep -q -- "^cfii: --set .*: not UTF-8 text (byte 0x" "$dir/err" && [ ! -e "$dir/u8.json" ] && ok || bad "--set $v: $(cat "$dir/err")"
done

finish
