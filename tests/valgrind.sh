#!/usr/bin/env bash
# valgrind memcheck on an end-to-end run of Example 1 (with dense LU, and for
# 2 s with KLU and the timing split), on the chain scenario with 4 subsystems
# (KLU picked by auto) and on every file of the bad-input catalogue
# (tests/data/bad): each must end with its expected exit status, with no
# memory error and nothing definitely lost; and on a sweep's parent and each
# of its forked runs, with nothing lost at all.
#   tests/valgrind.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
if ! command -v valgrind >/dev/null; then
    bad "valgrind is not installed (scripts/setup-debian.sh installs it)"
    finish
fi
vg=(valgrind -q --leak-check=full --errors-for-leak-kinds=definite --error-exitcode=99)
# check FILE WANT [ARGS...]
check() {
    local f=$1 want=$2
    shift 2
    "${vg[@]}" "$cfii" run "$f" -o "$dir/out.csv" -q "$@" >/dev/null 2>"$dir/err"
    local rc=$?
    if [ "$rc" = "$want" ]; then ok; else bad "$(basename "$f"): exit $rc, want $want: $(grep -v '^cfii' "$dir/err" | head -20)"; fi
    rm -f "$dir/out.csv" "$dir/out.csv.partial"
}
check "$src/scenarios/example1.yaml" 0 --summary "$dir/s.json"
check "$src/scenarios/example1.yaml" 0 --set time.end=2 --set solver.linear_solver=klu \
    --set solver.timing=true --summary "$dir/s.json"
python3 "$src/dev/chain-scenario.py" -m 4 -o "$dir/chain.yaml" && ok || bad "chain-scenario.py failed"
check "$dir/chain.yaml" 0 --set time.end=2 --summary "$dir/s.json"
grep -q '"linear_solver": "klu"' "$dir/s.json" && ok || bad "the chain did not use KLU"
for f in "$src"/tests/data/bad/*.yaml; do
    check "$f" "$(sed -n 's/^# expect-status: //p' "$f")"
done
# A sweep: the parent and every forked run (one log per process), with a
# failing run among them. A run's process ends with _exit after its row,
# holding the memory it shares with the parent by fork (the scenario, the
# sweep's arrays): valgrind counts that as "still reachable", which is no
# leak; lost blocks (definite, indirect or possible) and errors are.
"${vg[@]}" --errors-for-leak-kinds=definite,indirect,possible --log-file="$dir/vg.%p" \
    "$cfii" sweep "$src/scenarios/example1.yaml" -d "$dir/sweep" --set time.end=0.5 \
    --grid controller.defaults.k=4,-1,5 --jobs 2 --keep-csv -q 2>"$dir/err"
rc=$?
[ "$rc" = 1 ] && grep -q '^r0001,-1,invalid' "$dir/sweep/summary.csv" && ok || bad "sweep under valgrind: exit $rc: $(cat "$dir/err")"
nlogs=$(ls "$dir"/vg.* | wc -l)
[ "$nlogs" -ge 4 ] && ok || bad "valgrind logs of the sweep: $nlogs, want the parent and 3 runs"
if cat "$dir"/vg.* | grep -q .; then bad "valgrind in the sweep: $(cat "$dir"/vg.* | head -30)"; else ok; fi
finish
