#!/usr/bin/env bash
# Every value of the shipped scenarios, one at a time, given as null (`key:`
# with nothing after it, the way a value gets lost in an edit) and replaced
# by a value of each other kind (a list, a mapping, a quoted string): cfii
# check must accept the file or reject it with exit 3 and a message, never
# crash (a null W of a disturbance used to; the fuzzer found that one, this
# walks all of them).
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
python3 - "$cfii" "$src" "$dir" <<'PY'
import re, subprocess, sys
cfii, src, d = sys.argv[1:4]

REPLACEMENTS = ["", "[1, 2]", "{a: 1}", "'text'"]


def variants(line):
    """Each value on the line (a scalar up to , } or #, or a [...] list)
    replaced by each of REPLACEMENTS."""
    for m in re.finditer(r"(\w+):\s*", line):
        j = m.end()
        if j >= len(line) or line[j] in "{#":
            continue
        k = j
        if line[j] == "[":
            depth = 0
            while k < len(line):
                depth += (line[k] == "[") - (line[k] == "]")
                k += 1
                if depth == 0:
                    break
        else:
            while k < len(line) and line[k] not in ",}#":
                k += 1
        for rp in REPLACEMENTS:
            yield f"{m.group(1)} = {rp or 'null'}", line[:j] + rp + line[k:]

n = bad = 0
for scn in ["scenarios/example1.yaml", "scenarios/example1_nussbaum.yaml",
            "scenarios/example2_usv.yaml", "tests/data/mimo3.yaml", "tests/data/filter.yaml",
            "tests/data/minimal.yaml"]:
    lines = open(f"{src}/{scn}").read().split("\n")
    for i, line in enumerate(lines):
        if line.lstrip().startswith("#"):
            continue
        for key, new in variants(line):
            mod = lines[:i] + [new] + lines[i + 1:]
            path = f"{d}/value.yaml"
            open(path, "w").write("\n".join(mod))
            r = subprocess.run([cfii, "check", path], capture_output=True, text=True)
            n += 1
            ok = (r.returncode == 0 or (r.returncode == 3 and r.stderr.startswith("cfii: "))) and \
                "Sanitizer" not in r.stderr and "runtime error" not in r.stderr
            if not ok:
                bad += 1
                if bad <= 5:
                    print(f"FAIL: {scn}:{i + 1}: {key}: exit {r.returncode}: "
                          f"{r.stderr.strip()[-300:]}")
print(f"{n} changed values tried, {bad} crashed or failed without a message")
sys.exit(1 if bad or n < 1000 else 0)
PY
rc=$?
[ "$rc" = 0 ] && ok || bad "changed values"
finish
