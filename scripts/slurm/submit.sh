#!/usr/bin/env bash
# Submits a cfii sweep as a SLURM job array of N shards, and a merge job that
# runs once every shard has succeeded (--dependency=afterok). Prints the two
# job ids; the merged summary appears as OUTDIR/summary.csv.
#
#   scripts/slurm/submit.sh N SCENARIO OUTDIR [cfii sweep options...]
#
# Extra sbatch options (partition, account, time) go in SBATCH_ARGS; the cfii
# binary in CFII (default: cfii on the PATH). With WAIT=1 it returns when the
# merge job has ended, with its status.
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: $0 N SCENARIO OUTDIR [cfii sweep options...]" >&2
    exit 2
fi
n=$1
shift
here=$(cd "$(dirname "$0")" && pwd)
cfii=${CFII:-cfii}
outdir=$2
# shellcheck disable=SC2086
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array=0-$((n - 1)) --export=ALL,CFII="$cfii" \
    "$here/sweep.sbatch" "$@")
array=${array%%;*}
wait_flag=()
[ "${WAIT:-0}" = 1 ] && wait_flag=(--wait)
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} "${wait_flag[@]}" --job-name=cfii-merge \
    --dependency=afterok:"$array" --output="$outdir/merge_%j.log" \
    --wrap "\"$cfii\" merge \"$outdir\"")
echo "array job $array, merge job ${merge%%;*}"
