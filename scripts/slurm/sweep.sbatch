#!/bin/bash
# One shard of a cfii sweep per task of a SLURM job array.
#
#   sbatch --array=0-(N-1) scripts/slurm/sweep.sbatch SCENARIO OUTDIR [cfii sweep options...]
#
# Every task runs `cfii sweep SCENARIO -d OUTDIR ...`; cfii reads
# SLURM_ARRAY_TASK_ID, _MIN, _MAX, _STEP and _COUNT (an array with a step, such as
# --array=1-15:2, works too; a list of indices that is no range is refused) and runs
# only its share, with as many runs at once as the task has CPUs. OUTDIR must
# be on a file system every node sees; the tasks write their runs into it side
# by side (one file per run) and each its own summary-shard-I-of-N.csv. A
# task that is requeued or rerun resumes: the runs already finished are
# skipped. Join the shares with `cfii merge OUTDIR` once all tasks are done:
# scripts/slurm/submit.sh submits the array and a merge job that depends on
# it (--dependency=afterok).
#
# Environment: CFII, the cfii binary (default: cfii on the PATH).
#SBATCH --job-name=cfii-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=cfii-sweep_%A_%a.log
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: sbatch --array=0-(N-1) $0 SCENARIO OUTDIR [cfii sweep options...]" >&2
    exit 2
fi
scenario=$1
outdir=$2
shift 2
exec "${CFII:-cfii}" sweep "$scenario" -d "$outdir" --jobs "${SLURM_CPUS_PER_TASK:-1}" -q "$@"
