#!/usr/bin/env bash
# A real SLURM cluster on this machine: installs slurm-wlm and munge when they
# are missing, starts munged, slurmctld and slurmd on localhost with all their
# files in a temporary folder, submits scripts/slurm/submit.sh (a 4-task array
# of scripts/slurm/sweep.sbatch and a dependent merge job) over a 16-run
# sweep of Example 1, waits, and checks that the merged summary equals the one
# of `cfii sweep --jobs 2` of the same sweep. Every daemon it started is
# stopped by its PID. Needs root (CI and the developers' machines are).
#   tests/slurm.sh CFII SOURCE_DIR
set -u
cfii=$(readlink -f "$1")
src=$(readlink -f "$2")
. "$src/tests/lib.sh"

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    echo "slurm: installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    { apt-get update -qq && apt-get install -y -qq slurm-wlm munge; } >/dev/null 2>&1 ||
        { bad "cannot install slurm-wlm and munge"; finish; }
fi
[ -r /etc/munge/munge.key ] || { bad "no /etc/munge/munge.key"; finish; }
getent hosts localhost >/dev/null || { bad "localhost does not resolve (no /etc/hosts?)"; finish; }

tmp=$(mktemp -d /tmp/cfii-slurm.XXXXXX)
chmod 755 "$tmp"
pids=()
stop() {
    for f in "$tmp/slurmd.pid" "$tmp/slurmctld.pid" "$tmp/munge/munged.pid"; do
        [ -s "$f" ] && kill -TERM "$(cat "$f")" 2>/dev/null
    done
    for _ in $(seq 50); do
        alive=0
        for f in "$tmp/slurmd.pid" "$tmp/slurmctld.pid" "$tmp/munge/munged.pid"; do
            [ -s "$f" ] && kill -0 "$(cat "$f")" 2>/dev/null && alive=1
        done
        [ "$alive" = 0 ] && break
        sleep 0.1
    done
    rm -rf "$tmp"
}
trap stop EXIT

# munge, as the munge user, everything in the temporary folder.
# The socket's folder must be open to all; the log and seed folder only to munge.
mkdir -p "$tmp/munge" "$tmp/munge-lib"
chown munge:munge "$tmp/munge" "$tmp/munge-lib"
chmod 755 "$tmp/munge"
chmod 700 "$tmp/munge-lib"
sock="$tmp/munge/munge.socket"
runuser -u munge -- munged --socket="$sock" --pid-file="$tmp/munge/munged.pid" \
    --log-file="$tmp/munge-lib/munged.log" --seed-file="$tmp/munge-lib/munged.seed" \
    --key-file=/etc/munge/munge.key || { bad "munged did not start"; finish; }
for _ in $(seq 50); do munge -S "$sock" -n 2>/dev/null | unmunge -S "$sock" 2>/dev/null | grep -q "STATUS: *Success" && break; sleep 0.1; done
munge -S "$sock" -n | unmunge -S "$sock" | grep -q "STATUS: *Success" && ok || { bad "munge does not answer"; finish; }

mkdir -p "$tmp/state" "$tmp/spool"
cat >"$tmp/slurm.conf" <<CONF
ClusterName=cfii
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=sched_min_interval=100000
MailProg=/bin/true
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
MinJobAge=4
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=1000
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -f "$SLURM_CONF" || { bad "slurmctld did not start"; finish; }
slurmd -N localhost -f "$SLURM_CONF" || { bad "slurmd did not start: $(tail -5 "$tmp/slurmd.log" 2>/dev/null)"; finish; }
for _ in $(seq 100); do [ "$(sinfo -h -o %T 2>/dev/null)" = idle ] && break; sleep 0.1; done
[ "$(sinfo -h -o %T)" = idle ] && ok || { bad "the node is not idle: $(sinfo -h -o %T) $(tail -5 "$tmp/slurmctld.log")"; finish; }

scn="$src/scenarios/example1.yaml"
axes=(--set time.end=10 --grid controller.defaults.k=4,5,6,7 --grid controller.defaults.eps=1.5,1.8,2.1,2.4)
out="$tmp/out"
mkdir -p "$out"
cd "$tmp"
CFII="$cfii" "$src/scripts/slurm/submit.sh" 4 "$scn" "$out" "${axes[@]}" >"$tmp/submit.log" 2>&1 &&
    ok || { bad "submit: $(cat "$tmp/submit.log")"; finish; }
# Wait for the jobs to leave the queue; a job that cannot run (node down or
# drained) fails the test at once. The 10-minute cap only guards against a
# hang: these jobs take seconds.
for _ in $(seq 3000); do
    q=$(squeue -h -o "%T %r" 2>/dev/null)
    [ -z "$q" ] && break
    if echo "$q" | grep -Eq "Down|Drained|NotAvail|Nodes required"; then
        bad "a job cannot run: $q $(sinfo -h -o '%T %E')"
        finish
    fi
    sleep 0.2
done
[ -z "$(squeue -h 2>/dev/null)" ] && ok || { bad "the jobs did not end: $(squeue -h)"; finish; }
grep -q "array job" "$tmp/submit.log" && ok || bad "submit output: $(cat "$tmp/submit.log")"
ls "$tmp"/cfii-sweep_*_*.log >/dev/null 2>&1 && [ "$(ls "$tmp"/cfii-sweep_*_*.log | wc -l)" = 4 ] && ok || bad "not 4 array tasks: $(ls "$tmp")"
[ "$(ls "$out"/summary-shard-*-of-4.csv 2>/dev/null | wc -l)" = 4 ] && ok || bad "shard summaries: $(ls "$out")"
[ -s "$out/summary.csv" ] && ok || bad "no merged summary: $(cat "$out"/merge_*.log 2>/dev/null)"

"$cfii" sweep "$scn" -d "$tmp/local" "${axes[@]}" --jobs 2 -q || bad "local sweep"
[ "$(strip_wall "$out/summary.csv")" = "$(strip_wall "$tmp/local/summary.csv")" ] && ok || bad "the merged summary differs from the local sweep's"
[ "$(wc -l <"$out/summary.csv")" = 17 ] && ok || bad "rows: $(wc -l <"$out/summary.csv")"
cd /
finish
