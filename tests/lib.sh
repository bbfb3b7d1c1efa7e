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
