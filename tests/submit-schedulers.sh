#!/usr/bin/env bash
# The submit scripts of PBS (scripts/pbs), Grid Engine (scripts/gridengine),
# LSF (scripts/lsf) and HTCondor (scripts/htcondor) without a cluster, as
# tests/submit.sh does for SLURM: a fake qsub, bsub or condor_submit_dag
# first on the PATH records each call's arguments (NUL-separated), its
# environment, folder and standard input, and answers a job id the way the
# real one does; the test then does what the scheduler would: runs the
# array's tasks with that scheduler's variables (a PBS job in the home
# folder, an LSF job file by /bin/sh, HTCondor's jobs each in a scratch
# folder with the files it transfers) and the merge, with the recorded
# arguments and environment. The OUTDIR, out$(touch X)"`$\, is merged,
# exactly it, nothing in its name is run, and no user argument reaches a
# shell (LSF's command line) or a submit file (HTCondor's). An N that is not
# a whole number of 1 or more is refused before anything is submitted.
#   tests/submit-schedulers.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
cfii=$(readlink -f "$cfii")
src=$(readlink -f "$src")
mkdir -p "$dir/pbs" "$dir/sge" "$dir/lsf" "$dir/condor" "$dir/work" "$dir/home" "$dir/calls"
export CALLS="$dir/calls"
# record: what every fake does first; $n is this call's number.
record='n=$(($(ls "$CALLS" | grep -c "\.args$") + 1))
printf "%s\0" "$@" >"$CALLS/$n.args"
env -0 >"$CALLS/$n.env"
pwd >"$CALLS/$n.cwd"'
cat >"$dir/pbs/qsub" <<EOF
#!/bin/bash
$record
# PBS Pro: an array's id ends in [].
for a in "\$@"; do [ "\$a" = -J ] && echo "\$((100 + n))[].pbs1" && exit 0; done
echo "\$((100 + n)).pbs1"
EOF
cat >"$dir/sge/qsub" <<EOF
#!/bin/bash
$record
# qsub -terse: ID, or ID.1-N:1 for an array.
prev=
for a in "\$@"; do [ "\$prev" = -t ] && echo "\$((100 + n)).\$a:1" && exit 0; prev=\$a; done
echo "\$((100 + n))"
EOF
cat >"$dir/lsf/bsub" <<EOF
#!/bin/bash
$record
cat >"\$CALLS/\$n.stdin"
echo "Job <\$((100 + n))> is submitted to queue <normal>."
EOF
cat >"$dir/condor/condor_submit_dag" <<EOF
#!/bin/bash
$record
echo "Submitting job(s)."
echo "1 job(s) submitted to cluster \$((100 + n))."
EOF
# condor_wait LOG: runs the DAG (as the test does below), then returns.
cat >"$dir/condor/condor_wait" <<'EOF'
#!/bin/bash
"$RUN_DAG" "$(dirname "$1")" >/dev/null 2>&1
exit 0
EOF
chmod +x "$dir"/{pbs,sge,condor}/* "$dir/lsf/bsub"
# A cfii whose folder has a comma and shell syntax in its name.
cdir="$dir/bin,x \$(touch X)"
mkdir -p "$cdir"
ln -s "$cfii" "$cdir/cfii"
scn="$src/scenarios/example1.yaml"
opts=(--set time.end=0.3 --grid 'controller.defaults.k=4,5,6' --set 'controller.defaults.c=[3, 3, 1]')

# submit SCHED ENV... -- ARGS...: its submit.sh from the work folder, with
# its fake first on the PATH.
submit() {
    local sched=$1 script vars=()
    shift
    while [ "$1" != -- ]; do vars+=("$1") && shift; done
    shift
    case $sched in
    pbs) script=$src/scripts/pbs/submit.sh ;;
    sge) script=$src/scripts/gridengine/submit.sh ;;
    lsf) script=$src/scripts/lsf/submit.sh ;;
    condor) script=$src/scripts/htcondor/submit.sh ;;
    esac
    (cd "$dir/work" && env PATH="$dir/$sched:$PATH" CFII="$cdir/cfii" RUN_DAG="$dir/run_dag" \
        "${vars[@]}" bash "$script" "$@") >"$dir/out" 2>"$dir/err"
}
# call N: the arguments of call N in argv, its environment in jobenv, its
# folder in cwd.
call() {
    argv=() jobenv=()
    mapfile -d "" -t argv <"$dir/calls/$1.args"
    mapfile -d "" -t jobenv <"$dir/calls/$1.env"
    cwd=$(cat "$dir/calls/$1.cwd")
}
# opt NAME: the value after option NAME in argv (empty if none).
opt() {
    local i
    for ((i = 0; i + 1 < ${#argv[@]}; i++)); do
        [ "${argv[i]}" = "$1" ] && echo "${argv[i + 1]}" && return
    done
}
# after WORD: the arguments after WORD (--: PBS's executable and its own).
after() {
    local i
    for ((i = 0; i < ${#argv[@]}; i++)); do
        [ "${argv[i]}" = "$1" ] && rest=("${argv[@]:i+1}") && return
    done
    rest=()
}
# The merged summary of the 3 runs in OUTDIR, its log, and no file made
# from the folder's name.
merged() {
    local out=$1 what=$2 log
    [ -s "$dir/work/$out/summary.csv" ] && [ "$(wc -l <"$dir/work/$out/summary.csv")" = 4 ] && ok ||
        bad "$what: no merged summary of 3 runs in $out: $(ls -A "$dir/work")"
    log=$(ls "$dir/work/$out"/merge_*.log 2>/dev/null | head -n 1)
    grep -q "merged 3 runs into" "$log" 2>/dev/null && ok || bad "$what: merge log: $(cat "$log" 2>&1)"
    found=$(cd "$dir" && find . -name X -o -name summary.csv | grep -vxF "./work/$out/summary.csv")
    [ -z "$found" ] && ok || bad "$what: files made from the folder's name: $found"
}
clear() { rm -rf "$dir/calls"/* "$dir/work"/* "$dir/work"/.[!.]* "$dir/home"/*; }

# N refused before anything is submitted, by every script.
for sched in pbs sge lsf condor; do
    for n in 0 00 -1 '' abc 1.5 2x ' 2' 99999999 +3; do
        submit $sched -- "$n" "$scn" out
        rc=$?
        [ "$rc" = 2 ] && grep -q "usage:" "$dir/err" && [ -z "$(ls "$dir/calls")" ] && ok ||
            bad "$sched N='$n': exit $rc, calls: $(ls "$dir/calls"): $(cat "$dir/err")"
        clear
    done
    submit $sched -- 2 "$scn" ""
    [ $? = 2 ] && [ -z "$(ls "$dir/calls")" ] && ok || bad "$sched: an empty OUTDIR: $(cat "$dir/err")"
    clear
done

# PBS Pro / OpenPBS: qsub -J 0-1 -- sweep.pbs ARGS --shards 2, then qsub -W
# depend=afterok:ARRAY -- merge.pbs OUTDIR; the jobs start in the home folder.
pbs_flow() {
    local out=$1 i
    clear
    submit pbs QSUB_ARGS="-q workq -l walltime=1:00:00" -- 2 "$scn" "$out" "${opts[@]}" && ok ||
        bad "pbs submit: $(cat "$dir/err")"
    grep -qx "array job 101\[\].pbs1, merge job 102.pbs1" "$dir/out" && ok || bad "pbs output: $(cat "$dir/out")"
    call 1
    [ "$(opt -J)" = 0-1 ] && [ "$(opt -q)" = workq ] && printf '%s\n' "${argv[@]}" | grep -qx -- -V && ok ||
        bad "pbs array options: $(printf '[%s] ' "${argv[@]}")"
    after --
    want=("$src/scripts/pbs/sweep.pbs" "$scn" "$out" --shards 2 "${opts[@]}")
    [ "${rest[*]}" = "${want[*]}" ] && [ ${#rest[@]} = ${#want[@]} ] && ok ||
        bad "pbs array executable and arguments: $(printf '[%s] ' "${rest[@]}")"
    for i in 0 1; do
        (cd "$dir/home" && env -i "${jobenv[@]}" PBS_ARRAY_INDEX=$i PBS_ARRAY_ID="101[].pbs1" \
            PBS_JOBID="101[$i].pbs1" PBS_O_WORKDIR="$cwd" "${rest[@]}") >"$dir/task$i.log" 2>&1 &&
            ok || bad "pbs subjob $i: $(cat "$dir/task$i.log")"
    done
    call 2
    [ "$(opt -W)" = "depend=afterok:101[].pbs1" ] && ok || bad "pbs merge: $(printf '[%s] ' "${argv[@]}")"
    after --
    [ ${#rest[@]} = 2 ] && [ "${rest[0]}" = "$src/scripts/pbs/merge.pbs" ] && [ "${rest[1]}" = "$out" ] &&
        ok || bad "pbs merge executable and arguments: $(printf '[%s] ' "${rest[@]}")"
    (cd "$dir/home" && env -i "${jobenv[@]}" PBS_JOBID=102.pbs1 PBS_O_WORKDIR="$cwd" "${rest[@]}") \
        >"$dir/merge.log" 2>&1 && ok || bad "pbs merge job: $(cat "$dir/merge.log")"
    merged "$out" pbs
    [ -z "$(ls "$dir/home")" ] && ok || bad "pbs jobs wrote into the home folder: $(ls "$dir/home")"
}
pbs_flow 'out$(touch X)"`$\'
pbs_flow 'out$(touch X)'
# N = 1: one job, no array (PBS arrays have 2 subjobs or more); WAIT=1 blocks.
clear
submit pbs WAIT=1 -- 1 "$scn" out && ok || bad "pbs N=1: $(cat "$dir/err")"
call 1
[ -z "$(opt -J)" ] && after -- && [ "${rest[*]}" = "$src/scripts/pbs/sweep.pbs $scn out" ] && ok ||
    bad "pbs N=1: $(printf '[%s] ' "${argv[@]}")"
call 2
printf '%s\n' "${argv[@]}" | grep -qx "block=true" && ok || bad "pbs WAIT=1: $(printf '[%s] ' "${argv[@]}")"

# Grid Engine: qsub -t 1-2 sweep.sge ARGS, then qsub -hold_jid ARRAY
# merge.sge OUTDIR; the scripts run in the submit folder (-cwd).
sge_flow() {
    local out=$1 i
    clear
    submit sge QSUB_ARGS="-q all.q -l h_rt=600" -- 2 "$scn" "$out" "${opts[@]}" && ok ||
        bad "sge submit: $(cat "$dir/err")"
    grep -qx "array job 101, merge job 102" "$dir/out" && ok || bad "sge output: $(cat "$dir/out")"
    call 1
    [ "$(opt -t)" = 1-2 ] && [ "$(opt -q)" = all.q ] && printf '%s\n' "${argv[@]}" | grep -qx -- -V && ok ||
        bad "sge array options: $(printf '[%s] ' "${argv[@]}")"
    after 1-2
    want=("$src/scripts/gridengine/sweep.sge" "$scn" "$out" "${opts[@]}")
    [ "${rest[*]}" = "${want[*]}" ] && [ ${#rest[@]} = ${#want[@]} ] && ok ||
        bad "sge array script and arguments: $(printf '[%s] ' "${rest[@]}")"
    grep -qx '#\$ -cwd' "${rest[0]}" && grep -qx '#\$ -S /bin/bash' "${rest[0]}" && ok || bad "sweep.sge: no -cwd or -S"
    for i in 1 2; do
        (cd "$cwd" && env -i "${jobenv[@]}" SGE_TASK_ID=$i SGE_TASK_FIRST=1 SGE_TASK_LAST=2 \
            SGE_TASK_STEPSIZE=1 JOB_ID=101 NSLOTS=1 bash "${rest[@]}") >"$dir/task$i.log" 2>&1 &&
            ok || bad "sge task $i: $(cat "$dir/task$i.log")"
    done
    call 2
    [ "$(opt -hold_jid)" = 101 ] && ok || bad "sge merge: $(printf '[%s] ' "${argv[@]}")"
    after 101
    [ ${#rest[@]} = 2 ] && [ "${rest[0]}" = "$src/scripts/gridengine/merge.sge" ] && [ "${rest[1]}" = "$out" ] &&
        ok || bad "sge merge script and arguments: $(printf '[%s] ' "${rest[@]}")"
    (cd "$cwd" && env -i "${jobenv[@]}" JOB_ID=102 SGE_TASK_ID=undefined bash "${rest[@]}") \
        >"$dir/merge.log" 2>&1 && ok || bad "sge merge job: $(cat "$dir/merge.log")"
    merged "$out" sge
}
sge_flow 'out$(touch X)"`$\'
sge_flow 'out$(touch X)'
clear
submit sge WAIT=1 -- 3 "$scn" out && ok || bad "sge WAIT=1: $(cat "$dir/err")"
call 2
[ "$(opt -sync)" = y ] && ok || bad "sge WAIT=1: $(printf '[%s] ' "${argv[@]}")"

# LSF: bsub -J 'cfii-sweep[1-2]' < sweep.lsf with the arguments in the
# environment, then bsub -w 'done(ARRAY)' < merge.lsf; the job files run by
# /bin/sh, from the home folder (they go to LS_SUBCWD).
lsf_flow() {
    local out=$1 i
    clear
    submit lsf BSUB_ARGS="-q normal -P proj" -- 2 "$scn" "$out" "${opts[@]}" && ok ||
        bad "lsf submit: $(cat "$dir/err")"
    grep -qx "array job 101, merge job 102" "$dir/out" && ok || bad "lsf output: $(cat "$dir/out")"
    for c in 1 2; do
        call $c
        printf '%s\n' "${argv[@]}" | grep -qF -e "touch" -e "$scn" && bad "lsf call $c: a user argument on bsub's command line: $(printf '[%s] ' "${argv[@]}")" || ok
    done
    call 1
    [ "$(opt -J)" = "cfii-sweep[1-2]" ] && [ "$(opt -P)" = proj ] && [ ${#argv[@]} = 6 ] && ok ||
        bad "lsf array options: $(printf '[%s] ' "${argv[@]}")"
    cmp -s "$dir/calls/1.stdin" "$src/scripts/lsf/sweep.lsf" && ok || bad "lsf: the array's job file is not sweep.lsf"
    for i in 1 2; do
        (cd "$dir/home" && env -i "${jobenv[@]}" LSB_JOBINDEX=$i LSB_JOBINDEX_END=2 LSB_JOBINDEX_STEP=1 \
            LSB_JOBID=101 LS_SUBCWD="$cwd" sh "$dir/calls/1.stdin") >"$dir/task$i.log" 2>&1 && ok ||
            bad "lsf element $i: $(cat "$dir/task$i.log")"
    done
    call 2
    [ "$(opt -w)" = "done(101)" ] && ok || bad "lsf merge: $(printf '[%s] ' "${argv[@]}")"
    cmp -s "$dir/calls/2.stdin" "$src/scripts/lsf/merge.lsf" && ok || bad "lsf: the merge's job file is not merge.lsf"
    printf '%s\n' "${jobenv[@]}" | grep -q "^CFII_SWEEP_ARG" && bad "lsf: the merge job gets the sweep's arguments" || ok
    (cd "$dir/home" && env -i "${jobenv[@]}" LSB_JOBINDEX=0 LSB_JOBID=102 LS_SUBCWD="$cwd" \
        sh "$dir/calls/2.stdin") >"$dir/merge.log" 2>&1 && ok || bad "lsf merge job: $(cat "$dir/merge.log")"
    merged "$out" lsf
    [ -z "$(ls "$dir/home")" ] && ok || bad "lsf jobs wrote into the home folder: $(ls "$dir/home")"
}
lsf_flow 'out$(touch X)"`$\'
lsf_flow 'out$(touch X)'
clear
submit lsf WAIT=1 -- 3 "$scn" out && ok || bad "lsf WAIT=1: $(cat "$dir/err")"
call 2
printf '%s\n' "${argv[@]}" | grep -qx -- -K && ok || bad "lsf WAIT=1: $(printf '[%s] ' "${argv[@]}")"

# HTCondor: condor_submit_dag cfii.dag in a new folder; run_dag FOLDER does
# what DAGMan would: the sweep node's jobs (queue N), each in a scratch
# folder with its executable and transfer_input_files, $(Process),
# $(Cluster) and $(request_cpus) replaced, the new files brought back; then,
# if all succeeded, the merge node's job.
cat >"$dir/run_dag" <<'EOF'
#!/bin/bash
set -u
jobdir=$1
cluster=200
# node SUBFILE: runs its jobs; fails when one fails.
node() {
    local sub=$jobdir/$1 exe args files n cpus p scratch rc=0 f
    exe=$(sed -n 's/^executable = //p' "$sub")
    args=$(sed -n 's/^arguments = //p' "$sub")
    files=$(sed -n 's/^transfer_input_files = //p' "$sub" | tr -d ' ' | tr , ' ')
    cpus=$(sed -n 's/^request_cpus = //p' "$sub" | tail -n 1)
    n=$(sed -n 's/^queue *//p' "$sub")
    cluster=$((cluster + 1))
    for ((p = 0; p < ${n:-1}; p++)); do
        scratch=$(mktemp -d)
        cp "$jobdir/$exe" "$scratch/"
        for f in $files; do cp "$jobdir/$f" "$scratch/"; done
        a=${args//\$(Process)/$p}
        a=${a//\$(Cluster)/$cluster}
        a=${a//\$(request_cpus)/$cpus}
        # shellcheck disable=SC2086
        (cd "$scratch" && env -i "${jobenv[@]}" "./$exe" $a) >"$jobdir/job_${cluster}_$p.out" 2>&1 || rc=1
        for f in "$scratch"/*; do
            [ -e "$jobdir/$(basename "$f")" ] || cp "$f" "$jobdir/"
        done
        rm -rf "$scratch"
    done
    return $rc
}
mapfile -d "" -t jobenv <"$CALLS/1.env"
grep -qx "PARENT sweep CHILD merge" "$jobdir/cfii.dag" || exit 3
node "$(sed -n 's/^JOB sweep //p' "$jobdir/cfii.dag")" &&
    node "$(sed -n 's/^JOB merge //p' "$jobdir/cfii.dag")"
EOF
chmod +x "$dir/run_dag"
condor_flow() {
    local out=$1 jobdir
    clear
    submit condor CONDOR_SUBMIT_LINES="request_memory = 100M" -- 2 "$scn" "$out" "${opts[@]}" && ok ||
        bad "condor submit: $(cat "$dir/err")"
    jobdir=$(sed -n 's/^DAG job 101 (the 2 shards, then the merge), its files in //p' "$dir/out")
    [ -d "$jobdir" ] && [ "$(dirname "$jobdir")" = "$dir/work" ] && ok || bad "condor output: $(cat "$dir/out")"
    call 1
    [ "${argv[*]}" = cfii.dag ] && [ "$cwd" = "$jobdir" ] && ok ||
        bad "condor_submit_dag: $(printf '[%s] ' "${argv[@]}") in $cwd"
    # Only cfii.args holds the user's arguments.
    [ "$(cd "$jobdir" && grep -lF -e touch -e "$scn" -- *)" = cfii.args ] && ok ||
        bad "condor: user arguments outside cfii.args: $(cd "$jobdir" && grep -lF -e touch -e "$scn" -- *)"
    grep -qx "queue 2" "$jobdir/sweep.sub" && grep -qx "request_memory = 100M" "$jobdir/merge.sub" && ok ||
        bad "condor submit files: $(cat "$jobdir/sweep.sub")"
    mapfile -d "" -t a <"$jobdir/cfii.args"
    want=("$cdir/cfii" "$dir/work" "$scn" "$out" "${opts[@]}")
    [ "${a[*]}" = "${want[*]}" ] && [ ${#a[@]} = ${#want[@]} ] && ok || bad "cfii.args: $(printf '[%s] ' "${a[@]}")"
    "$dir/run_dag" "$jobdir" && ok || bad "condor DAG: $(cat "$jobdir"/job_*.out)"
    [ -s "$dir/work/$out/summary-shard-2-of-2.csv" ] && ok || bad "condor shards: $(ls "$dir/work/$out")"
    [ "$(cat "$jobdir/merge.status" 2>&1)" = 0 ] && ok || bad "condor merge.status: $(cat "$jobdir/merge.status" 2>&1)"
    merged "$out" condor
}
condor_flow 'out$(touch X)"`$\'
condor_flow 'out$(touch X)'
# WAIT=1: the merge's status; 1 when a shard failed and the merge did not run.
clear
submit condor WAIT=1 -- 2 "$scn" out "${opts[@]}" && [ -s "$dir/work/out/summary.csv" ] && ok ||
    bad "condor WAIT=1: $(cat "$dir/err")"
clear
submit condor WAIT=1 -- 2 "$dir/missing.yaml" out
[ $? = 1 ] && grep -q "the merge did not run" "$dir/err" && ok || bad "condor WAIT=1, a failed shard: $(cat "$dir/err")"
clear
submit condor CFII=no-such-cfii -- 2 "$scn" out
[ $? = 2 ] && grep -q "no no-such-cfii on the PATH" "$dir/err" && [ -z "$(ls "$dir/calls")" ] && ok ||
    bad "condor, no cfii: $(cat "$dir/err")"
finish
