#!/usr/bin/env bash
# The scale scenario of dev/chain-scenario.py with 5 subsystems (130
# states): solver.linear_solver: auto takes KLU on its sparse Jacobian, every
# subsystem meets its bound (0.05 after 10 s), and the tracking errors agree
# with a run on dense LU and with a tight run (rtol 1e-10).
#   tests/chain.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
python3 "$src/dev/chain-scenario.py" -m 5 -o "$dir/chain.yaml" && ok || bad "chain-scenario.py failed"
expect 0 "chain, defaults" "$cfii" run "$dir/chain.yaml" -q -o "$dir/auto.csv" --summary "$dir/auto.json"
expect 0 "chain, dense LU" "$cfii" run "$dir/chain.yaml" -q -o "$dir/dense.csv" --set solver.linear_solver=dense
expect 0 "chain, tight" "$cfii" run "$dir/chain.yaml" -q -o "$dir/tight.csv" --set solver.rtol=1e-10 \
    --set solver.atol=1e-12 --set solver.max_steps=1000000
python3 - "$dir" <<'PY' && ok || bad "chain: see above"
import csv, json, sys
d = sys.argv[1]
s = json.load(open(f"{d}/auto.json"))["solver"]
assert s["linear_solver"] == "klu", s["linear_solver"]
assert s["jacobian_groups"] < 40, s["jacobian_groups"]          # of 130 columns
assert s["jacobian_nonzeros"] < 0.2 * 130 * 130, s["jacobian_nonzeros"]
rows = {k: list(csv.DictReader(open(f"{d}/{k}.csv"))) for k in ("auto", "dense", "tight")}
cols = [c for c in rows["auto"][0] if c.endswith(".e")]
assert len(cols) == 5
def dev(a, b):
    return max(abs(float(x[c]) - float(y[c])) for x, y in zip(rows[a], rows[b]) for c in cols)
kd, kt = dev("auto", "dense"), dev("auto", "tight")
print(f"chain m=5: {s['jacobian_nonzeros']} entries, {s['jacobian_groups']} groups; "
      f"|e(klu) - e(dense)| <= {kd:.2e}, |e(klu) - e(rtol 1e-10)| <= {kt:.2e}")
assert kd <= 1e-6 and kt <= 1e-5, (kd, kt)
PY
finish
