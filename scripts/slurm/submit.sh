#!/usr/bin/env bash
# Submits a cfii sweep as a SLURM job array of N shards (sweep.sbatch), and a
# merge job (merge.sbatch) that runs once every shard has succeeded
# (--dependency=afterok). Prints the two job ids; the merged summary appears
# as OUTDIR/summary.csv, the merge's log as OUTDIR/merge_JOBID.log.
#
#   scripts/slurm/submit.sh N SCENARIO OUTDIR [cfii sweep options...]
#
# N is a whole number, 1 or more. Every argument reaches the jobs as an
# argument of their script, as given (no shell reads it again). Extra sbatch
# options (partition, account, time) go in SBATCH_ARGS, split at white
# space; the cfii binary in CFII (default: cfii on the PATH). With WAIT=1 it
# returns when the merge job has ended, with its status.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../submit-args.sh"
submit_args "$@"
shift
# The jobs see the whole environment (--export=ALL), CFII with it: a value
# in --export's own comma-separated list would be cut at a comma.
export CFII=${CFII:-cfii}
outdir=$2
# shellcheck disable=SC2086
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array=0-$((n - 1)) --export=ALL \
    "$here/sweep.sbatch" "$@")
array=${array%%;*}
wait_flag=()
[ "${WAIT:-0}" = 1 ] && wait_flag=(--wait)
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} "${wait_flag[@]}" --export=ALL \
    --dependency=afterok:"$array" "$here/merge.sbatch" "$outdir")
echo "array job $array, merge job ${merge%%;*}"
