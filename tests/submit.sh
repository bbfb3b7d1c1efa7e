#!/usr/bin/env bash
# scripts/slurm/submit.sh without a cluster: a fake sbatch first on the PATH
# records each call's arguments (NUL-separated) and environment and prints a
# job id; the test then does what SLURM would: runs the recorded array job's
# script once per task (with SLURM's array variables) and the recorded merge
# job's script, with their recorded arguments, in the folder they were
# submitted from (a --wrap string as sbatch does: by sh -c). The OUTDIR,
# out$(touch X)"`$\, is merged, exactly it, and nothing in its name is run.
# An N that is not a whole number of 1 or more is refused before anything is
# submitted.
#   tests/submit.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
cfii=$(readlink -f "$cfii")
src=$(readlink -f "$src")
submit="$src/scripts/slurm/submit.sh"
mkdir -p "$dir/bin" "$dir/work" "$dir/calls"
cat >"$dir/bin/sbatch" <<'EOF'
#!/bin/bash
# Records argv and the environment of this call, answers a job id.
n=$(($(ls "$CALLS" | grep -c '\.args$') + 1))
printf '%s\0' "$@" >"$CALLS/$n.args"
env -0 >"$CALLS/$n.env"
echo "$((100 + n));cluster"
EOF
chmod +x "$dir/bin/sbatch"
export CALLS="$dir/calls"
# A cfii whose path has a comma (which sbatch's --export list would cut).
mkdir -p "$dir/bin,x"
ln -s "$cfii" "$dir/bin,x/cfii"
run_submit() {
    (cd "$dir/work" && env PATH="$dir/bin:$PATH" CFII="$dir/bin,x/cfii" \
        SBATCH_ARGS="--partition=p1 --account=a1" bash "$submit" "$@") >"$dir/out" 2>"$dir/err"
}

# N refused before anything is submitted.
for n in 0 00 -1 '' abc 1.5 2x ' 2' 99999999 +3; do
    run_submit "$n" "$src/scenarios/example1.yaml" out
    rc=$?
    [ "$rc" = 2 ] && grep -q "usage:" "$dir/err" && ok || bad "N='$n': exit $rc: $(cat "$dir/err")"
    [ -z "$(ls "$dir/calls")" ] && ok || bad "N='$n': sbatch was called"
    rm -f "$dir/calls"/*
done
run_submit 2 "$src/scenarios/example1.yaml" ""
[ $? = 2 ] && [ -z "$(ls "$dir/calls")" ] && ok || bad "an empty OUTDIR: $(cat "$dir/err")"
rm -f "$dir/calls"/*

# job N: the script and its arguments of call N (options are --NAME or
# --NAME=VALUE; the first other argument is the script), its --array,
# --dependency and --wrap, and its environment as the job would see it
# (the submitter's, --export=ALL, then the VAR=VALUE items of --export,
# split at commas as sbatch splits them).
job() {
    local a
    argv=()
    mapfile -d "" -t argv <"$dir/calls/$1.args"
    script=() array="" dependency="" wrap="" exports="" opts_seen=()
    local i=0
    while [ $i -lt ${#argv[@]} ]; do
        a=${argv[i]}
        case $a in
        --array=*) array=${a#--array=} ;;
        --dependency=*) dependency=${a#--dependency=} ;;
        --export=*) exports=${a#--export=} ;;
        --wrap=*) wrap=${a#--wrap=} ;;
        --wrap) i=$((i + 1)) wrap=${argv[i]} ;;
        --*) ;;
        *) script=("${argv[@]:i}") && break ;;
        esac
        opts_seen+=("$a")
        i=$((i + 1))
    done
    jobenv=()
    while IFS= read -r -d '' kv; do jobenv+=("$kv"); done <"$dir/calls/$1.env"
    local item
    IFS=, read -r -a items <<<"$exports"
    for item in "${items[@]}"; do
        case $item in *=*) jobenv+=("$item") ;; esac
    done
}
# run_job N VAR=VALUE...: runs job N's script (or --wrap) as SLURM would.
run_job() {
    local n=$1
    shift
    job "$n"
    if [ -n "$wrap" ]; then
        (cd "$dir/work" && env -i "${jobenv[@]}" "$@" sh -c "$wrap")
    else
        (cd "$dir/work" && env -i "${jobenv[@]}" "$@" bash "${script[@]}")
    fi
}

# A sweep of 3 runs in 2 shards into a folder whose name is shell syntax:
# submitted, its tasks and its merge run as SLURM would run them.
flow() {
    local out=$1
    rm -rf "$dir/calls"/* "$dir/work"/*
    opts=(--set time.end=0.3 --grid 'controller.defaults.k=4,5,6' --set 'controller.defaults.c=[3, 3, 1]')
    run_submit 2 "$src/scenarios/example1.yaml" "$out" "${opts[@]}" && ok || bad "submit: $(cat "$dir/err")"
    grep -qx "array job 101, merge job 102" "$dir/out" && ok || bad "submit's output: $(cat "$dir/out")"
    [ "$(ls "$dir/calls" | grep -c '\.args$')" = 2 ] && ok || bad "sbatch calls: $(ls "$dir/calls")"
    job 1
    [ "$array" = 0-1 ] && ok || bad "the array: '$array'"
    [ "${script[0]:-}" = "$src/scripts/slurm/sweep.sbatch" ] && ok || bad "array script: ${script[*]}"
    want=("$src/scripts/slurm/sweep.sbatch" "$src/scenarios/example1.yaml" "$out" "${opts[@]}")
    [ "${script[*]:1}" = "${want[*]:1}" ] && [ ${#script[@]} = ${#want[@]} ] && ok ||
        bad "array arguments: $(printf '[%s] ' "${script[@]:1}")"
    printf '%s\n' "${opts_seen[@]}" | grep -qx -- "--partition=p1" && ok || bad "SBATCH_ARGS not passed"
    job 2
    [ "$dependency" = afterok:101 ] && ok || bad "the merge's dependency: '$dependency'"
    [ -z "$wrap" ] && ok || bad "the merge job is a --wrap shell string: $wrap"
    [ "${script[0]:-}" = "$src/scripts/slurm/merge.sbatch" ] && [ ${#script[@]} = 2 ] &&
        [ "${script[1]}" = "$out" ] && ok || bad "merge script and arguments: $(printf '[%s] ' "${script[@]}")"

    # What SLURM would run: the two tasks, then the merge.
    for id in 0 1; do
        run_job 1 SLURM_ARRAY_JOB_ID=101 SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=0 \
            SLURM_ARRAY_TASK_MAX=1 SLURM_ARRAY_TASK_COUNT=2 SLURM_JOB_ID=$((103 + id)) \
            >"$dir/task$id.log" 2>&1 && ok || bad "task $id: $(cat "$dir/task$id.log")"
    done
    run_job 2 SLURM_JOB_ID=102 >"$dir/merge.log" 2>&1 && ok || bad "merge job: $(cat "$dir/merge.log")"
    [ -s "$dir/work/$out/summary.csv" ] && [ "$(wc -l <"$dir/work/$out/summary.csv")" = 4 ] && ok ||
        bad "no merged summary of 3 runs in $out: $(ls -A "$dir/work")"
    grep -q "merged 3 runs into" "$dir/work/$out/merge_102.log" 2>/dev/null && ok ||
        bad "merge log: $(cat "$dir/work/$out/merge_102.log" 2>&1)"
    found=$(cd "$dir" && find . -name X -o -name summary.csv | grep -vxF "./work/$out/summary.csv")
    [ -z "$found" ] && ok || bad "files made from the folder's name: $found"
}
flow 'out$(touch X)"`$\'
flow 'out$(touch X)'
finish
