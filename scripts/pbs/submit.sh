#!/usr/bin/env bash
# Submits a cfii sweep to PBS Pro or OpenPBS as a job array of N shards
# (sweep.pbs, qsub -J 0-(N-1)), and a merge job (merge.pbs) that runs once
# every shard has succeeded (-W depend=afterok). Prints the two job ids; the
# merged summary appears as OUTDIR/summary.csv, the merge's log as
# OUTDIR/merge_JOBID.log.
#
#   scripts/pbs/submit.sh N SCENARIO OUTDIR [cfii sweep options...]
#
# N is a whole number, 1 or more (N = 1: one job, not an array, since a PBS
# array has two subjobs or more). Every argument reaches the jobs as an
# argument of their script, as given (qsub -- runs an executable with its
# arguments; no shell reads them again). Extra qsub options (queue, account,
# walltime, -l select=...) go in QSUB_ARGS, split at white space; the cfii
# binary in CFII (default: cfii on the PATH). With WAIT=1 it returns when the
# merge job has ended (-W block=true), with its status.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../submit-args.sh"
submit_args "$@"
shift
# The jobs see the whole environment (-V), CFII with it.
export CFII=${CFII:-cfii}
scenario=$1
outdir=$2
shift 2
array=()
shards=()
if [ "$n" -gt 1 ]; then
    array=(-J "0-$((n - 1))")
    shards=(--shards "$n")
fi
# shellcheck disable=SC2086
job=$(qsub ${QSUB_ARGS:-} -N cfii-sweep -V "${array[@]}" -- "$here/sweep.pbs" "$scenario" \
    "$outdir" "${shards[@]}" "$@")
wait_flag=()
[ "${WAIT:-0}" = 1 ] && wait_flag=(-W block=true)
# shellcheck disable=SC2086
merge=$(qsub ${QSUB_ARGS:-} -N cfii-merge -V "${wait_flag[@]}" -W depend=afterok:"$job" \
    -- "$here/merge.pbs" "$outdir")
echo "array job $job, merge job $merge"
