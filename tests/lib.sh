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
# one_line WANT DESCRIPTION COMMAND...: exit 2, its standard error one line
# that contains WANT (a fixed string), nothing on standard output.
one_line() {
    local want=$1 what=$2
    shift 2
    "$@" >"$dir/out" 2>"$dir/err"
    local rc=$?
    [ "$rc" = 2 ] && [ "$(wc -l <"$dir/err")" = 1 ] && grep -qF -- "$want" "$dir/err" &&
        [ ! -s "$dir/out" ] && ok || bad "$what: exit $rc, want 2 and one line '$want': $(head -c 500 "$dir/err" "$dir/out")"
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
    # Whether this kernel shows wait channels: a sleeping process's is a
    # name. (A running process's is 0 everywhere, so 0 alone says nothing:
    # taking it with a sleeping state for "waits on the FIFO" let SIGTERM
    # come before the wait, at any short sleep on the way there.)
    if [ -z "${wchan_shown-}" ]; then
        sleep 5 &
        local s=$!
        wchan_shown=0
        while kill -0 "$s" 2>/dev/null; do
            wchan=$(cat "/proc/$s/wchan" 2>/dev/null)
            case "$wchan" in
            "" | 0) [ "$(sed 's/^.*) \(.\).*/\1/' "/proc/$s/stat" 2>/dev/null)" = S ] && break ;;
            *) wchan_shown=1 && break ;;
            esac
            sleep 0.01
        done
        kill "$s" 2>/dev/null
        wait "$s" 2>/dev/null
    fi
    while kill -0 "$1" 2>/dev/null; do
        caught=$(sed -n 's/^SigCgt:[[:space:]]*//p' "/proc/$1/status" 2>/dev/null)
        wchan=$(cat "/proc/$1/wchan" 2>/dev/null)
        if [ -n "$caught" ] && (((0x$caught >> 14) & 1)); then
            case "$wchan" in
            *pipe* | *fifo* | wait_for_partner) return 0 ;;
            "" | 0) [ "$wchan_shown" = 0 ] && [ "$(sed 's/^.*) \(.\).*/\1/' "/proc/$1/stat" 2>/dev/null)" = S ] && return 0 ;;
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

# bad_csv_files DIR: writes into DIR files with the header t,e that no
# script can use, one per way (empty, a header only, rows of too few or too
# many fields, a NUL byte, binary, not UTF-8, a huge field, text as a time, a
# folder, missing; /proc/self/mem, which cannot be read, and /dev/zero; a
# file without read permission unless root reads it anyway) and prints, a
# line each, its path, a tab and the part of the message every script gives
# for it (after its name: FILE: reason or FILE:LINE: reason).
bad_csv_files() {
    local d=$1
    mkdir -p "$d"
    : >"$d/empty.csv"
    printf '%s\t%s\n' "$d/empty.csv" "$d/empty.csv: empty, no header row"
    printf 't,e\n' >"$d/header.csv"
    printf '%s\t%s\n' "$d/header.csv" "$d/header.csv: a header but no data rows"
    printf 't,e\n0,1\n1\n2,3\n' >"$d/short-row.csv"
    printf '%s\t%s\n' "$d/short-row.csv" "$d/short-row.csv:3: 1 field, the header has 2"
    printf 't,e\n0,1\n1,2,3\n' >"$d/long-row.csv"
    printf '%s\t%s\n' "$d/long-row.csv" "$d/long-row.csv:3: 3 fields, the header has 2"
    printf 't,e\n0,1\n1,\0\n' >"$d/nul.csv"
    printf '%s\t%s\n' "$d/nul.csv" "$d/nul.csv:3: a NUL byte: not a text file"
    printf '\177ELF\2\1\1\0\0\0\0\0\0\0\0\0\3\0>\0\1\0\0\0' >"$d/binary.csv"
    printf '%s\t%s\n' "$d/binary.csv" "$d/binary.csv:1: a NUL byte: not a text file"
    printf 't,e\n0,1\n1,caf\351\n' >"$d/latin1.csv"
    printf '%s\t%s\n' "$d/latin1.csv" "$d/latin1.csv:3: not UTF-8 text (byte 0xe9 at column 6)"
    { printf 't,e\n0,'; head -c 200000 /dev/zero | tr '\0' 9; printf '\n'; } >"$d/huge-field.csv"
    printf '%s\t%s\n' "$d/huge-field.csv" "$d/huge-field.csv:2: a field longer than 131072 characters"
    printf 't,e\nzero,1\n1,2\n' >"$d/text.csv"
    printf '%s\t%s\n' "$d/text.csv" "$d/text.csv:2: t: 'zero' is not a number"
    mkdir -p "$d/folder.csv"
    printf '%s\t%s\n' "$d/folder.csv" "$d/folder.csv: Is a directory"
    printf '%s\t%s\n' "$d/missing.csv" "$d/missing.csv: No such file or directory"
    if [ -r /proc/self/mem ]; then
        printf '%s\t%s\n' /proc/self/mem "/proc/self/mem:1: cannot read: Input/output error"
    fi
    [ -r /dev/zero ] && printf '%s\t%s\n' /dev/zero "/dev/zero:1: a NUL byte: not a text file"
    printf 't,e\n0,1\n1,2\n' >"$d/unreadable.csv"
    chmod 000 "$d/unreadable.csv"
    if ! cat "$d/unreadable.csv" >/dev/null 2>&1; then
        printf '%s\t%s\n' "$d/unreadable.csv" "$d/unreadable.csv: Permission denied"
    fi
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
