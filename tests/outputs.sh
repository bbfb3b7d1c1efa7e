#!/usr/bin/env bash
# What cfii promises about the files it writes and the sweeps it keeps
# (README, "What is kept, what is removed"), each case one that broke once:
#  - every output goes through one path: a FIFO, a symbolic link and a
#    device are written in place or through (also by merge -o), each file is
#    fsynced before its rename and its folder after it (traced with strace);
#  - a run whose summary cannot be written leaves no complete CSV;
#  - a sweep runs every run from the scenario it was defined with, also when
#    the file is edited while it runs, and a resume of the edited file is
#    refused;
#  - a run's process dies with its sweep and writes nothing after it;
#  - --fresh beside a sweep that holds runs is refused; a summary that would
#    lack runs is not written, and they are named;
#  - a replaced sweep.lock, another build's sweep.def, a damaged row and a
#    merge output that is one of its inputs are refused;
#  - SIGINT ends a sweep of millions of runs before they start.
#   tests/outputs.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
scn="$src/scenarios/example1.yaml"
short=(--set time.end=2)
axes=("${short[@]}" --grid controller.defaults.k=4,5,6)
same() { [ "$(strip_wall "$1")" = "$(strip_wall "$2")" ]; }
# redef DEF PATTERN REPLACEMENT: edits sweep.def as another build of cfii
# would have written it: the line replaced, its check= line made anew.
redef() {
    python3 - "$@" <<'PYEOF'
import hashlib, re, sys
path, pat, new = sys.argv[1:]
lines = open(path).read().split("\n")[:-1]
body = "\n".join(re.sub(pat, new, l) for l in lines if not l.startswith("check=")) + "\n"
open(path, "w").write(body + "check=" + hashlib.sha256(body.encode()).hexdigest() + "\n")
PYEOF
}
# drain FIFO: reads it to its end without waiting for a writer to come.
drain() {
    python3 -c '
import errno, os, sys, time
fd = os.open(sys.argv[1], os.O_RDONLY | os.O_NONBLOCK)
while True:
    try:
        if not os.read(fd, 65536):
            break
    except BlockingIOError:
        time.sleep(0.01)' "$1"
}

"$cfii" sweep "$scn" -d "$dir/ref" "${axes[@]}" --jobs 1 -q 2>/dev/null && ok || bad "reference sweep"

# ---------------------------------------------------------------- one output path
# merge -o into a FIFO, a link and (as root) a device node: written in
# place or through, never replaced by a regular file.
mkfifo "$dir/merge.fifo"
cat "$dir/merge.fifo" >"$dir/merge.read" &
reader=$!
expect 0 "merge into a FIFO" "$cfii" merge -q -o "$dir/merge.fifo" "$dir/ref"
wait "$reader"
[ -p "$dir/merge.fifo" ] && cmp -s "$dir/merge.read" "$dir/ref/summary.csv" && ok || bad "merge into a FIFO: replaced, or other contents"
mkdir "$dir/target"
ln -s target/summary.csv "$dir/merge.link"
expect 0 "merge into a link" "$cfii" merge -q -o "$dir/merge.link" "$dir/ref"
[ -L "$dir/merge.link" ] && cmp -s "$dir/target/summary.csv" "$dir/ref/summary.csv" && ok || bad "merge into a link: the link replaced"
if [ "$(id -u)" = 0 ]; then
    mknod "$dir/null" c 1 3
    expect 0 "merge into a device" "$cfii" merge -q -o "$dir/null" "$dir/ref"
    [ -c "$dir/null" ] && ok || bad "merge -o DEVICE made the device a $(stat -c %F "$dir/null")"
    ls "$dir" | grep -q 'null\.' && bad "a file beside the device: $(ls "$dir")" || ok
fi
# Each file is made durable before its rename, and its folder after it:
# (LeakSanitizer cannot run under strace, which traces as it would.)
nolsan="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
# in every process, each rename of a NAME.partial.PID is preceded by an
# fsync since the last rename, and followed by one (the folder's).
ASAN_OPTIONS=$nolsan strace -f -qq -o "$dir/trace" -e trace=fsync,rename,renameat,renameat2 \
    "$cfii" sweep "$scn" -d "$dir/traced" "${axes[@]}" --jobs 2 -q 2>/dev/null && ok || bad "sweep under strace"
ASAN_OPTIONS=$nolsan strace -f -qq -o "$dir/trace.run" -e trace=fsync,rename,renameat,renameat2 \
    "$cfii" run "$scn" "${short[@]}" -q -o "$dir/traced.csv" --summary "$dir/traced.json" 2>/dev/null && ok || bad "run under strace"
python3 - "$dir/trace" "$dir/trace.run" >"$dir/durable" <<'EOF' && ok || bad "fsync before rename: $(cat "$dir/durable")"
import re, sys
bad = 0
renames = 0
for path in sys.argv[1:]:
    synced, after = {}, {}
    for line in open(path):
        m = re.match(r"(\d+)\s+(\w+)\((.*)", line)
        if not m or "resumed" in line:
            continue
        pid, call, args = m.groups()
        if call == "fsync":
            synced[pid] = True
            if after.pop(pid, None):
                pass
        elif call.startswith("rename") and ".partial." in args:
            renames += 1
            if not synced.get(pid):
                bad += 1
                print("renamed without an fsync before:", line.strip())
            if after.get(pid):
                bad += 1
                print("the folder of the rename before was not synced:", line.strip())
            synced[pid] = False
            after[pid] = True
    bad += sum(1 for v in after.values() if v)
print(renames, "renames")
sys.exit(1 if bad or renames < 7 else 0)
EOF

# A summary that cannot be written (its folder is missing) fails the run
# before its CSV is complete: nothing is left.
mkdir "$dir/nosum"
expect 5 "summary into a missing folder" "$cfii" run "$scn" "${short[@]}" -q -o "$dir/nosum/r.csv" --summary "$dir/nosum/missing/r.json"
grep -q "cannot write $dir/nosum/missing/r.json: No such file or directory" "$dir/err" && ok || bad "missing folder message: $(cat "$dir/err")"
[ -z "$(ls "$dir/nosum")" ] && ok || bad "left behind: $(ls "$dir/nosum")"

# Outputs that meet: a CSV and a summary through a dangling link, the
# summary at the CSV's .partial, -o - with the summary on standard output;
# a sweep whose outputs would replace its scenario or list file.
ln -s meet.csv "$dir/meet.link"
expect 2 "CSV and summary through a dangling link" "$cfii" run "$scn" "${short[@]}" -q -o "$dir/meet.csv" --summary "$dir/meet.link"
expect 2 "summary at the CSV's partial name" "$cfii" run "$scn" "${short[@]}" -q -o "$dir/meet.csv" --summary "$dir/meet.csv.partial"
"$cfii" run "$scn" "${short[@]}" -q -o - --summary /dev/stdout >"$dir/mixed" 2>"$dir/err"
[ $? = 2 ] && grep -q "is standard output, where the CSV goes" "$dir/err" && ok || bad "-o - --summary /dev/stdout: $(cat "$dir/err")"
ln -s chain.b "$dir/chain.a"
ln -s chain.c "$dir/chain.b"
expect 0 "a chain of links" "$cfii" run "$scn" "${short[@]}" -q -o "$dir/chain.a"
[ -L "$dir/chain.a" ] && [ -L "$dir/chain.b" ] && [ -f "$dir/chain.c" ] && ok || bad "a link of the chain replaced"
ln -s loop.y "$dir/loop.x"
ln -s loop.x "$dir/loop.y"
expect 5 "a loop of links" "$cfii" run "$scn" "${short[@]}" -q -o "$dir/loop.x"
[ -L "$dir/loop.x" ] && [ -L "$dir/loop.y" ] && ok || bad "a link of the loop replaced"
mkdir "$dir/own"
cp "$scn" "$dir/own/summary.csv"
expect 2 "a sweep over its own scenario" "$cfii" sweep "$dir/own/summary.csv" -d "$dir/own" "${axes[@]}" -q
grep -q "the scenario $dir/own/summary.csv is one of the files the sweep writes" "$dir/err" && ok || bad "own scenario: $(cat "$dir/err")"
mkdir "$dir/own2"
cp "$scn" "$dir/own2.yaml"
ln -s ../own2.yaml "$dir/own2/summary.csv"
expect 2 "a sweep whose summary links to its scenario" "$cfii" sweep "$dir/own2.yaml" -d "$dir/own2" "${axes[@]}" -q
cmp -s "$scn" "$dir/own2.yaml" && ok || bad "the scenario was replaced"
# A full disk while the runs write their rows (as root, on a small tmpfs):
# exit 5 and the reason, not another process blamed.
if [ "$(id -u)" = 0 ] && mkdir "$dir/full" && mount -t tmpfs -o size=128k tmpfs "$dir/full" 2>/dev/null; then
    "$cfii" sweep "$scn" -d "$dir/full/s" "${axes[@]}" -q 2>/dev/null
    head -c 200000 /dev/zero >"$dir/full/fill" 2>/dev/null
    rm -f "$dir/full/s/runs/"*.row "$dir/full/s/summary.csv"
    head -c 200000 /dev/zero >>"$dir/full/fill" 2>/dev/null
    expect 5 "a sweep on a full disk" "$cfii" sweep "$scn" -d "$dir/full/s" "${axes[@]}" -q
    grep -q "No space left on device" "$dir/err" && ok || bad "full disk: $(cat "$dir/err")"
    umount "$dir/full"
fi
# The summary fails after the CSV is written (a full device): exit 5, and
# the message says the CSV is whole.
expect 5 "summary into /dev/full" "$cfii" run "$scn" "${short[@]}" -q -o "$dir/whole.csv" --summary /dev/full
grep -q "the CSV is complete: $dir/whole.csv" "$dir/err" && ok || bad "/dev/full summary: $(cat "$dir/err")"

# ---------------------------------------------------------------- one scenario per sweep
# The file is edited while the sweep waits for runs 1 and 2 (held by
# another process): they are run from the bytes the sweep read, so its
# summary is the unedited reference's.
cp "$scn" "$dir/edit.yaml"
hold "$dir/edit" 1 2
"$cfii" sweep "$dir/edit.yaml" -d "$dir/edit" "${axes[@]}" --jobs 1 -q 2>"$dir/err.edit" &
pid=$!
wait_rows "$dir/edit" 1 "$pid"
sed -i 's/^  theta1: 1 /  theta1: 1.6 /' "$dir/edit.yaml"
grep -q '^  theta1: 1.6 ' "$dir/edit.yaml" && ok || bad "the edit did not take"
release
wait "$pid" && ok || bad "sweep with an edited file: $(cat "$dir/err.edit")"
same "$dir/ref/summary.csv" "$dir/edit/summary.csv" && ok || bad "runs after the edit used the edited file: $(diff <(strip_wall "$dir/ref/summary.csv") <(strip_wall "$dir/edit/summary.csv"))"
expect 2 "resume with the edited file" "$cfii" sweep "$dir/edit.yaml" -d "$dir/edit" "${axes[@]}" -q
grep -q "the scenario $dir/edit.yaml has changed since this sweep was defined" "$dir/err" && ok || bad "edited file message: $(cat "$dir/err")"

# ---------------------------------------------------------------- runs die with their sweep
# Run 0's CSV is a FIFO nobody reads: its process blocks there. The sweep
# is killed (SIGKILL, itself only); its run must not outlive it and write
# a row afterwards.
mkdir -p "$dir/orphan/runs"
mkfifo "$dir/orphan/runs/r0000.csv"
"$cfii" sweep "$scn" -d "$dir/orphan" "${short[@]}" --grid controller.defaults.k=5 --keep-csv --jobs 1 -q 2>/dev/null &
pid=$!
child=
while [ -z "$child" ] && kill -0 "$pid" 2>/dev/null; do
    read -r child _ <"/proc/$pid/task/$pid/children" 2>/dev/null
    sleep 0.01
done
[ -n "$child" ] && wait_wchan "$child" "pipe|fifo|wait_for_partner"
kill -KILL "$pid"
wait "$pid" 2>/dev/null
drain "$dir/orphan/runs/r0000.csv"
while [ -n "$child" ] && kill -0 "$child" 2>/dev/null; do sleep 0.01; done
[ -n "$child" ] && [ ! -e "$dir/orphan/runs/r0000.row" ] && ok || bad "the run of a killed sweep lived on and wrote its row"

# ---------------------------------------------------------------- --fresh, missing rows
cp -r "$dir/ref" "$dir/fresh"
hold "$dir/fresh" 1
expect 2 "--fresh while another process holds a run" "$cfii" sweep "$scn" -d "$dir/fresh" "${axes[@]}" --fresh -q
release
grep -q -- "--fresh: another cfii process is running runs of this sweep in $dir/fresh (r0001" "$dir/err" && ok || bad "fresh message: $(cat "$dir/err")"
[ "$(rows_in "$dir/fresh")" = 3 ] && ok || bad "--fresh refused, yet rows removed: $(rows_in "$dir/fresh") left"
expect 0 "--fresh alone" "$cfii" sweep "$scn" -d "$dir/fresh" "${axes[@]}" --fresh
grep -q "3 ran now, 0 were done already" "$dir/err" && ok || bad "fresh: $(cat "$dir/err")"
# A row removed by another process while the sweep waits for a run: the
# summary would lack it, so none is written, the run is named, exit 1.
cp -r "$dir/ref" "$dir/lacking"
rm "$dir/lacking/summary.csv" "$dir/lacking/runs/r0002.row"
hold "$dir/lacking" 2
"$cfii" sweep "$scn" -d "$dir/lacking" "${axes[@]}" -q 2>"$dir/err.lacking" &
pid=$!
wait_wchan "$pid" "setlk|lock"
rm "$dir/lacking/runs/r0000.row"
release
wait "$pid"
[ $? = 1 ] && ok || bad "a sweep whose summary lacks a run: $(cat "$dir/err.lacking")"
grep -q "no summary written: 1 of the runs have no row (r0000)" "$dir/err.lacking" && ok || bad "lacking message: $(cat "$dir/err.lacking")"
[ ! -e "$dir/lacking/summary.csv" ] && ok || bad "a summary without r0000 written"

# ---------------------------------------------------------------- sweep.def and its lock
"$cfii" sweep "$scn" -d "$dir/relock" "${axes[@]}" -q 2>/dev/null && ok || bad "sweep to relock"
rm "$dir/relock/sweep.lock"
expect 2 "a removed sweep.lock" "$cfii" sweep "$scn" -d "$dir/relock" "${axes[@]}" -q
grep -q "sweep.lock is not the lock file this sweep was defined with" "$dir/err" && ok || bad "lock message: $(cat "$dir/err")"
expect 0 "--new-lock" "$cfii" sweep "$scn" -d "$dir/relock" "${axes[@]}" --new-lock
grep -q "0 ran now, 3 were done already" "$dir/err" && ok || bad "new lock: $(cat "$dir/err")"
expect 0 "after --new-lock" "$cfii" sweep "$scn" -d "$dir/relock" "${axes[@]}" -q
# A folder copied elsewhere is another folder, its lock file new with it;
# the copy records its own, whose removal is then seen.
cp -r "$dir/ref" "$dir/copied"
expect 0 "a copied folder" "$cfii" sweep "$scn" -d "$dir/copied" "${axes[@]}" -q
rm "$dir/copied/sweep.lock"
expect 2 "a removed sweep.lock in a copied folder" "$cfii" sweep "$scn" -d "$dir/copied" "${axes[@]}" -q
# Another build's sweep.def: a resume and a merge are refused.
cp -r "$dir/ref" "$dir/build"
redef "$dir/build/sweep.def" '^cfii=.*' 'cfii=0.0.1'
expect 2 "another build's sweep" "$cfii" sweep "$scn" -d "$dir/build" "${axes[@]}" -q
grep -q "this sweep was defined by cfii 0.0.1 with SUNDIALS" "$dir/err" && ok || bad "build message: $(cat "$dir/err")"
"$cfii" sweep "$scn" -d "$dir/sh1" "${axes[@]}" --shard 1/2 -q 2>/dev/null
"$cfii" sweep "$scn" -d "$dir/sh2" "${axes[@]}" --shard 2/2 -q 2>/dev/null
expect 0 "merge of two shards" "$cfii" merge -q -o "$dir/sh.csv" "$dir/sh1" "$dir/sh2"
redef "$dir/sh2/sweep.def" '^sundials=.*' 'sundials=5.0.0'
expect 2 "merge of two builds" "$cfii" merge -q -o "$dir/sh.csv" "$dir/sh1" "$dir/sh2"
grep -q "was run by cfii .* with SUNDIALS 5.0.0" "$dir/err" && ok || bad "merge build message: $(cat "$dir/err")"

# Any other edit of sweep.def makes it damaged (its check= line): a
# resume and a merge are refused, not run with the edited count.
cp -r "$dir/ref" "$dir/edited"
sed -i 's/^runs=3$/runs=2/' "$dir/edited/sweep.def"
expect 2 "an edited sweep.def" "$cfii" sweep "$scn" -d "$dir/edited" "${axes[@]}" -q
grep -q "is not a sweep definition that this cfii wrote (damaged, edited" "$dir/err" && ok || bad "edited def: $(cat "$dir/err")"
expect 5 "merge an edited sweep.def" "$cfii" merge -q -o "$dir/e.csv" "$dir/edited"
# sweep.lock replaced by a copy of itself, by a folder, by a link: refused.
for how in copy folder link; do
    "$cfii" sweep "$scn" -d "$dir/lock-$how" "${axes[@]}" -q 2>/dev/null
    l="$dir/lock-$how/sweep.lock"
    case $how in
    copy) cp "$l" "$l.new" && mv "$l.new" "$l" ;;
    folder) rm "$l" && mkdir "$l" ;;
    link) mv "$l" "$l.old" && ln -s sweep.lock.old "$l" ;;
    esac
    expect 2 "sweep.lock replaced by a $how" "$cfii" sweep "$scn" -d "$dir/lock-$how" "${axes[@]}" -q
done

# ---------------------------------------------------------------- merge's inputs
cp -r "$dir/ref" "$dir/damaged"
cut -d, -f1-6 "$dir/ref/runs/r0001.row" >"$dir/damaged/runs/r0001.row"
# A row whose fields are right in number and id but not in kind, or with a
# second line, is damaged too.
cp -r "$dir/ref" "$dir/damaged2"
sed -i 's/,ok,/,okay,/' "$dir/damaged2/runs/r0000.row"
cat "$dir/ref/runs/r0001.row" >>"$dir/damaged2/runs/r0001.row"
expect 1 "merge rows of the wrong kind" "$cfii" merge -q -o "$dir/d2.csv" "$dir/damaged2"
grep -q "2 rows are damaged (r0000 (in $dir/damaged2), r0001" "$dir/err" && ok || bad "damaged kinds: $(cat "$dir/err")"
expect 1 "merge a damaged row" "$cfii" merge -q -o "$dir/d.csv" "$dir/damaged"
grep -q "1 row is damaged (r0001 (in $dir/damaged))" "$dir/err" && ok || bad "damaged message: $(cat "$dir/err")"
[ ! -e "$dir/d.csv" ] && ok || bad "merge wrote a summary over a damaged row"
cp -r "$dir/ref" "$dir/inputs"
cp "$dir/inputs/sweep.def" "$dir/def.before"
cp "$dir/inputs/runs/r0000.row" "$dir/row.before"
expect 2 "merge -o sweep.def" "$cfii" merge -q -o "$dir/inputs/sweep.def" "$dir/inputs"
expect 2 "merge -o a row" "$cfii" merge -q -o "$dir/inputs/runs/r0000.row" "$dir/inputs"
grep -q "is one of the files of the sweep in" "$dir/err" && ok || bad "input message: $(cat "$dir/err")"
expect 2 "merge -o a new file among the rows" "$cfii" merge -q -o "$dir/inputs/runs/new.csv" "$dir/inputs"
ln -s inputs/runs/r0000.row "$dir/row.link"
expect 2 "merge -o a link to a row" "$cfii" merge -q -o "$dir/row.link" "$dir/inputs"
ln -s inputs/runs/r9999.row "$dir/dangling.link"
expect 2 "merge -o a dangling link into the rows" "$cfii" merge -q -o "$dir/dangling.link" "$dir/inputs"
[ ! -e "$dir/inputs/runs/r9999.row" ] && ok || bad "merge planted a file among the rows"
cmp -s "$dir/def.before" "$dir/inputs/sweep.def" && cmp -s "$dir/row.before" "$dir/inputs/runs/r0000.row" && ok || bad "an input replaced by merge"

# ---------------------------------------------------------------- signals at set-up
# A sweep catches signals from its start: while it waits to read its
# scenario from a FIFO, SIGINT ends it with 130 (not the signal's death).
mkfifo "$dir/scn.fifo"
"$cfii" sweep "$dir/scn.fifo" -d "$dir/fifo-sweep" -q 2>"$dir/err.fifo" &
pid=$!
wait_asleep "$pid"
kill -INT "$pid"
wait "$pid"
rc=$?
exec 3<>"$dir/scn.fifo" # lets a cfii still opening it (a failure) go on
exec 3>&-
[ "$rc" = 130 ] && grep -q "interrupted while" "$dir/err.fifo" && ok || bad "SIGINT while a sweep reads its scenario: exit $rc, $(cat "$dir/err.fifo")"
[ ! -e "$dir/fifo-sweep" ] && ok || bad "an interrupted sweep made its folder"
# Three million runs: SIGINT as soon as cfii catches it ends the sweep
# before any run starts, with 130.
python3 - "$cfii" "$scn" "$dir/big" >"$dir/big.out" <<'EOF' && ok || bad "SIGINT at set-up: $(cat "$dir/big.out")"
import os, signal, subprocess, sys, time
cfii, scn, d = sys.argv[1:]
p = subprocess.Popen([cfii, "sweep", scn, "-d", d, "--set", "time.end=0.01", "--random",
                      "controller.defaults.k=4:6", "--samples", "3000000", "-q", "--jobs", "1"],
                     stderr=subprocess.PIPE, text=True)
def caught():
    try:
        for line in open(f"/proc/{p.pid}/status"):
            if line.startswith("SigCgt:"):
                return (int(line.split()[1], 16) >> (signal.SIGINT - 1)) & 1
    except OSError:
        pass
    return 0
while p.poll() is None and not caught():
    time.sleep(0.001)
p.send_signal(signal.SIGINT)
err = p.communicate()[1]
runs = os.listdir(d + "/runs") if os.path.isdir(d + "/runs") else []
print(p.returncode, repr(err[-300:]), len([r for r in runs if r.endswith(".row")]), "rows")
ok = p.returncode == 130 and "interrupted" in err and not any(r.endswith(".row") for r in runs)
sys.exit(0 if ok else 1)
EOF
finish
