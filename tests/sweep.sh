#!/usr/bin/env bash
# cfii sweep and cfii merge end to end on Example 1: a 16-run grid with 2 jobs;
# the same sweep killed with SIGKILL part-way and resumed gives exactly the
# same summary; shards in separate and in shared directories merge into it;
# missing and doubled runs are named; SLURM's array variables choose the
# shard; a failing run does not stop the others.
#   tests/sweep.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
scn="$src/scenarios/example1.yaml"
axes=(--set time.end=10 --grid controller.defaults.k=4,5,6,7 --grid controller.defaults.eps=1.5,1.8,2.1,2.4)
# The summaries without the wall-time column, which differs between runs.
same() { [ "$(strip_wall "$1")" = "$(strip_wall "$2")" ]; }

"$cfii" sweep "$scn" -d "$dir/full" "${axes[@]}" --jobs 2 -q && ok || bad "full sweep"
[ "$(wc -l <"$dir/full/summary.csv")" = 17 ] && ok || bad "rows: $(wc -l <"$dir/full/summary.csv")"
[ "$(grep -c ',ok,' "$dir/full/summary.csv")" = 16 ] && ok || bad "statuses: $(cut -d, -f4 "$dir/full/summary.csv" | sort | uniq -c)"
head -n 1 "$dir/full/summary.csv" | grep -q '^run,controller.defaults.k,controller.defaults.eps,status,t_reached,s1.max_abs_e,' && ok || bad "header"
# The paper's point (k = 5, eps = 1.5) is run r0004 and has its residual.
grep -q '^r0004,5,1.5,ok,10,' "$dir/full/summary.csv" && ok || bad "r0004: $(grep ^r0004 "$dir/full/summary.csv")"

# kill_group_after DIR N SIGNAL: the sweep into DIR in a process group of
# its own, SIGNAL to the whole group once N runs have finished (or more:
# what the tests of it assert holds however many).
kill_group_after() {
    setsid "$cfii" sweep "$scn" -d "$1" "${axes[@]}" --jobs 2 -q 2>/dev/null &
    local pid=$!
    for _ in $(seq 1000); do
        [ "$(ls "$1/runs" 2>/dev/null | grep -c '\.row$')" -ge "$2" ] && break
        sleep 0.01
    done
    kill -"$3" -- -"$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
}
# Killed with SIGKILL (the whole process group) at an exact point: runs 8
# to 15 are held by another process, so the sweep runs 0 to 7 and waits;
# then resumed, it runs the eight others and gives the same summary.
hold "$dir/killed" 8 9 10 11 12 13 14 15
setsid "$cfii" sweep "$scn" -d "$dir/killed" "${axes[@]}" --jobs 2 -q 2>"$dir/err" &
pid=$!
wait_rows "$dir/killed" 8 "$pid"
kill -0 "$pid" 2>/dev/null && ok || bad "the sweep ended with runs held elsewhere: $(cat "$dir/err")"
kill -KILL -- -"$pid" 2>/dev/null
wait "$pid" 2>/dev/null
release
[ "$(rows_in "$dir/killed")" = 8 ] && [ -e "$dir/killed/runs/r0007.row" ] && ok || bad "killed after $(rows_in "$dir/killed") runs"
[ -e "$dir/killed/summary.csv" ] && bad "a summary exists after the kill" || ok
# What processes that died leave (a row's and a CSV's temporary files) is
# removed on resume; a run another process holds is left to it, and its
# files too, until it lets go: then the sweep runs it itself.
touch "$dir/killed/runs/r0009.row.tmp.4000000" "$dir/killed/runs/r0009.csv.partial.4000000"
touch "$dir/killed/runs/r0012.csv.partial.4000001"
hold "$dir/killed" 12
"$cfii" sweep "$scn" -d "$dir/killed" "${axes[@]}" --jobs 2 2>"$dir/err" &
pid=$!
wait_rows "$dir/killed" 15 "$pid"
kill -0 "$pid" 2>/dev/null && ok || bad "the resume ended with a run held elsewhere: $(cat "$dir/err")"
[ ! -e "$dir/killed/runs/r0009.row.tmp.4000000" ] && [ ! -e "$dir/killed/runs/r0009.csv.partial.4000000" ] && ok ||
    bad "a dead process's temporary files were kept"
[ -e "$dir/killed/runs/r0012.csv.partial.4000001" ] && [ ! -e "$dir/killed/runs/r0012.row" ] && ok ||
    bad "a held run's files were touched"
release
wait "$pid" && ok || bad "resume: $(cat "$dir/err")"
grep -q "8 ran now, 8 were done already" "$dir/err" && ok || bad "resume: $(cat "$dir/err")"
same "$dir/full/summary.csv" "$dir/killed/summary.csv" && ok || bad "resumed summary differs"
ls "$dir/killed/runs" | grep -q 'tmp' && bad "temporary files left" || ok

# Shards side by side in one folder, at once, keeping their CSVs (the
# README's xargs pattern): every run ends well, the merge is the full
# sweep, every CSV is complete, nothing temporary is left.
keepaxes=(--set time.end=4 --set expect.0.after=1 --set expect.1.after=1 --set expect.0.max_abs=10 --set expect.1.max_abs=10 --grid controller.defaults.k=4,5,6,7 --grid controller.defaults.eps=1.5,1.8,2.1,2.4)
"$cfii" sweep "$scn" -d "$dir/keepfull" "${keepaxes[@]}" --jobs 2 -q && ok || bad "keep-csv sweep"
"$cfii" sweep "$scn" -d "$dir/sideby" "${keepaxes[@]}" --shard 1/2 --jobs 1 --keep-csv -q 2>"$dir/err1" &
p1=$!
wait_rows "$dir/sideby" 2 "$p1" # the second starts while the first runs
"$cfii" sweep "$scn" -d "$dir/sideby" "${keepaxes[@]}" --shard 2/2 --jobs 1 --keep-csv -q 2>"$dir/err2" &&
    wait "$p1" && ok || bad "shards side by side: $(cat "$dir/err1" "$dir/err2")"
"$cfii" merge "$dir/sideby" -q 2>"$dir/err" && same "$dir/keepfull/summary.csv" "$dir/sideby/summary.csv" && ok ||
    bad "side-by-side merge: $(cat "$dir/err")"
[ "$(ls "$dir/sideby/runs" | grep -c '\.csv$')" = 16 ] && ! ls "$dir/sideby/runs" | grep -q 'partial\|tmp' && ok ||
    bad "side-by-side files: $(ls "$dir/sideby/runs" | tr '\n' ' ')"
for f in "$dir/sideby/runs/"*.csv; do [ "$(wc -l <"$f")" = 402 ] || bad "$f has $(wc -l <"$f") lines"; done
# Two whole sweeps at once in one folder: each run is run once, by one of
# them, and each ends with the full summary.
"$cfii" sweep "$scn" -d "$dir/twice" "${keepaxes[@]}" --jobs 2 --keep-csv -q 2>"$dir/err1" &
p1=$!
wait_rows "$dir/twice" 2 "$p1"
"$cfii" sweep "$scn" -d "$dir/twice" "${keepaxes[@]}" --jobs 2 --keep-csv -q 2>"$dir/err2" &
p2=$!
wait "$p1" && wait "$p2" && ok || bad "two sweeps at once: $(cat "$dir/err1" "$dir/err2")"
same "$dir/keepfull/summary.csv" "$dir/twice/summary.csv" && ok || bad "two sweeps at once: summary differs"
[ "$(ls "$dir/twice/runs" | grep -c '\.csv$')" = 16 ] && ! ls "$dir/twice/runs" | grep -q 'partial\|tmp' && ok ||
    bad "two sweeps' files: $(ls "$dir/twice/runs" | tr '\n' ' ')"
# merge does not call a sweep complete while a run failed for an I/O reason.
cp -r "$dir/keepfull" "$dir/ioerr"
sed -i 's/,ok,/,io error,/' "$dir/ioerr/runs/r0005.row"
"$cfii" merge -o "$dir/ioerr.csv" "$dir/ioerr" 2>"$dir/err"
[ $? = 1 ] && grep -q "1 of the 16 runs failed with an I/O error (r0005)" "$dir/err" && [ ! -e "$dir/ioerr.csv" ] && ok ||
    bad "merge over an I/O error: $(cat "$dir/err")"

# Shards in separate directories, merged.
for i in 1 2 3; do "$cfii" sweep "$scn" -d "$dir/s$i" "${axes[@]}" --shard "$i/3" --jobs 2 -q || bad "shard $i"; done
[ -s "$dir/s2/summary-shard-2-of-3.csv" ] && ok || bad "shard summary"
"$cfii" merge -o "$dir/merged.csv" "$dir/s1" "$dir/s2" "$dir/s3" -q && ok || bad "merge"
same "$dir/full/summary.csv" "$dir/merged.csv" && ok || bad "merged summary differs"
"$cfii" merge "$dir/s1" "$dir/s3" 2>"$dir/err"
[ $? = 1 ] && grep -q "5 missing (r0001, r0004, r0007, r0010, r0013)" "$dir/err" && ok || bad "missing: $(cat "$dir/err")"
cp -r "$dir/s1" "$dir/s1copy"
"$cfii" merge -o "$dir/x.csv" "$dir/s1" "$dir/s1copy" "$dir/s2" "$dir/s3" 2>"$dir/err"
[ $? = 1 ] && grep -q "6 doubled (r0000 (in " "$dir/err" && ok || bad "doubled: $(cat "$dir/err")"
[ -e "$dir/x.csv" ] && bad "a summary written for an incomplete merge" || ok

# Shards sharing one directory, chosen by SLURM's array variables.
for id in 0 1 2 3; do
    SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_MAX=3 SLURM_ARRAY_TASK_COUNT=4 \
        "$cfii" sweep "$scn" -d "$dir/shared" "${axes[@]}" --jobs 1 -q || bad "slurm task $id"
done
[ "$(wc -l <"$dir/shared/summary-shard-3-of-4.csv")" = 5 ] && ok || bad "slurm shard rows"
"$cfii" merge "$dir/shared" -q && ok || bad "merge shared"
same "$dir/full/summary.csv" "$dir/shared/summary.csv" && ok || bad "shared merge differs"

# An array with a step (--array=1-7:2): tasks 1, 3, 5, 7 are shares 1 to 4.
for id in 1 3 5 7; do
    SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=7 SLURM_ARRAY_TASK_STEP=2 \
        SLURM_ARRAY_TASK_COUNT=4 "$cfii" sweep "$scn" -d "$dir/stepped" "${axes[@]}" --jobs 1 -q ||
        bad "slurm stepped task $id"
done
[ -e "$dir/stepped/summary-shard-4-of-4.csv" ] && ok || bad "stepped: $(ls "$dir/stepped")"
"$cfii" merge "$dir/stepped" -q && same "$dir/full/summary.csv" "$dir/stepped/summary.csv" && ok ||
    bad "stepped merge differs"
# Indices that are no range with one step (--array=1,2,5), an index not in
# the array, a variable that is no number: refused, nothing run.
slurm_refused() {
    local want=$1
    shift
    env "$@" "$cfii" sweep "$scn" -d "$dir/refused" "${axes[@]}" --jobs 1 -q 2>"$dir/err"
    local rc=$?
    [ "$rc" = 2 ] && grep -q "$want" "$dir/err" && [ ! -e "$dir/refused/runs" ] && ok ||
        bad "SLURM $*: exit $rc: $(cat "$dir/err")"
}
slurm_refused "cannot be mapped to shares" SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_MIN=1 \
    SLURM_ARRAY_TASK_MAX=5 SLURM_ARRAY_TASK_COUNT=3
slurm_refused "is not one of the array's indices" SLURM_ARRAY_TASK_ID=4 SLURM_ARRAY_TASK_MIN=1 \
    SLURM_ARRAY_TASK_MAX=7 SLURM_ARRAY_TASK_STEP=2 SLURM_ARRAY_TASK_COUNT=4
slurm_refused "SLURM_ARRAY_TASK_ID=abc is not a whole number" SLURM_ARRAY_TASK_ID=abc
slurm_refused "SLURM_ARRAY_TASK_STEP=x2 is not a whole number" SLURM_ARRAY_TASK_ID=1 \
    SLURM_ARRAY_TASK_COUNT=2 SLURM_ARRAY_TASK_STEP=x2

# An empty -d, a seed past 2^64 - 1 and a path swept twice are refused.
sweep_refused() {
    local want=$1
    shift
    "$cfii" sweep "$scn" "$@" --set time.end=0.1 -q 2>"$dir/err"
    local rc=$?
    [ "$rc" = 2 ] && grep -q -- "$want" "$dir/err" && [ ! -e "$dir/never" ] && ok ||
        bad "sweep $*: exit $rc: $(cat "$dir/err")"
}
sweep_refused "-d needs a folder name" -d "" --grid controller.defaults.k=4,5
sweep_refused "expected a whole number from 0 to 18446744073709551615" -d "$dir/never" \
    --random plant.states.x11.init=0.5:1.5 --samples 2 --seed 18446744073709551616
sweep_refused "controller.defaults.k is swept twice" -d "$dir/never" \
    --grid controller.defaults.k=4,5 --grid controller.defaults.k=6
"$cfii" sweep "$scn" -d "$dir/maxseed" --random plant.states.x11.init=0.5:1.5 \
    --samples 2 --seed 18446744073709551615 --set time.end=0.1 -q 2>/dev/null && ok || bad "the largest seed"
# Every numeric option is range-checked in the type it is read into, and
# is decimal digits only: no empty value, no space or sign before it, no
# wrap (--jobs 4294967297 was 1 job, --seed ' -5' a seed of 2^64 - 5,
# SLURM_ARRAY_TASK_COUNT=4294967297 one share).
never=(-d "$dir/never-num" --grid controller.defaults.k=4,5)
rnd=(-d "$dir/never-num" --random plant.states.x11.init=0.5:1.5)
for v in 4294967297 4097 0 -1 "" " 2" +2 2x 18446744073709551617; do
    sweep_refused "--jobs $v: expected 1 to 4096" "${never[@]}" --jobs "$v"
done
for v in 9223372036854775808 18446744073709551617 100000001 0 -2 "" " 2" +2 2.5; do
    sweep_refused "--samples $v: expected a whole number from 1 to 100000000" "${rnd[@]}" --samples "$v"
done
for v in " 5" +5 " -5" -1 "" 5x; do
    sweep_refused "--seed $v: expected a whole number from 0 to 18446744073709551615" "${rnd[@]}" --samples 2 --seed "$v"
done
for v in " 1/2" +1/2 "1/ 2" 1/+2 1/4294967297 4294967297/4294967298 1/1000001 "" /2 1/ 1 1/2x 0/2 3/2 -1/2; do
    sweep_refused "--shard $v: expected I/N with 1 <= I <= N <= 1000000" "${never[@]}" --shard "$v"
done
for v in " 0.5:1.5" "0.5: 1.5" "0.5:1.5 " "+0.5: 1.5:log"; do
    sweep_refused "--random plant.states.x11.init=$v: expected" -d "$dir/never-num" --random "plant.states.x11.init=$v" --samples 2
done
slurm_refused "SLURM_ARRAY_TASK_COUNT=4294967297 is not a whole number from 0 to 2147483647" \
    SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_COUNT=4294967297
slurm_refused "SLURM_ARRAY_TASK_MAX=4294967296 is not a whole number from 0 to 2147483647" \
    SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_MAX=4294967296
slurm_refused "the array's 1000001 tasks are more shares than --shard takes (1000000)" \
    SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_COUNT=1000001
slurm_refused "SLURM_ARRAY_TASK_ID=-1 is not a whole number" SLURM_ARRAY_TASK_ID=-1 SLURM_ARRAY_TASK_COUNT=2
slurm_refused "SLURM_ARRAY_TASK_ID= 1 is not a whole number" "SLURM_ARRAY_TASK_ID= 1" SLURM_ARRAY_TASK_COUNT=2
"$cfii" sweep "$scn" -d "$dir/num-ok" --random plant.states.x11.init=-0.5:1.5e0 --samples 2 --seed 0 \
    --jobs 4096 --shard 2/2 --set time.end=0.1 -q 2>/dev/null && ok || bad "numeric options at their limits"

# SIGTERM to the whole process group (a terminal's Ctrl-C, scancel,
# timeout): the runs it ends are unfinished, not crashed, and a resume
# gives the full summary. Three tries, each killed after 3 finished runs.
for try in 1 2 3; do
    rm -rf "$dir/group"
    kill_group_after "$dir/group" 3 TERM
    grep -q -l crashed "$dir/group/runs/"*.row 2>/dev/null && bad "try $try: a run recorded as crashed" || ok
    "$cfii" sweep "$scn" -d "$dir/group" "${axes[@]}" --jobs 2 -q 2>"$dir/err" && ok || bad "resume: $(cat "$dir/err")"
    same "$dir/full/summary.csv" "$dir/group/summary.csv" && ok || bad "try $try: resumed summary differs"
done

# Resume reruns what is not a finished run: an empty row, a cut row, a row
# of another run's id, and a row of an I/O error (a disk that was full);
# the resumed summary is the full one.
cp -r "$dir/full" "$dir/damaged"
rm "$dir/damaged/summary.csv"
: >"$dir/damaged/runs/r0001.row"
head -c 20 "$dir/full/runs/r0002.row" >"$dir/damaged/runs/r0002.row"
sed 's/^r0003,/r0009,/' "$dir/full/runs/r0003.row" >"$dir/damaged/runs/r0003.row"
sed 's/,ok,/,io error,/' "$dir/full/runs/r0005.row" >"$dir/damaged/runs/r0005.row"
"$cfii" sweep "$scn" -d "$dir/damaged" "${axes[@]}" --jobs 2 2>"$dir/err" && ok || bad "resume damaged: $(cat "$dir/err")"
grep -q "4 ran now, 12 were done already" "$dir/err" && ok || bad "damaged rows not rerun: $(cat "$dir/err")"
same "$dir/full/summary.csv" "$dir/damaged/summary.csv" && ok || bad "resumed damaged summary differs"

# A folder whose sweep.def is gone or damaged holds rows of an unknown
# sweep: refused, even for the same sweep, and nothing is run.
cp -r "$dir/full" "$dir/nodef"
rm "$dir/nodef/sweep.def"
"$cfii" sweep "$scn" -d "$dir/nodef" --set time.end=10 --grid controller.defaults.eps=1.5,2 -q 2>"$dir/err"
[ $? = 2 ] && grep -q "holds the rows of runs but no sweep.def" "$dir/err" && ok || bad "no sweep.def: $(cat "$dir/err")"
cp -r "$dir/full" "$dir/baddef"
echo "garbage" >"$dir/baddef/sweep.def"
"$cfii" sweep "$scn" -d "$dir/baddef" "${axes[@]}" -q 2>"$dir/err"
[ $? = 2 ] && grep -q "is not a sweep definition that this cfii wrote" "$dir/err" && ok || bad "bad sweep.def: $(cat "$dir/err")"
[ "$(cat "$dir/baddef/sweep.def")" = garbage ] && cmp -s "$dir/full/runs/r0000.row" "$dir/nodef/runs/r0000.row" && ok ||
    bad "a refused sweep changed its folder"

# Another sweep in the same directory is refused.
"$cfii" sweep "$scn" -d "$dir/full" --set time.end=10 --grid controller.defaults.k=4,5 -q 2>"$dir/err"
[ $? = 2 ] && grep -q "holds another sweep" "$dir/err" && ok || bad "other sweep: $(cat "$dir/err")"

# A failing run is recorded and does not stop the others; the exit status says so.
"$cfii" sweep "$scn" -d "$dir/mixed" --set time.end=2 --grid controller.defaults.k=5,-1,6 -q 2>"$dir/err"
[ $? = 1 ] && ok || bad "mixed exit"
grep -q '^r0001,-1,invalid,.*k must be positive' "$dir/mixed/summary.csv" && ok || bad "invalid row: $(cat "$dir/mixed/summary.csv")"
[ "$(grep -c ',ok,' "$dir/mixed/summary.csv")" = 2 ] && ok || bad "others"

# A failed bound's row names the bound and by how much; a metric without a
# value (a run that stopped before the settle time) is an empty field, as
# it is null in the summary JSON, not "nan".
"$cfii" sweep "$scn" -d "$dir/msgs" --set time.end=12 --set expect.0.max_abs=0.005 \
    --grid controller.defaults.k=5,200 -q 2>"$dir/err"
[ $? = 1 ] && ok || bad "bound sweep exit: $(cat "$dir/err")"
python3 - "$dir/msgs/summary.csv" <<'PY' && ok || bad "bound message or empty metric: $(cat "$dir/msgs/summary.csv")"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert rows[0]["status"] == "bound failed", rows[0]
assert rows[0]["message"].startswith("bound failed: |s1.e| reaches "), rows[0]["message"]
assert "above 0.005 on [10, 12] (by " in rows[0]["message"], rows[0]["message"]
assert rows[1]["status"] == "solver failure" and "diverges" in rows[1]["message"], rows[1]
assert rows[1]["s1.max_abs_e_after_settle"] == "", rows[1]["s1.max_abs_e_after_settle"]
assert "nan" not in open(sys.argv[1]).read()
PY

# --keep-csv keeps each run's CSV, complete, beside its row.
"$cfii" sweep "$scn" -d "$dir/keep" --set time.end=1 --grid controller.defaults.k=5,6 --keep-csv -q 2>/dev/null
[ "$(wc -l <"$dir/keep/runs/r0001.csv")" = 102 ] && ok || bad "kept CSV: $(ls "$dir/keep/runs")"
ls "$dir/full/runs" | grep -q '\.csv$' && bad "CSV kept without --keep-csv" || ok

# Random axes: the same draws in every run of the sweep.
"$cfii" sweep "$scn" -d "$dir/r1" --set time.end=1 --random plant.states.x11.init=0.5:1.5 --samples 4 --seed 3 -q && ok || bad "random"
"$cfii" sweep "$scn" -d "$dir/r2" --set time.end=1 --random plant.states.x11.init=0.5:1.5 --samples 4 --seed 3 -q
[ "$(cut -d, -f2 "$dir/r1/summary.csv")" = "$(cut -d, -f2 "$dir/r2/summary.csv")" ] && ok || bad "draws differ"

# SIGTERM stops a sweep: finished runs kept, no summary, no temporary files, exit 143.
# The last of sixteen runs is held by another process, so that the sweep is
# still running (waiting for it, at the latest) when the second run's row
# appears and the signal comes.
hold "$dir/term" 15
"$cfii" sweep "$scn" -d "$dir/term" --set time.end=200 --grid controller.defaults.k=4,4.25,4.5,4.75,5,5.25,5.5,5.75,6,6.25,6.5,6.75,7,7.25,7.5,7.75 --jobs 2 -q 2>"$dir/err" &
pid=$!
wait_rows "$dir/term" 2 "$pid"
kill -TERM "$pid"
wait "$pid"
rc=$?
release
[ "$rc" = 143 ] && ok || bad "sweep SIGTERM: exit $rc: $(cat "$dir/err")"
[ -e "$dir/term/summary.csv" ] && bad "a summary after SIGTERM" || ok
ls "$dir/term/runs" | grep -q tmp && bad "temporary files after SIGTERM" || ok
grep -q "interrupted" "$dir/err" && ok || bad "SIGTERM message: $(cat "$dir/err")"

# The scenario's own sweep section, extended from the command line.
{ cat "$scn"; printf 'sweep:\n  grid:\n    controller.defaults.k: [4, 5]\n  random:\n    plant.states.x11.init: {low: 0.5, high: 1.5}\n  samples: 2\n  seed: 9\n'; } >"$dir/withsweep.yaml"
"$cfii" sweep "$dir/withsweep.yaml" -d "$dir/section" --set time.end=1 --grid controller.defaults.eps=1.5,2 -q 2>/dev/null
[ $? = 0 ] && ok || bad "sweep section"
head -n 1 "$dir/section/summary.csv" | grep -q '^run,controller.defaults.k,controller.defaults.eps,plant.states.x11.init,status' && ok || bad "section header: $(head -n 1 "$dir/section/summary.csv")"
[ "$(wc -l <"$dir/section/summary.csv")" = 9 ] && ok || bad "section rows: $(wc -l <"$dir/section/summary.csv")"
"$cfii" run "$dir/withsweep.yaml" -o "$dir/ws.csv" -q --set time.end=1 2>/dev/null && ok || bad "cfii run ignores the sweep section"

# --list files: LF, CRLF and CR-only line ends all split lines (CR-only
# was one line, cut at its first CR); a NUL byte is refused at its line
# (it silently cut the rest of that line).
list_runs() {
    local name=$1 want=$2
    "$cfii" sweep "$scn" -d "$dir/list-$name" --list "$dir/$name.txt" --set time.end=0.1 -q 2>"$dir/err"
    local rc=$?
    python3 - "$dir/list-$name/summary.csv" "$want" <<'PY' && [ "$rc" = 0 ] && ok || bad "list $name: exit $rc: $(cat "$dir/err")"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1], newline="")))
assert [r["list"] for r in rows] == sys.argv[2].split("|"), [r["list"] for r in rows]
assert all(r["status"] == "ok" for r in rows), rows
PY
}
printf 'controller.defaults.k=4\rcontroller.defaults.k=6 controller.defaults.eps=2\r' >"$dir/cr.txt"
list_runs cr "controller.defaults.k=4|controller.defaults.k=6 controller.defaults.eps=2"
printf '# a comment\r\ncontroller.defaults.k=4\r\n\r\ncontroller.defaults.k=6\r\n' >"$dir/crlf.txt"
list_runs crlf "controller.defaults.k=4|controller.defaults.k=6"
printf 'controller.defaults.k=4\rcontroller.defaults.k=5\r\ncontroller.defaults.k=6' >"$dir/mixed.txt"
list_runs mixed "controller.defaults.k=4|controller.defaults.k=5|controller.defaults.k=6"
printf 'controller.defaults.k=4\ncontroller.defaults.k=5\0controller.defaults.eps=2\n' >"$dir/nul.txt"
expect 2 "a NUL byte in a list" "$cfii" sweep "$scn" -d "$dir/list-nul" --list "$dir/nul.txt" --set time.end=0.1 -q
grep -q "^cfii: $dir/nul.txt:2: a NUL byte" "$dir/err" && [ ! -e "$dir/list-nul" ] && ok || bad "NUL in a list: $(cat "$dir/err")"
printf 'controller.defaults.k=4\rcontroller.defaults.k=5\0x\r' >"$dir/nulcr.txt"
expect 2 "a NUL byte in a CR-only list" "$cfii" sweep "$scn" -d "$dir/list-nulcr" --list "$dir/nulcr.txt" --set time.end=0.1 -q
grep -q "^cfii: $dir/nulcr.txt:2: a NUL byte" "$dir/err" && [ ! -e "$dir/list-nulcr" ] && ok || bad "NUL in a CR-only list: $(cat "$dir/err")"

# A path both in a --list and on a grid or random axis (the command
# line's or the scenario's sweep section): the axis would replace the
# list's values, so it is refused at the list's line, nothing run.
printf 'controller.defaults.eps=2\ncontroller.defaults.k=6\n' >"$dir/klist.txt"
clashes=0
list_clash() {
    local want=$1 scenario=$2
    shift 2
    clashes=$((clashes + 1))
    "$cfii" sweep "$scenario" -d "$dir/list-clash$clashes" "$@" --set time.end=0.1 -q 2>"$dir/err"
    local rc=$?
    [ "$rc" = 2 ] && grep -q -- "$want" "$dir/err" && grep -q "Try 'cfii --help'" "$dir/err" &&
        [ ! -e "$dir/list-clash$clashes" ] && ok || bad "list clash $*: exit $rc: $(cat "$dir/err")"
}
list_clash "klist.txt:2: controller.defaults.k is set by the list and swept by --grid, whose values would replace the list's" \
    "$scn" --list "$dir/klist.txt" --grid controller.defaults.k=4,5
list_clash "klist.txt:1: controller.defaults.eps is set by the list and swept by --random" \
    "$scn" --list "$dir/klist.txt" --random controller.defaults.eps=1.5:2.5 --samples 2
{ cat "$scn"; printf 'sweep:\n  grid:\n    controller.defaults.k: [4, 5]\n'; } >"$dir/ksweep.yaml"
list_clash "klist.txt:2: controller.defaults.k is set by the list and swept by the scenario's sweep.grid" \
    "$dir/ksweep.yaml" --list "$dir/klist.txt"
printf 'controller.defaults.c.0=3\n' >"$dir/clist.txt"
list_clash "clist.txt:1: controller.defaults.c.0 is set by the list and lies in controller.defaults.c, swept by --grid" \
    "$scn" --set 'controller.defaults.c=[5,5,5]' --list "$dir/clist.txt" --grid controller.defaults.c=4,5
{ cat "$scn"; printf 'sweep:\n  list: klist.txt\n'; } >"$dir/lsweep.yaml"
list_clash "klist.txt:1: controller.defaults.eps is set by the list and swept by --grid" \
    "$dir/lsweep.yaml" --grid controller.defaults.eps=1.5,2
"$cfii" sweep "$scn" -d "$dir/list-other" --set 'controller.defaults.c=[5,5,5]' --list "$dir/clist.txt" --grid controller.defaults.k=4,5 --set time.end=0.1 -q 2>/dev/null &&
    [ "$(wc -l <"$dir/list-other/summary.csv")" = 3 ] && ok || bad "a list and a grid on other paths"

# Usage errors.
"$cfii" sweep "$scn" --grid controller.defaults.k=1,2 2>/dev/null; [ $? = 2 ] && ok || bad "no -d"
"$cfii" sweep "$scn" -d "$dir/u" 2>/dev/null; [ $? = 2 ] && ok || bad "no axes"
"$cfii" sweep "$scn" -d "$dir/u" --grid controller.nosuch=1,2 2>"$dir/err"; [ $? = 3 ] && grep -q "unknown key 'nosuch'" "$dir/err" && ok || bad "bad path: $(cat "$dir/err")"
"$cfii" merge 2>/dev/null; [ $? = 2 ] && ok || bad "merge without dirs"
# --jobs by default: the CPUs the process may use (its affinity), within a
# cgroup's CPU quota. Both runs' CSVs are FIFOs nobody reads yet, so each
# run blocks; once the sweep itself waits for its runs (do_wait), it has
# started all it will at once: count them.
count_jobs() { # DIR COMMAND...: the runs the sweep into DIR starts at once
    local d=$1 pid n
    shift
    mkdir -p "$d/runs"
    mkfifo "$d/runs/r0000.csv" "$d/runs/r0001.csv"
    "$@" "$cfii" sweep "$scn" -d "$d" --set time.end=1 --grid controller.defaults.k=4,5 --keep-csv -q 2>/dev/null &
    pid=$!
    wait_wchan "$pid" "do_wait"
    n=$(wc -w <"/proc/$pid/task/$pid/children")
    cat "$d/runs/r0000.csv" >/dev/null &
    cat "$d/runs/r0001.csv" >/dev/null &
    wait "$pid"
    wait
    echo "$n"
}
n=$(count_jobs "$dir/jobs-taskset" taskset -c 0)
[ "$n" = 1 ] && ok || bad "under taskset -c 0 the sweep started $n runs at once"
want=$(nproc)
[ "$want" -gt 2 ] && want=2
n=$(count_jobs "$dir/jobs-all" env)
[ "$n" = "$want" ] && ok || bad "with $(nproc) CPUs the sweep started $n runs at once, not $want"
# A cgroup's quota of one CPU (as root, where cgroups can be made).
cg=
if [ "$(id -u)" = 0 ] && [ -w /sys/fs/cgroup/cpu ] && [ -e /sys/fs/cgroup/cpu/cpu.cfs_quota_us ]; then
    cg=/sys/fs/cgroup/cpu/cfii-test-$$
    mkdir "$cg" && echo 100000 >"$cg/cpu.cfs_period_us" && echo 100000 >"$cg/cpu.cfs_quota_us"
elif [ "$(id -u)" = 0 ] && [ -w /sys/fs/cgroup/cgroup.subtree_control ] && grep -qw cpu /sys/fs/cgroup/cgroup.controllers; then
    cg=/sys/fs/cgroup/cfii-test-$$
    mkdir "$cg" && echo "100000 100000" >"$cg/cpu.max"
fi
if [ -n "$cg" ] && [ "$(nproc)" -gt 1 ]; then
    n=$(count_jobs "$dir/jobs-cgroup" sh -c 'echo $$ >"$0/cgroup.procs" && exec "$@"' "$cg")
    [ "$n" = 1 ] && ok || bad "in a cgroup of one CPU the sweep started $n runs at once"
    rmdir "$cg"
fi

finish
