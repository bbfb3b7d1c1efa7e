# Helpers of the shell tests (sourced): the common start, counters, an
# exit-status check, the closing line, and summaries without their wall-time
# column.

# start_test CFII SOURCE_DIR: the arguments every shell test takes. Sets
# $cfii and $src, and $dir to a temporary folder removed on exit.
start_test() {
    cfii=$1
    src=$2
    dir=$(mktemp -d)
    trap 'rm -rf "$dir"' EXIT
}
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() {
    fail=$((fail + 1))
    echo "FAIL: $*"
}
# expect WANT DESCRIPTION COMMAND...: runs it, stdout to $dir/out, stderr to $dir/err.
expect() {
    local want=$1 what=$2
    shift 2
    "$@" >"$dir/out" 2>"$dir/err"
    local rc=$?
    if [ "$rc" = "$want" ]; then ok; else bad "$what: exit $rc, want $want: $(head -c 400 "$dir/err" "$dir/out")"; fi
}
finish() {
    echo "$pass passed, $fail failed"
    [ "$fail" = 0 ]
    exit $?
}
strip_wall() {
    python3 -c '
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
i = rows[0].index("wall_time_s")
for r in rows: print(",".join(r[:i] + r[i + 1:]))' "$1"
}
# wait_asleep PID: until the process, cfii itself, has its SIGTERM handler
# in place (SigCgt in /proc/PID/status: before that a signal would end it
# at once, not as cfii ends on one) and waits on a FIFO: opening one
# without a partner (wait_for_partner) or reading one without data
# (pipe_read, anon_pipe_read: the kernel's wait channel); or until it has
# ended. Where the kernel shows no wait channel, its sleeping state has to
# do. (A library's constructor may wait on a pipe of its own before main:
# Debian 13's OpenMPI, which its libsundials links, does.)
wait_asleep() {
    local caught wchan
    while kill -0 "$1" 2>/dev/null; do
        caught=$(sed -n 's/^SigCgt:[[:space:]]*//p' "/proc/$1/status" 2>/dev/null)
        wchan=$(cat "/proc/$1/wchan" 2>/dev/null)
        if [ -n "$caught" ] && (((0x$caught >> 14) & 1)); then
            case "$wchan" in
            *pipe* | *fifo* | wait_for_partner) return 0 ;;
            "" | 0) [ "$(sed 's/^.*) \(.\).*/\1/' "/proc/$1/stat" 2>/dev/null)" = S ] && return 0 ;;
            esac
        fi
        sleep 0.01
    done
}

# The sweep tests' helpers (tests/sweep.sh, tests/outputs.sh).
rows_in() { ls "$1/runs" 2>/dev/null | grep -c '\.row$'; }
# hold DIR K...: another process holding runs K... of the sweep in DIR (the
# lock a sweep takes on byte 1 + K of DIR/sweep.lock while it runs K), until
# release. A sweep cannot run them meanwhile, which makes the point where
# a sweep stops exact.
hold() {
    local d=$1
    shift
    mkdir -p "$d"
    rm -f "$d.held"
    python3 -c '
import fcntl, os, sys, time
fd = os.open(sys.argv[1] + "/sweep.lock", os.O_RDWR | os.O_CREAT, 0o644)
for k in sys.argv[3:]:
    fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB, 1, int(k) + 1)
open(sys.argv[2], "w").close()
while True:
    time.sleep(3600)' "$d" "$d.held" "$@" &
    holder=$!
    while [ ! -e "$d.held" ] && kill -0 "$holder" 2>/dev/null; do sleep 0.01; done
}
release() {
    kill "$holder" 2>/dev/null
    wait "$holder" 2>/dev/null
}
# wait_rows DIR N PID: until DIR holds N rows, or PID has ended.
wait_rows() {
    while [ "$(rows_in "$1")" -lt "$2" ] && kill -0 "$3" 2>/dev/null; do sleep 0.01; done
}
# wait_wchan PID REGEX: until the process sleeps in a kernel function that
# REGEX matches (its wait channel: a FIFO's open or read, an fcntl lock), or
# has ended.
wait_wchan() {
    while kill -0 "$1" 2>/dev/null; do
        [[ "$(cat "/proc/$1/wchan" 2>/dev/null)" =~ $2 ]] && return 0
        sleep 0.01
    done
}
