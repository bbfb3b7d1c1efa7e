#!/usr/bin/env bash
# Submits a cfii sweep to HTCondor as a DAG of two nodes: a cluster of N
# jobs, one shard each (sweep.sh, cfii sweep --shard-index $(Process)
# --shards N), and a merge job (merge.sh) that runs once every shard has
# succeeded. Prints the DAGMan job's id and the folder of the DAG's files;
# the merged summary appears as OUTDIR/summary.csv, the merge's log as
# OUTDIR/merge_CLUSTER.log.
#
#   scripts/htcondor/submit.sh N SCENARIO OUTDIR [cfii sweep options...]
#
# N is a whole number, 1 or more. The DAG's files go in a new folder
# cfii-condor.XXXXXX in the current one: cfii.dag, sweep.sub, merge.sub, the
# two scripts, the jobs' logs, and cfii.args, which holds the cfii program
# (CFII, default: cfii on the PATH, by its full path), the current folder and
# the arguments, NUL-separated. No argument is written into a submit file
# (HTCondor would read $(...) in it as a macro) or read by a shell. Extra
# submit commands for both kinds of job (request_memory = 2G, requirements
# = ...) go in CONDOR_SUBMIT_LINES, one a line. With WAIT=1 it returns when
# the DAG has ended (condor_wait), with the merge's status (1 when it did
# not run: a shard failed).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../submit-args.sh"
submit_args "$@"
shift
cfii=${CFII:-cfii}
# The program by its full path: a job's PATH may differ.
case $cfii in
*/*) [ "${cfii#/}" != "$cfii" ] || cfii=$PWD/$cfii ;;
*)
    found=$(command -v -- "$cfii") || { echo "$(basename "$0"): no $cfii on the PATH" >&2 && exit 2; }
    cfii=$found
    ;;
esac
jobdir=$(mktemp -d cfii-condor.XXXXXX)
printf '%s\0' "$cfii" "$PWD" "$@" >"$jobdir/cfii.args"
cp "$here/sweep.sh" "$here/merge.sh" "$jobdir/"
# Submit files of fixed text but for N: every name is in cfii.args.
common="universe = vanilla
getenv = true
should_transfer_files = IF_NEEDED
when_to_transfer_output = ON_EXIT
transfer_input_files = cfii.args
request_cpus = 1
log = cfii.log
${CONDOR_SUBMIT_LINES:-}"
cat >"$jobdir/sweep.sub" <<SUB
executable = sweep.sh
arguments = \$(Process) $n \$(request_cpus)
output = sweep_\$(Cluster)_\$(Process).log
error = sweep_\$(Cluster)_\$(Process).log
$common
queue $n
SUB
cat >"$jobdir/merge.sub" <<SUB
executable = merge.sh
arguments = \$(Cluster)
output = merge_\$(Cluster).log
error = merge_\$(Cluster).log
$common
queue
SUB
printf 'JOB sweep sweep.sub\nJOB merge merge.sub\nPARENT sweep CHILD merge\n' >"$jobdir/cfii.dag"
out=$(cd "$jobdir" && condor_submit_dag cfii.dag)
dag=$(sed -n 's/.*submitted to cluster \([0-9][0-9]*\).*/\1/p' <<<"$out" | head -n 1)
[ -n "$dag" ] || { echo "$(basename "$0"): no cluster id in condor_submit_dag's answer: $out" >&2 && exit 1; }
echo "DAG job $dag (the $n shards, then the merge), its files in $PWD/$jobdir"
if [ "${WAIT:-0}" = 1 ]; then
    condor_wait "$jobdir/cfii.dag.dagman.log" >/dev/null
    [ -s "$jobdir/merge.status" ] ||
        { echo "$(basename "$0"): the merge did not run: see $PWD/$jobdir/*.log" >&2 && exit 1; }
    exit "$(cat "$jobdir/merge.status")"
fi
