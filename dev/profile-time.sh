#!/usr/bin/env bash
# Where a run's time goes (not a test): samples N whole-process runs (default
# 20) of a scenario (default Example 1, cfii's defaults, CSV written) with
# perf's CPU clock at 20 kHz and prints the share of the samples in each
# part, by the function the sample fell in (self time: no call stacks, which
# perf cannot unwind reliably here). Time, not instructions: a division or
# a cache miss costs more than an add, so the shares differ from those of
# dev/profile.sh. Both threads are sampled: the run's and the CSV
# writer's, whose signals count with the controller.
# "Expressions" are muparser's own functions and the libm functions that
# only muparser calls in the paper's scenarios (sin, cos, pow); the
# controller's tanh is counted with the controller, and libstdc++'s
# unnamed internals (to_chars' Ryu) with the CSV.
#   dev/profile-time.sh [N] [SCENARIO] [--set PATH=VALUE]...
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/cfii ] || scripts/build.sh >/dev/null
command -v perf >/dev/null || { echo "cfii: profile-time.sh needs perf (Debian: linux-perf)" >&2; exit 1; }
n=${1:-20}
scn=${2:-scenarios/example1.yaml}
shift $(($# < 2 ? $# : 2))
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
sets=()
for s in "$@"; do sets+=("$s"); done
perf record -q -e cpu-clock -F 20000 -o "$dir/perf.data" -- bash -c '
    n=$1 scn=$2 out=$3; shift 3
    for _ in $(seq "$n"); do ./build/cfii run "$scn" -q -o "$out" "$@"; done' _ "$n" "$scn" \
    "$dir/run.csv" "${sets[@]}" >/dev/null 2>&1
perf report -i "$dir/perf.data" --comm cfii --no-children --sort dso,symbol --percent-limit 0 -q -g none \
    2>/dev/null >"$dir/report"
python3 - "$dir/report" "$n" "$scn" <<'PY'
import re, sys
parts = [
    ("dense LU and the Newton matrix", r"SUNDlsMat_denseGETRF|SUNMatScaleAddI|SUNMatCopy|linsys_fn|"
     r"klu_|KLU"),
    ("dense triangular solves", r"SUNDlsMat_denseGETRS"),
    ("expressions (muparser, and its sin, cos, pow)",
     r"\[lib\]muparser|mu::|mupEval|expr_eval|__sin|__cos|pow"),
    ("controller and closed loop (cfii's equations, tanh)",
     r"ctl_|cl_|eval_|last_|chihat|dw_at|row_|project|check_finite|tanh|expm1|exp"),
    ("the nonlinear solver and CVODE's own work",
     r"pn_|CVode|cv[A-Z]|N_V|Vaxpy|Vlin|VScale|ewt_fn|rhs_fn|root_fn"),
    ("output rows and the CSV (the writer thread; their signals count as the controller)",
     r"nf_double|to_chars|libstdc\+\+\S* 0x|out_row|on_output|writer_|write_row|write_block|"
     r"take_row|_IO_|fwrite"),
    # glibc's start-up query of the CPU (the cache sizes), in cfii itself now
    # that it is linked statically.
    ("start-up: loading, dynamic linking, the kernel",
     r"ld-linux|\[kernel|scn_|yaml|_dl_|intel_check_word|handle_intel|get_common_|"
     r"get_extended_indices|update_active|init_cpu_features|init_cacheinfo|_nettle_cpuid"),
]
tot, share, other = 0.0, [0.0] * len(parts), {}
for line in open(sys.argv[1]):
    m = re.match(r"\s*([\d.]+)%\s+(\S+)\s+\[.\]\s+(.*)$", line)
    if not m:
        continue
    pct, dso, sym = float(m.group(1)), m.group(2), re.split(r"\s{2,}", m.group(3).strip())[0]
    key = "[lib]muparser " + sym if "muparser" in dso else (
        "[kernel " + sym if "kernel" in dso else dso + " " + sym)
    tot += pct
    for i, (_, rx) in enumerate(parts):
        if re.search(rx, key):
            share[i] += pct
            break
    else:
        other[sym] = other.get(sym, 0) + pct
print(f"{sys.argv[3]}: {sys.argv[2]} whole-process runs, share of CPU-clock samples")
for (label, _), v in zip(parts, share):
    print(f"  {label:58s} {100 * v / tot:5.1f} %")
top = sorted(other.items(), key=lambda kv: -kv[1])[:int(__import__("os").environ.get("CFII_TOP", "4"))]
print(f"  {'the rest':58s} {100 * sum(other.values()) / tot:5.1f} % (largest: " +
      ", ".join(f"{k} {100 * v / tot:.1f} %" for k, v in top) + ")")
PY
