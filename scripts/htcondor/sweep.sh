#!/bin/bash
# The executable of each job of the cluster that scripts/htcondor/submit.sh
# submits (one shard of a cfii sweep per job):
#
#   sweep.sh PROCESS N CPUS
#
# runs share PROCESS + 1 of N with CPUS runs at once (cfii sweep
# --shard-index PROCESS --shards N). The program, the folder to run in and
# the sweep's arguments come from cfii.args in the job's folder (NUL-
# separated: CFII, the folder submit.sh ran in, SCENARIO, OUTDIR, cfii sweep
# options...), which submit.sh wrote and HTCondor brings along: no argument
# passes through HTCondor's submit language or a shell.
set -euo pipefail
if [ $# -ne 3 ]; then
    echo "usage: $0 PROCESS N CPUS (with cfii.args in the current folder)" >&2
    exit 2
fi
mapfile -d '' -t args <cfii.args
if [ ${#args[@]} -lt 4 ]; then
    echo "$0: cfii.args holds ${#args[@]} items, not CFII, a folder, SCENARIO and OUTDIR" >&2
    exit 2
fi
cd "${args[1]}"
exec "${args[0]}" sweep "${args[2]}" -d "${args[3]}" --shard-index "$1" --shards "$2" \
    --jobs "$3" -q "${args[@]:4}"
