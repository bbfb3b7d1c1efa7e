#!/usr/bin/env bash
# The share of a sweep a job-array task runs, from each scheduler's own
# variables set by hand (SLURM, PBS Pro/OpenPBS, Torque, Grid Engine, LSF,
# Flux) and from --shard-index with --shards (HTCondor): the shard summary
# holds exactly the runs of that share. Values that are no whole number,
# that do not describe one range holding the index, or that --shards
# contradicts, and two schedulers' variables at once, are refused (exit 2,
# the variables named) before anything runs; --shard and --shard-index
# override the environment.
#   tests/schedulers.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
scn="$src/scenarios/example1.yaml"
# 8 runs, r0000 to r0007; share I of N holds the runs k with k mod N = I - 1.
axes=(--set time.end=0.1 --grid controller.defaults.k=4,5,6,7,8,9,10,11)
# Every scheduler's variables unset, whatever this test runs under.
clean=(-u SLURM_ARRAY_TASK_ID -u PBS_ARRAY_INDEX -u PBS_ARRAYID -u SGE_TASK_ID -u LSB_JOBINDEX
    -u FLUX_JOB_CC)
n=0

# runs WANT_FILE WANT_RUNS VAR=VALUE... [-- cfii sweep options]: the sweep
# with those variables writes WANT_FILE (summary-shard-I-of-N.csv, or
# summary.csv) with exactly the runs WANT_RUNS.
runs() {
    local file=$1 want=$2 vars=() got
    shift 2
    while [ $# -gt 0 ] && [ "$1" != -- ]; do vars+=("$1") && shift; done
    [ $# -gt 0 ] && shift
    n=$((n + 1))
    local out="$dir/ok$n"
    env "${clean[@]}" "${vars[@]}" "$cfii" sweep "$scn" -d "$out" "${axes[@]}" --jobs 1 -q "$@" \
        2>"$dir/err"
    local rc=$?
    got=$(tail -n +2 "$out/$file" 2>/dev/null | cut -d, -f1 | tr '\n' ' ')
    [ "$rc" = 0 ] && [ "$got" = "$want " ] && [ "$(ls "$out" | grep -c '^summary')" = 1 ] && ok ||
        bad "${vars[*]} $*: exit $rc, $file: '$got', want '$want': $(ls "$out" 2>&1) $(grep -v warning "$dir/err")"
}
# refused WANT VAR=VALUE... [-- cfii sweep options]: exit 2 with WANT in
# the message (a fixed string), nothing run.
refused() {
    local want=$1 vars=()
    shift
    while [ $# -gt 0 ] && [ "$1" != -- ]; do vars+=("$1") && shift; done
    [ $# -gt 0 ] && shift
    env "${clean[@]}" "${vars[@]}" "$cfii" sweep "$scn" -d "$dir/refused" "${axes[@]}" -q "$@" \
        >"$dir/out" 2>"$dir/err"
    local rc=$?
    [ "$rc" = 2 ] && grep -qF -- "$want" "$dir/err" && grep -q "^Try 'cfii --help'.$" "$dir/err" &&
        [ ! -e "$dir/refused" ] && [ ! -s "$dir/out" ] && ok ||
        bad "${vars[*]} $*: exit $rc, want 2 and '$want': $(cat "$dir/err")"
    rm -rf "$dir/refused"
}

# No variable, or a non-array job's values: the whole sweep.
all="r0000 r0001 r0002 r0003 r0004 r0005 r0006 r0007"
runs summary.csv "$all"
runs summary.csv "$all" SGE_TASK_ID=undefined SGE_TASK_FIRST=undefined SGE_TASK_LAST=undefined \
    SGE_TASK_STEPSIZE=undefined
runs summary.csv "$all" LSB_JOBINDEX=0 LSB_JOBINDEX_END=0
runs summary.csv "$all" PBS_ARRAY_INDEX= FLUX_JOB_CC=

# SLURM: --array=1-7:2, task 5 is the third of four.
runs summary-shard-3-of-4.csv "r0002 r0006" SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_MIN=1 \
    SLURM_ARRAY_TASK_MAX=7 SLURM_ARRAY_TASK_STEP=2 SLURM_ARRAY_TASK_COUNT=4

# PBS Pro and OpenPBS: the index, and --shards for the rest.
runs summary-shard-4-of-4.csv "r0003 r0007" PBS_ARRAY_INDEX=3 -- --shards 4
runs summary-shard-1-of-4.csv "r0000 r0004" PBS_ARRAY_INDEX=0 -- --shards 4
runs summary-shard-8-of-8.csv "r0007" PBS_ARRAY_INDEX=8 -- --shards 1-8
runs summary-shard-3-of-4.csv "r0002 r0006" PBS_ARRAY_INDEX=5 -- --shards 1-7:2
# qsub -J 1-8:2 ends at 7 (PBS's reading: the indices up to LAST).
runs summary-shard-4-of-4.csv "r0003 r0007" PBS_ARRAY_INDEX=7 -- --shards 1-8:2
# Torque.
runs summary-shard-1-of-2.csv "r0000 r0002 r0004 r0006" PBS_ARRAYID=0 -- --shards 2
runs summary-shard-2-of-3.csv "r0001 r0004 r0007" PBS_ARRAYID=11 -- --shards 10-12

# Grid Engine: qsub -t 1-7:2, task 3 is the second of four.
runs summary-shard-2-of-4.csv "r0001 r0005" SGE_TASK_ID=3 SGE_TASK_FIRST=1 SGE_TASK_LAST=7 \
    SGE_TASK_STEPSIZE=2
runs summary-shard-4-of-4.csv "r0003 r0007" SGE_TASK_ID=4 SGE_TASK_FIRST=1 SGE_TASK_LAST=4 \
    SGE_TASK_STEPSIZE=1
# A last index past the last task's (qsub -t 1-8:2) and a matching --shards.
runs summary-shard-4-of-4.csv "r0003 r0007" SGE_TASK_ID=7 SGE_TASK_FIRST=1 SGE_TASK_LAST=8 \
    SGE_TASK_STEPSIZE=2 -- --shards 1-8:2

# LSF: the index, the last index and the step; the first is 1 unless
# --shards says how many tasks there are.
runs summary-shard-2-of-4.csv "r0001 r0005" LSB_JOBINDEX=2 LSB_JOBINDEX_END=4 LSB_JOBINDEX_STEP=1
runs summary-shard-4-of-4.csv "r0003 r0007" LSB_JOBINDEX=7 LSB_JOBINDEX_END=7 LSB_JOBINDEX_STEP=2
runs summary-shard-2-of-4.csv "r0001 r0005" LSB_JOBINDEX=6 LSB_JOBINDEX_END=8 LSB_JOBINDEX_STEP=1 \
    -- --shards 4
runs summary-shard-1-of-2.csv "r0000 r0002 r0004 r0006" LSB_JOBINDEX=3 LSB_JOBINDEX_END=5 -- \
    --shards 3-5:2

# Flux: flux submit --cc=1-4.
runs summary-shard-1-of-4.csv "r0000 r0004" FLUX_JOB_CC=1 -- --shards 1-4
runs summary-shard-2-of-2.csv "r0001 r0003 r0005 r0007" FLUX_JOB_CC=1 -- --shards 2

# HTCondor: --shard-index $(Process) --shards N, 0-based; it and --shard
# override whatever the environment says.
runs summary-shard-3-of-4.csv "r0002 r0006" -- --shard-index 2 --shards 4
runs summary-shard-3-of-4.csv "r0002 r0006" SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_TASK_COUNT=2 \
    PBS_ARRAY_INDEX=x -- --shard-index 2 --shards 4
runs summary-shard-2-of-4.csv "r0001 r0005" SGE_TASK_ID=x LSB_JOBINDEX=3 -- --shard 2/4

# The values refused, with the variables named.
refused "PBS_ARRAY_INDEX=3: PBS does not say how many tasks its array has; give --shards N" \
    PBS_ARRAY_INDEX=3
refused "PBS_ARRAYID=3: Torque does not say" PBS_ARRAYID=3
refused "FLUX_JOB_CC=0: Flux does not say" FLUX_JOB_CC=0
refused "PBS_ARRAY_INDEX=4 is not one of the array's indices 0, 1, ... (4 tasks); for the indices 1 to 4 give --shards 1-4" \
    PBS_ARRAY_INDEX=4 -- --shards 4
refused "PBS_ARRAY_INDEX=2 is not one of the array's indices 1, 3, ... (4 tasks)" \
    PBS_ARRAY_INDEX=2 -- --shards 1-7:2
refused "PBS_ARRAY_INDEX=9 is not one of the array's indices 1, 2, ... (8 tasks)" \
    PBS_ARRAY_INDEX=9 -- --shards 1-8
for v in " 3" -1 3x +3 abc 2147483648 99999999999999999999; do
    refused "PBS_ARRAY_INDEX=$v is not a whole number from 0 to 2147483647" "PBS_ARRAY_INDEX=$v" -- \
        --shards 4
done
refused "PBS_ARRAYID=1.5 is not a whole number" PBS_ARRAYID=1.5 -- --shards 4
refused "FLUX_JOB_CC=-1 is not a whole number" FLUX_JOB_CC=-1 -- --shards 4
refused "SGE_TASK_ID=4, SGE_TASK_FIRST=1, SGE_TASK_LAST=7, SGE_TASK_STEPSIZE=2: SGE_TASK_ID=4 is not one of the array's indices 1, 3, ... (4 tasks)" \
    SGE_TASK_ID=4 SGE_TASK_FIRST=1 SGE_TASK_LAST=7 SGE_TASK_STEPSIZE=2
refused "the last index 1 is below the first, 5" SGE_TASK_ID=3 SGE_TASK_FIRST=5 SGE_TASK_LAST=1
refused "SGE_TASK_STEPSIZE=0 is not a step" SGE_TASK_ID=3 SGE_TASK_FIRST=1 SGE_TASK_LAST=7 \
    SGE_TASK_STEPSIZE=0
refused "SGE_TASK_FIRST=x is not a whole number" SGE_TASK_ID=3 SGE_TASK_FIRST=x SGE_TASK_LAST=7
refused "SGE_TASK_ID=3, SGE_TASK_FIRST=1: SGE_TASK_LAST is not set" SGE_TASK_ID=3 SGE_TASK_FIRST=1 \
    SGE_TASK_LAST=undefined
refused "SGE_TASK_ID=3, SGE_TASK_FIRST=1: SGE_TASK_LAST is not set" SGE_TASK_ID=3 SGE_TASK_FIRST=1
refused "--shards 1-8 says the array's step is 1, SGE_TASK_STEPSIZE says 2" SGE_TASK_ID=3 \
    SGE_TASK_FIRST=1 SGE_TASK_LAST=7 SGE_TASK_STEPSIZE=2 -- --shards 1-8
refused "--shards 0-3 says the array's first index is 0, SGE_TASK_FIRST says 1" SGE_TASK_ID=3 \
    SGE_TASK_FIRST=1 SGE_TASK_LAST=4 -- --shards 0-3
refused "--shards 3 says the array's number of tasks is 3, SLURM_ARRAY_TASK_COUNT says 2" \
    SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2 -- --shards 3
refused "SGE_TASK_ID=9, SGE_TASK_FIRST=1, SGE_TASK_LAST=8: SGE_TASK_ID=9 is not one" SGE_TASK_ID=9 \
    SGE_TASK_FIRST=1 SGE_TASK_LAST=8
refused "LSB_JOBINDEX=4, LSB_JOBINDEX_END=7, LSB_JOBINDEX_STEP=2: LSB_JOBINDEX=4 is not one of the array's indices 1, 3" \
    LSB_JOBINDEX=4 LSB_JOBINDEX_END=7 LSB_JOBINDEX_STEP=2
refused "LSB_JOBINDEX_END=abc is not a whole number" LSB_JOBINDEX=2 LSB_JOBINDEX_END=abc
refused "LSB_JOBINDEX=2: LSB_JOBINDEX_END is not set" LSB_JOBINDEX=2
refused "the array cannot have 6 tasks 2 apart up to 8" LSB_JOBINDEX=2 LSB_JOBINDEX_END=8 \
    LSB_JOBINDEX_STEP=2 -- --shards 6
refused "FLUX_JOB_CC=9, --shards 1-8: FLUX_JOB_CC=9 is not one of" FLUX_JOB_CC=9 -- --shards 1-8
refused "the array's indices 1 to 5 are not 3 tasks 1 apart" SLURM_ARRAY_TASK_ID=5 \
    SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=5 SLURM_ARRAY_TASK_COUNT=3
refused "--shard-index 4, --shards 4: --shard-index 4 is not one of the array's indices 0, 1, ... (4 tasks); for the indices 1 to 4 give --shards 1-4" \
    -- --shard-index 4 --shards 4

# The options' own values and combinations.
for v in 0 1000001 "" " 4" +4 4x 5-3 1-5:0 1-5: -5 1- "1 -5" +1-5 1-+5 1-5:+2 1-2147483648 \
    2147483648-2147483649 1-5:2:2 a-b; do
    refused "--shards $v: expected N (1 to 1000000: the indices 0 to N - 1) or FIRST-LAST[:STEP]" -- \
        --shard-index 0 --shards "$v"
done
refused "--shards 0-2000000: 2000001 tasks are more shares than a sweep takes (1000000)" -- \
    --shard-index 0 --shards 0-2000000
for v in -1 x "" " 1" +1 2147483648 18446744073709551617; do
    refused "--shard-index $v: expected a whole number from 0 to 2147483647" -- --shard-index "$v" \
        --shards 4
done
refused "--shard-index needs --shards" -- --shard-index 1
refused "--shards 4 needs the task's index, and none of SLURM_ARRAY_TASK_ID, PBS_ARRAY_INDEX, PBS_ARRAYID, SGE_TASK_ID, LSB_JOBINDEX, FLUX_JOB_CC is set" \
    -- --shards 4
refused "--shards 4 needs the task's index" LSB_JOBINDEX=0 SGE_TASK_ID=undefined -- --shards 4
refused "--shard I/N is the share itself: give it without --shards and --shard-index" -- \
    --shard 1/2 --shards 2
refused "--shard I/N is the share itself" -- --shard 1/2 --shard-index 0 --shards 2

# Two schedulers' variables at once, each pair: refused, both named (the
# values too, cut short).
vars=(SLURM_ARRAY_TASK_ID:SLURM PBS_ARRAY_INDEX:PBS PBS_ARRAYID:Torque SGE_TASK_ID:"Grid Engine"
    LSB_JOBINDEX:LSF FLUX_JOB_CC:Flux)
for ((a = 0; a < ${#vars[@]}; a++)); do
    for ((b = a + 1; b < ${#vars[@]}; b++)); do
        va=${vars[a]%%:*} na=${vars[a]#*:} vb=${vars[b]%%:*} nb=${vars[b]#*:}
        refused "$va=1 ($na) and $vb=2 ($nb) are both set: whose array this task is in cannot be told; give --shard I/N, or --shard-index I and --shards" \
            "$va=1" "$vb=2" -- --shards 4
    done
done
refused "SLURM_ARRAY_TASK_ID=$(printf 'x%.0s' $(seq 40)) (SLURM) and SGE_TASK_ID=2 (Grid Engine)" \
    "SLURM_ARRAY_TASK_ID=$(printf 'x%.0s' $(seq 200))" SGE_TASK_ID=2
# Unset, empty, "undefined" and LSF's 0 are no array: one scheduler left.
runs summary-shard-2-of-2.csv "r0001 r0003 r0005 r0007" SLURM_ARRAY_TASK_ID=1 \
    SLURM_ARRAY_TASK_COUNT=2 SGE_TASK_ID=undefined LSB_JOBINDEX=0 PBS_ARRAY_INDEX= FLUX_JOB_CC=
finish
