#!/usr/bin/env bash
# The plot scripts on real runs: every paper figure and the generic plot are
# written, non-empty, 1200 x 900 pixels, each with its PDF.
#   tests/plots.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
py="$src/.venv/bin/python"
if [ ! -x "$py" ]; then
    bad "no $py: run scripts/setup-debian.sh"
    finish
fi
mkdir -p "$dir/csv"
"$cfii" run "$src/scenarios/example1.yaml" -q -o "$dir/csv/example1.csv" && ok || bad "example1"
"$cfii" run "$src/scenarios/example1_nussbaum.yaml" -q -o "$dir/csv/example1_nussbaum.csv"
[ -s "$dir/csv/example1_nussbaum.csv" ] && ok || bad "example1_nussbaum"
"$cfii" run "$src/scenarios/example2_usv.yaml" -q -o "$dir/csv/usv_c1.csv" --set controller.adaptation=lyapunov && ok || bad "usv c1"
"$cfii" run "$src/scenarios/example2_usv.yaml" -q -o "$dir/csv/usv_c2.csv" && ok || bad "usv c2"
"$py" "$src/scripts/paper_figures.py" "$dir/csv" "$dir/fig" >"$dir/log" 2>&1 && ok || bad "paper_figures: $(cat "$dir/log")"
"$py" "$src/scripts/plot.py" "$dir/csv/example1.csv" s1.e s2.e -o "$dir/fig/generic.png" >"$dir/log" 2>&1 && ok || bad "plot.py: $(cat "$dir/log")"
for name in fig2 fig3 fig4 fig5 fig6 usv_path generic; do
    png="$dir/fig/$name.png"
    size=$("$py" - "$png" <<'PY'
import struct, sys
with open(sys.argv[1], "rb") as f:
    head = f.read(24)
assert head[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
print("%dx%d" % struct.unpack(">II", head[16:24]))
PY
)
    [ "$size" = 1200x900 ] && ok || bad "$name.png: size '$size'"
    [ "$(stat -c %s "$png" 2>/dev/null || echo 0)" -gt 20000 ] && ok || bad "$name.png is (nearly) empty"
    [ -s "$dir/fig/$name.pdf" ] && ok || bad "$name.pdf missing"
done
# A missing column is a clear error, not a traceback.
"$py" "$src/scripts/plot.py" "$dir/csv/example1.csv" nosuch -o "$dir/x.png" 2>"$dir/err"
[ $? != 0 ] && grep -q "has no column 'nosuch'" "$dir/err" && ok || bad "missing column: $(cat "$dir/err")"
finish
