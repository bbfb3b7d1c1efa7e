#!/usr/bin/env bash
# Submits a cfii sweep to Grid Engine (SGE, UGE, Son of Grid Engine) as an
# array job of N shards (sweep.sge, qsub -t 1-N), and a merge job (merge.sge)
# that waits for it (-hold_jid). Prints the two job ids; the merged summary
# appears as OUTDIR/summary.csv, the merge's log as OUTDIR/merge_JOBID.log.
#
#   scripts/gridengine/submit.sh N SCENARIO OUTDIR [cfii sweep options...]
#
# N is a whole number, 1 or more. Every argument reaches the jobs as an
# argument of their script, as given (no shell reads it again). Extra qsub
# options (queue, project, -l h_rt=...) go in QSUB_ARGS, split at white
# space; the cfii binary in CFII (default: cfii on the PATH). With WAIT=1 it
# returns when the merge job has ended (qsub -sync y), with its status.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../submit-args.sh"
submit_args "$@"
shift
# The jobs see the whole environment (-V), CFII with it.
export CFII=${CFII:-cfii}
outdir=$2
# qsub -terse prints the array's id as ID.1-N:1.
# shellcheck disable=SC2086
array=$(qsub -terse ${QSUB_ARGS:-} -V -t "1-$n" "$here/sweep.sge" "$@")
array=${array%%.*}
wait_flag=()
[ "${WAIT:-0}" = 1 ] && wait_flag=(-sync y)
# With -sync y, qsub prints the id, waits, and exits with the job's status.
# shellcheck disable=SC2086
merge=$(qsub -terse ${QSUB_ARGS:-} -V "${wait_flag[@]}" -hold_jid "$array" "$here/merge.sge" \
    "$outdir")
echo "array job $array, merge job ${merge%%$'\n'*}"
