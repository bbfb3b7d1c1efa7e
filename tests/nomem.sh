#!/usr/bin/env bash
# Out of memory in the CSV writer's thread, which builds a closed loop of its
# own: with tests/failthread.c preloaded (every allocation outside the
# process's first thread fails), a run exits 6 with the reason, leaves no CSV
# and no .partial, and its summary says so. A run of fewer than 16 rows
# never starts the thread and is not affected.
#   tests/nomem.sh CFII SHIM SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$1" "$3"
shim=$2
scn=$src/scenarios/example1.yaml

expect 6 "writer out of memory" env LD_PRELOAD="$shim" "$cfii" run "$scn" -q -o "$dir/e1.csv" --summary "$dir/e1.json"
grep -q "cannot evaluate the CSV's signals: out of memory" "$dir/err" && ok || bad "message: $(cat "$dir/err")"
[ ! -e "$dir/e1.csv" ] && [ ! -e "$dir/e1.csv.partial" ] && ok || bad "a CSV was left: $(ls "$dir")"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['status'] == 'out of memory' and 'CSV' in d['message'], d" "$dir/e1.json" && ok || bad "summary of the failed run"

expect 0 "a short run needs no writer thread" env LD_PRELOAD="$shim" "$cfii" run "$scn" -q -o "$dir/short.csv" --set time.end=0.1
[ "$(wc -l <"$dir/short.csv")" = 12 ] && ok || bad "short run: $(wc -l <"$dir/short.csv") lines"
finish
