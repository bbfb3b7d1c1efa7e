#!/usr/bin/env bash
# A real Grid Engine on this machine: installs Debian's gridengine-master,
# gridengine-exec and gridengine-client when they are missing (without
# letting their scripts configure a cluster or start a daemon), makes a
# one-host cluster with all its files in a temporary folder (its own
# SGE_ROOT, classic spooling, ports 16444 and 16445), starts sge_qmaster and
# sge_execd, submits scripts/gridengine/submit.sh with WAIT=1 (a 4-task
# array of scripts/gridengine/sweep.sge running cfii sweep --jobs 1, and a
# merge job held until it ends) over a 16-run sweep of Example 1 into a
# folder named out$(touch X)"`$\, and checks that the merged summary equals
# the one of `cfii sweep --jobs 2` of the same sweep and that nothing in the
# folder's name ran. Every daemon it started is stopped by its PID. Needs
# root. When the packages cannot be installed it says so and is skipped
# (exit 77).
#   tests/gridengine.sh CFII SOURCE_DIR
set -u
cfii=$(readlink -f "$1")
src=$(readlink -f "$2")
. "$src/tests/lib.sh"

ge=/usr/lib/gridengine
if [ ! -x $ge/sge_qmaster ] || [ ! -x $ge/sge_execd ] || [ ! -x $ge/qsub ]; then
    echo "gridengine: installing gridengine-master, gridengine-exec and gridengine-client"
    export DEBIAN_FRONTEND=noninteractive
    # No cluster in /var/lib/gridengine; no daemon started by the packages'
    # scripts (a policy-rc.d that forbids it, for the install only, unless
    # the machine has its own).
    printf '%s\n' "gridengine-common shared/gridengineconfig boolean false" \
        "gridengine-common shared/gridenginecell string default" \
        "gridengine-common shared/gridenginemaster string localhost" | debconf-set-selections
    policy=
    if [ ! -e /usr/sbin/policy-rc.d ]; then
        policy=/usr/sbin/policy-rc.d
        printf '#!/bin/sh\nexit 101\n' >$policy && chmod 755 $policy
    fi
    { apt-get update -qq && apt-get install -y -qq gridengine-master gridengine-exec gridengine-client; } \
        >/dev/null 2>&1
    installed=$?
    [ -n "$policy" ] && rm -f $policy
    if [ $installed != 0 ] || [ ! -x $ge/sge_qmaster ]; then
        echo "gridengine: cannot install the Grid Engine packages (apt-get failed): skipped"
        exit 77
    fi
fi
getent hosts localhost >/dev/null || { bad "localhost does not resolve (no /etc/hosts?)"; finish; }

tmp=$(mktemp -d /tmp/cfii-ge.XXXXXX)
chmod 755 "$tmp"
export SGE_ROOT="$tmp/root" SGE_CELL=default SGE_QMASTER_PORT=16444 SGE_EXECD_PORT=16445
unset SGE_ARCH
common=$SGE_ROOT/default/common
spool=$tmp/spool
pidfiles=("$spool/qmaster/qmaster.pid" "$spool/execd/localhost/execd.pid")
stop() {
    local f pid alive
    for f in "${pidfiles[@]}"; do
        [ -s "$f" ] && kill -TERM "$(cat "$f")" 2>/dev/null
    done
    # sge_qmaster's controlled shutdown takes several seconds; one that
    # has not ended after a minute is killed.
    for _ in $(seq 600); do
        alive=0
        for f in "${pidfiles[@]}"; do
            [ -s "$f" ] && kill -0 "$(cat "$f")" 2>/dev/null && alive=1
        done
        [ "$alive" = 0 ] && break
        sleep 0.1
    done
    for f in "${pidfiles[@]}"; do
        if [ -s "$f" ] && pid=$(cat "$f") && kill -0 "$pid" 2>/dev/null; then
            echo "gridengine: $(basename "$f" .pid) $pid did not end on SIGTERM: killed"
            kill -KILL "$pid"
        fi
    done
    cd /
    rm -rf "$tmp"
}
trap stop EXIT

# The cell: SGE_ROOT's tools from the packages, the bootstrap file, one name
# (localhost) for every name of this host (Grid Engine refuses a client
# whose address resolves to another name than the one it gives).
mkdir -p "$common" "$spool/qmaster/job_scripts" "$spool/execd"
for d in util bin lib utilbin; do ln -s "/var/lib/gridengine/$d" "$SGE_ROOT/$d"; done
cat >"$common/bootstrap" <<EOF
admin_user              sgeadmin
default_domain          none
ignore_fqdn             true
spooling_method         classic
spooling_lib            libspoolc
spooling_params         $common;$spool/qmaster
binary_path             /usr/sbin
qmaster_spool_dir       $spool/qmaster
security_mode           none
listener_threads        2
worker_threads          2
scheduler_threads       1
EOF
echo localhost >"$common/act_qmaster"
echo "localhost $(hostname 2>/dev/null) $(hostname -f 2>/dev/null) $($ge/gethostname -name 2>/dev/null)" \
    >"$common/host_aliases"
# The global configuration: spool and mail here, root's jobs allowed, load
# reports every 2 s.
sed -e "s#^execd_spool_dir .*#execd_spool_dir $spool/execd#" -e "s#^mailer .*#mailer /bin/true#" \
    -e "s#^min_uid .*#min_uid 0#" -e "s#^min_gid .*#min_gid 0#" \
    -e "s#^load_report_time .*#load_report_time 00:00:02#" \
    /usr/share/gridengine/default-configuration >"$tmp/configuration"
chown -R sgeadmin:sgeadmin "$SGE_ROOT/default" "$spool"
admin() { runuser -u sgeadmin -- env SGE_ROOT="$SGE_ROOT" SGE_CELL=default "$@"; }
{ admin $ge/spoolinit classic libspoolc "$common;$spool/qmaster" init &&
    admin $ge/spooldefaults configuration "$tmp/configuration" &&
    admin $ge/spooldefaults complexes /usr/share/gridengine/util/resources/centry &&
    admin $ge/spooldefaults usersets /usr/share/gridengine/util/resources/usersets &&
    admin $ge/spooldefaults managers sgeadmin root; } >"$tmp/init.log" 2>&1 && ok ||
    { bad "the cell: $(cat "$tmp/init.log")"; finish; }

$ge/sge_qmaster || { bad "sge_qmaster did not start: $(tail -5 "$spool/qmaster/messages")"; finish; }
for _ in $(seq 100); do $ge/qconf -sh >/dev/null 2>&1 && break; sleep 0.1; done
$ge/qconf -sh >/dev/null 2>&1 && ok || { bad "qmaster does not answer: $(tail -5 "$spool/qmaster/messages")"; finish; }
# A submit and exec host, a queue of 2 slots, a scheduler that runs every
# second and on each submission and end.
printf '%s\n' "hostname localhost" "load_scaling NONE" "complex_values NONE" "user_lists NONE" \
    "xuser_lists NONE" "projects NONE" "xprojects NONE" "usage_scaling NONE" "report_variables NONE" \
    >"$tmp/exechost"
$ge/qconf -sq | sed -e 's/^qname .*/qname all.q/' -e 's/^hostlist .*/hostlist localhost/' \
    -e 's/^slots .*/slots 2/' -e 's#^shell .*#shell /bin/bash#' -e 's/^pe_list .*/pe_list NONE/' \
    -e 's/^load_thresholds .*/load_thresholds NONE/' >"$tmp/queue"
$ge/qconf -ssconf | sed -e 's/^schedule_interval .*/schedule_interval 0:0:1/' \
    -e 's/^flush_submit_sec .*/flush_submit_sec 1/' -e 's/^flush_finish_sec .*/flush_finish_sec 1/' \
    -e 's/^job_load_adjustments .*/job_load_adjustments NONE/' \
    -e 's/^load_adjustment_decay_time .*/load_adjustment_decay_time 0:0:0/' >"$tmp/sconf"
{ $ge/qconf -as localhost && $ge/qconf -Ae "$tmp/exechost" && $ge/qconf -Aq "$tmp/queue" &&
    $ge/qconf -Msconf "$tmp/sconf"; } >"$tmp/qconf.log" 2>&1 && ok ||
    { bad "qconf: $(cat "$tmp/qconf.log")"; finish; }
$ge/sge_execd || { bad "sge_execd did not start"; finish; }
# Until the queue instance has a load (its execd reported) and no state.
for _ in $(seq 300); do
    $ge/qstat -f 2>/dev/null | grep -Eq '^all\.q@localhost +[A-Z]+ +0/0/2 +[0-9.]+ +[a-z0-9-]+ *$' && break
    sleep 0.1
done
$ge/qstat -f | grep -Eq '^all\.q@localhost +[A-Z]+ +0/0/2 +[0-9.]+ +[a-z0-9-]+ *$' && ok ||
    { bad "the queue is not ready: $($ge/qstat -f 2>&1) $(tail -5 "$spool/execd/localhost/messages" 2>&1)"; finish; }

scn="$src/scenarios/example1.yaml"
axes=(--set time.end=10 --grid controller.defaults.k=4,5,6,7 --grid controller.defaults.eps=1.5,1.8,2.1,2.4)
out='out$(touch X)"`$\'
mkdir -p "$tmp/work"
cd "$tmp/work" || finish
# WAIT=1: qsub -sync y returns when the merge job has ended, with its
# status. Meanwhile a job in an error state, or the queue in one (its execd
# gone, an error, disabled), fails the test at once (and ends submit.sh).
CFII="$cfii" WAIT=1 "$src/scripts/gridengine/submit.sh" 4 "$scn" "$out" "${axes[@]}" \
    >"$tmp/submit.log" 2>&1 &
submit=$!
while kill -0 $submit 2>/dev/null; do
    jobs_bad=$($ge/qstat -u '*' 2>/dev/null | awk 'NR > 2 && $5 ~ /E/')
    queue_bad=$($ge/qstat -f 2>/dev/null | awk '$1 ~ /^all\.q@/ && NF >= 6 && $6 ~ /[uEdcsSC]/')
    if [ -n "$jobs_bad$queue_bad" ]; then
        bad "a job or the queue is in an error state: $jobs_bad $queue_bad $($ge/qstat -f -explain E 2>&1)"
        kill $submit
        break
    fi
    sleep 0.2
done
wait $submit && ok || bad "submit: $(cat "$tmp/submit.log") $($ge/qstat -f 2>&1)"
grep -Eq "^array job [0-9]+, merge job [0-9]+$" "$tmp/submit.log" && ok || bad "submit output: $(cat "$tmp/submit.log")"
[ "$(ls cfii-sweep.o* 2>/dev/null | wc -l)" = 4 ] && ok || bad "not 4 array tasks: $(ls)"
[ "$(ls "$out"/summary-shard-*-of-4.csv 2>/dev/null | wc -l)" = 4 ] && ok || bad "shard summaries: $(ls "$out")"
[ -s "$out/summary.csv" ] && ok || bad "no merged summary: $(cat "$out"/merge_*.log cfii-merge.o* 2>&1)"
grep -q "merged 16 runs into" "$out"/merge_*.log 2>/dev/null && ok || bad "merge log: $(cat "$out"/merge_*.log 2>&1)"
"$cfii" sweep "$scn" -d "$tmp/local" "${axes[@]}" --jobs 2 -q 2>/dev/null || bad "local sweep"
[ "$(strip_wall "$out/summary.csv")" = "$(strip_wall "$tmp/local/summary.csv")" ] && ok ||
    bad "the merged summary differs from the local sweep's"
[ "$(wc -l <"$out/summary.csv")" = 17 ] && ok || bad "rows: $(wc -l <"$out/summary.csv")"
found=$(cd "$tmp" && find . -name X)
[ -z "$found" ] && ok || bad "files made from the folder's name: $found"
finish
