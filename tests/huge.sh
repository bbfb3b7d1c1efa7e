#!/usr/bin/env bash
# Large inputs: a 100 MB scenario (Example 1 with a 100 MB description) loads;
# one with 200000 parameters loads (the loader is linear in its size); 100 MB
# of nested brackets is refused before libyaml sees it (also after an
# apostrophe in a plain scalar; brackets in a comment do not count). Sizes are checked, not times.
#   tests/huge.sh CFII SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
python3 - "$src/scenarios/example1.yaml" "$dir" "$src/tests/data/minimal.yaml" <<'PY'
import sys
base, d = open(sys.argv[1]).read(), sys.argv[2]
with open(f"{d}/big.yaml", "w") as f:
    f.write(base.replace("description:", "description: |\n  " + ("x" * 99 + "\n  ") * 1_000_000 + "\nx_description:", 1).replace("\nx_description:", "\n  end\n#", 1))
with open(f"{d}/params.yaml", "w") as f:
    f.write("parameters:\n" + "".join(f"  p{i}: {i}.5\n" for i in range(200_000)) + base.split("parameters:\n", 1)[1])
with open(f"{d}/garbage.yaml", "wb") as f:
    f.write(b"a: [" * 25_000_000)
# Brackets in a comment at the start of a line are no nesting; an
# apostrophe in a plain scalar (don't) opens no quoted scalar that would
# hide the nesting after it from the depth check.
small = open(sys.argv[3]).read()
with open(f"{d}/comment.yaml", "w") as f:
    f.write("name: comment\n#" + "[" * 20_000 + "\n" + small)
with open(f"{d}/apostrophe.yaml", "w") as f:
    f.write("description: don't nest\nx: " + "[" * 20_000 + "\n" + small)
PY
size=$(stat -c %s "$dir/big.yaml")
[ "$size" -gt 100000000 ] && ok || bad "big.yaml is only $size bytes"
expect 0 "100 MB scenario" "$cfii" check "$dir/big.yaml"
expect 0 "200000 parameters" "$cfii" check "$dir/params.yaml"
expect 3 "100 MB of garbage" "$cfii" check "$dir/garbage.yaml"
grep -q "YAML nested deeper than 10000 levels" "$dir/err" && ok || bad "garbage message: $(head -c 300 "$dir/err")"
expect 0 "brackets in a comment" "$cfii" check "$dir/comment.yaml"
expect 3 "nesting after an apostrophe" "$cfii" check "$dir/apostrophe.yaml"
grep -q "apostrophe.yaml:[0-9]*:[0-9]*: YAML nested deeper than 10000 levels" "$dir/err" && ok || bad "apostrophe message: $(head -c 300 "$dir/err")"
finish
