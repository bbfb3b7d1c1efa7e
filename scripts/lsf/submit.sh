#!/usr/bin/env bash
# Submits a cfii sweep to LSF as a job array of N shards (sweep.lsf,
# bsub -J 'cfii-sweep[1-N]'), and a merge job (merge.lsf) that runs once
# every shard has succeeded (-w 'done(ARRAY_JOB)'). Prints the two job ids;
# the merged summary appears as OUTDIR/summary.csv, the merge's log as
# OUTDIR/merge_JOBID.log.
#
#   scripts/lsf/submit.sh N SCENARIO OUTDIR [cfii sweep options...]
#
# N is a whole number, 1 or more. LSF runs a job's command line through a
# shell, so the arguments go in the environment, which the jobs get as it is
# (CFII_SWEEP_ARGC and CFII_SWEEP_ARG1, ... for the array, CFII_MERGE_OUTDIR
# for the merge), and the scripts on bsub's standard input: no shell reads
# any argument again. Extra bsub options (queue, project, -W) go in
# BSUB_ARGS, split at white space; the cfii binary in CFII (default: cfii on
# the PATH). With WAIT=1 it returns when the merge job has ended (bsub -K),
# with its status.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../submit-args.sh"
submit_args "$@"
shift
export CFII=${CFII:-cfii}
outdir=$2
export CFII_SWEEP_ARGC=$#
i=0
for a in "$@"; do
    i=$((i + 1))
    export "CFII_SWEEP_ARG$i=$a"
done
# bsub says "Job <ID> is submitted to queue <Q>."
job_id() { sed -n 's/^Job <\([0-9][0-9]*\)> is submitted.*/\1/p' <<<"$1" | head -n 1; }
# shellcheck disable=SC2086
out=$(bsub ${BSUB_ARGS:-} -J "cfii-sweep[1-$n]" <"$here/sweep.lsf")
array=$(job_id "$out")
[ -n "$array" ] || { echo "$(basename "$0"): no job id in bsub's answer: $out" >&2 && exit 1; }
for ((i = 1; i <= CFII_SWEEP_ARGC; i++)); do unset "CFII_SWEEP_ARG$i"; done
unset CFII_SWEEP_ARGC
wait_flag=()
[ "${WAIT:-0}" = 1 ] && wait_flag=(-K)
# shellcheck disable=SC2086
out=$(CFII_MERGE_OUTDIR=$outdir bsub ${BSUB_ARGS:-} "${wait_flag[@]}" -J cfii-merge \
    -w "done($array)" <"$here/merge.lsf")
echo "array job $array, merge job $(job_id "$out")"
