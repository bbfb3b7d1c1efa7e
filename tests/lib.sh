# Helpers of the shell tests (sourced): counters, an exit-status check, the
# closing line, and summaries without their wall-time column. The caller sets
# $dir to a temporary folder first.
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
