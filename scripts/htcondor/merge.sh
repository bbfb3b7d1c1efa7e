#!/bin/bash
# The executable of the merge job that scripts/htcondor/submit.sh submits
# (the DAG's second node, after every shard has succeeded):
#
#   merge.sh CLUSTER
#
# runs `cfii merge OUTDIR` (which writes OUTDIR/summary.csv) with its output
# in OUTDIR/merge_CLUSTER.log, and leaves its exit status in merge.status in
# the job's folder (WAIT=1 of submit.sh reads it). The program, the folder
# to run in and OUTDIR come from cfii.args (sweep.sh).
set -uo pipefail
if [ $# -ne 1 ]; then
    echo "usage: $0 CLUSTER (with cfii.args in the current folder)" >&2
    exit 2
fi
mapfile -d '' -t args <cfii.args
if [ ${#args[@]} -lt 4 ]; then
    echo "$0: cfii.args holds ${#args[@]} items, not CFII, a folder, SCENARIO and OUTDIR" >&2
    exit 2
fi
here=$PWD
(cd "${args[1]}" && exec >"${args[3]}/merge_$1.log" 2>&1 && exec "${args[0]}" merge -- "${args[3]}")
rc=$?
echo "$rc" >"$here/merge.status"
exit "$rc"
