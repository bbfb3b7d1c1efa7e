#!/bin/bash
# The merge job of scripts/slurm/submit.sh: joins the shards of a sweep once
# every task of its array has succeeded.
#
#   sbatch --dependency=afterok:ARRAY_JOB scripts/slurm/merge.sbatch OUTDIR
#
# Runs `cfii merge OUTDIR` (which writes OUTDIR/summary.csv) with its output
# in OUTDIR/merge_JOBID.log. OUTDIR is an argument of this script, never a
# part of a shell command line, so any folder name works. What goes wrong
# before the log is open (OUTDIR missing) is in cfii-merge_JOBID.log in the
# folder the job was submitted from.
#
# Environment: CFII, the cfii binary (default: cfii on the PATH).
#SBATCH --job-name=cfii-merge
#SBATCH --output=cfii-merge_%j.log
set -euo pipefail
if [ $# -ne 1 ] || [ -z "$1" ]; then
    echo "usage: sbatch --dependency=afterok:ARRAY_JOB $0 OUTDIR" >&2
    exit 2
fi
outdir=$1
exec >"$outdir/merge_${SLURM_JOB_ID:-0}.log" 2>&1
exec "${CFII:-cfii}" merge -- "$outdir"
