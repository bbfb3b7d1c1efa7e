#!/usr/bin/env bash
# Every value of the shipped scenarios, one at a time, given as null (`key:`
# with nothing after it, the way a value gets lost in an edit) and replaced
# by a value of each other kind (a list, a mapping, a quoted string): cfii
# check must reject it with exit 3 and a message at that line (or, for a
# value of the key's own kind, such as a new name, at a line that uses the
# old one), or accept it
# where the new value is one of the key's kinds (a list for a list or a gain
# per step, text for a name); never crash (a null W of a disturbance used
# to; the fuzzer found that one, this walks all of them). A lost value
# (null) is refused, never taken for the default.
set -u
. "$(dirname "$0")/lib.sh"
start_test "$@"
python3 - "$cfii" "$src" "$dir" <<'PY'
import re, subprocess, sys
cfii, src, d = sys.argv[1:4]

REPLACEMENTS = ["", "[1, 2]", "{a: 1}", "'text'"]


# The keys that take free text, and the scalar keys that also take a list
# (a gain per step).
TEXT_KEYS = {"name", "description"}
LIST_GAINS = {"k", "c"}


def strip_comment(line):
    """The line without its comment (a # after a blank, outside quotes)."""
    q = None
    for i, ch in enumerate(line):
        if q:
            q = None if ch == q else q
        elif ch in "'\"":
            q = ch
        elif ch == "#" and (i == 0 or line[i - 1] in " \t"):
            return line[:i]
    return line


def must_refuse(key, old, rp):
    """Whether the replacement rp of key's value old must be refused: a
    value lost (null: the default is not taken for it), a mapping where
    none is taken, text where a number, a name or an expression is, a list
    where a scalar is."""
    if rp == "" or rp.startswith("{"):
        return True
    if rp.startswith("'"):
        return key not in TEXT_KEYS
    return not old.startswith("[") and key not in LIST_GAINS


def variants(line):
    """Each value on the line (a scalar up to , } or #, or a [...] list)
    replaced by each of REPLACEMENTS, and whether it must be refused."""
    line = strip_comment(line)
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
            yield (f"{m.group(1)} = {rp or 'null'}", line[:j] + rp + line[k:],
                   must_refuse(m.group(1), line[j:k].strip(), rp))

n = bad = nrefuse = 0
for scn in ["scenarios/example1.yaml", "scenarios/example1_nussbaum.yaml",
            "scenarios/example2_usv.yaml", "tests/data/mimo3.yaml", "tests/data/filter.yaml",
            "tests/data/minimal.yaml"]:
    lines = open(f"{src}/{scn}").read().split("\n")
    for i, line in enumerate(lines):
        if line.lstrip().startswith("#"):
            continue
        for key, new, refuse in variants(line):
            mod = lines[:i] + [new] + lines[i + 1:]
            path = f"{d}/value.yaml"
            open(path, "w").write("\n".join(mod))
            r = subprocess.run([cfii, "check", path], capture_output=True, text=True)
            n += 1
            nrefuse += refuse
            ok = ((r.returncode == 0 and not refuse) or
                  (r.returncode == 3 and r.stderr.startswith("cfii: ") and
                   (f"value.yaml:{i + 1}:" in r.stderr or not refuse and "value.yaml:" in r.stderr))) and \
                "Sanitizer" not in r.stderr and "runtime error" not in r.stderr
            if not ok:
                bad += 1
                if bad <= 5:
                    print(f"FAIL: {scn}:{i + 1}: {key}: exit {r.returncode}: "
                          f"{r.stderr.strip()[-300:]}")
print(f"{n} changed values tried ({nrefuse} that must be refused), {bad} crashed, were "
      f"accepted though they must be refused, or were refused without the line")
sys.exit(1 if bad or n < 1000 else 0)
PY
rc=$?
[ "$rc" = 0 ] && ok || bad "changed values"
finish
