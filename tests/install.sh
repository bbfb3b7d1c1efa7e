#!/usr/bin/env bash
# cmake --install into a temporary prefix, then the installed tree used as a
# user would, from a folder that is neither the source nor the build: the
# program runs an installed scenario, `man cfii` shows the page, the
# wrappers run the installed scripts (cfii-check-bounds on the run's CSV,
# cfii-plot and cfii-plot-sweep when matplotlib is there), and all of it
# still works after the prefix is moved.
#   tests/install.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
build=$(readlink -f "$1")
start_test "" "$2"
prefix="$dir/prefix"
expect 0 "cmake --install" cmake --install "$build" --prefix "$prefix"
for f in bin/cfii bin/cfii-plot bin/cfii-plot-sweep bin/cfii-check-bounds bin/cfii-slurm-submit \
    share/man/man1/cfii.1 share/cfii/scenarios/example1.yaml share/cfii/scenarios/example1_nussbaum.yaml \
    share/cfii/scenarios/example2_usv.yaml share/cfii/scripts/plot.py share/cfii/scripts/cfiiplot.py \
    share/cfii/scripts/plot-sweep.py share/cfii/scripts/cfii-bindir share/cfii/scripts/cfiicsv.py \
    share/cfii/scripts/check_bounds.py share/cfii/slurm/sweep.sbatch share/cfii/slurm/merge.sbatch \
    share/cfii/submit-args.sh share/cfii/slurm/submit.sh share/cfii/pbs/submit.sh share/cfii/pbs/sweep.pbs share/cfii/pbs/merge.pbs \
    share/cfii/gridengine/submit.sh share/cfii/gridengine/sweep.sge share/cfii/gridengine/merge.sge \
    share/cfii/lsf/submit.sh share/cfii/lsf/sweep.lsf share/cfii/lsf/merge.lsf \
    share/cfii/htcondor/submit.sh share/cfii/htcondor/sweep.sh share/cfii/htcondor/merge.sh \
    share/cfii/htcondor/sweep.sub bin/cfii-pbs-submit bin/cfii-sge-submit bin/cfii-lsf-submit \
    bin/cfii-condor-submit; do
    [ -f "$prefix/$f" ] && ok || bad "not installed: $f"
done
for f in bin/cfii bin/cfii-plot bin/cfii-plot-sweep bin/cfii-check-bounds bin/cfii-slurm-submit \
    share/cfii/scripts/plot-sweep.py share/cfii/slurm/submit.sh share/cfii/slurm/merge.sbatch \
    share/cfii/pbs/sweep.pbs share/cfii/pbs/merge.pbs share/cfii/gridengine/sweep.sge \
    share/cfii/htcondor/sweep.sh share/cfii/htcondor/merge.sh bin/cfii-pbs-submit bin/cfii-sge-submit \
    bin/cfii-lsf-submit bin/cfii-condor-submit; do
    [ -x "$prefix/$f" ] && ok || bad "not executable: $f"
done
# A dynamically linked cfii finds every shared library without
# LD_LIBRARY_PATH (its run path keeps the folders it was linked from). This
# bites where cfii is linked against shared libraries outside the system's
# folders (a cluster module's SUNDIALS); test.sh's builds link archives and
# system libraries only, which any cfii finds.
if ldd "$prefix/bin/cfii" >/dev/null 2>&1; then
    env -u LD_LIBRARY_PATH ldd "$prefix/bin/cfii" >"$dir/ldd" 2>&1
    grep -q "not found" "$dir/ldd" && bad "installed cfii: $(grep "not found" "$dir/ldd")" || ok
fi

# used_from PREFIX: the installed tree, from an empty folder.
used_from() {
    local p=$1 work
    work=$(mktemp -d "$dir/work.XXXXXX")
    cd "$work" || return
    PATH="$p/bin:$PATH"
    expect 0 "installed cfii --version" cfii --version
    grep -q "^cfii .*(SUNDIALS [67]\.[0-9]*\.[0-9]*)" "$dir/out" && ok || bad "version: $(cat "$dir/out")"
    expect 0 "installed cfii on an installed scenario" \
        cfii run "$p/share/cfii/scenarios/example1.yaml" -q --summary example1.json
    [ -s example1.csv ] && head -n 1 example1.csv | grep -q "^t,x11,x12" && ok ||
        bad "no example1.csv in the current folder"
    grep -q '"sundials_version"' example1.json && ok || bad "no summary"
    expect 0 "cfii-check-bounds: Example 1's bound" \
        cfii-check-bounds example1.csv --signal s1.e --after 10 --max-abs 0.02
    grep -q "holds" "$dir/out" && ok || bad "check-bounds: $(cat "$dir/out" "$dir/err")"
    expect 1 "cfii-check-bounds: a bound that breaks" \
        cfii-check-bounds example1.csv --signal s1.e --after 10 --max-abs 0.001
    for w in cfii-slurm-submit cfii-pbs-submit cfii-sge-submit cfii-lsf-submit cfii-condor-submit; do
        expect 2 "$w without arguments" "$w"
        grep -q "usage:" "$dir/err" && ok || bad "$w usage: $(cat "$dir/err")"
    done
    if command -v man >/dev/null; then
        MANPATH="$p/share/man" MANWIDTH=80 man -P cat cfii >"$dir/man" 2>"$dir/err" && ok ||
            bad "man cfii: $(cat "$dir/err")"
        for sec in NAME SYNOPSIS "EXIT STATUS" ENVIRONMENT FILES EXAMPLES; do
            grep -q "^$sec" "$dir/man" && ok || bad "man cfii: no $sec section"
        done
    else
        echo "install: man is not installed here; the page's sections checked in its source only"
        for sec in NAME SYNOPSIS '"EXIT STATUS"' ENVIRONMENT FILES EXAMPLES; do
            grep -q "^\.SH $sec" "$p/share/man/man1/cfii.1" && ok || bad "cfii.1: no $sec section"
        done
    fi
    # matplotlib: the checkout's .venv (scripts/setup-debian.sh), else python3's own.
    py=python3
    [ -x "$src/.venv/bin/python" ] && py="$src/.venv/bin/python"
    if "$py" -c "import matplotlib" 2>/dev/null; then
        expect 0 "cfii-plot" env CFII_PYTHON="$py" cfii-plot example1.csv s1.e s2.e -o e.png
        [ -s e.png ] && [ -s e.pdf ] && ok || bad "cfii-plot wrote no e.png and e.pdf"
        expect 0 "cfii-plot with the installed scenario's limits" env CFII_PYTHON="$py" \
            cfii-plot example1.csv --panel s1.u,s2.u --scenario "$p/share/cfii/scenarios/example1.yaml" \
            -o u.svg
        [ -s u.svg ] && ok || bad "cfii-plot wrote no u.svg"
        # The installed plot.py, run by hand (no wrapper, no CFII, no cfii on
        # the PATH), asks the installed cfii for the limits.
        expect 0 "the installed plot.py" env -u CFII PATH=/nonexistent "$py" \
            "$p/share/cfii/scripts/plot.py" example1.csv --panel s1.u \
            --scenario "$p/share/cfii/scenarios/example1.yaml" -o d.svg --dump-data d.json
        grep -q '"limit:s1.u:+"' d.json && ok || bad "the installed plot.py drew no limit"
        expect 0 "a sweep" cfii sweep "$p/share/cfii/scenarios/example1.yaml" -d sw -q \
            --set time.end=1 --grid controller.defaults.k=4,5
        expect 0 "cfii-plot-sweep" env CFII_PYTHON="$py" cfii-plot-sweep line sw --metric s1.iae -o k.png
        [ -s k.png ] && [ -s k.pdf ] && ok || bad "cfii-plot-sweep wrote no k.png and k.pdf"
    else
        echo "install: no matplotlib for $py; cfii-plot not run"
    fi
    cd "$dir" || return
}
used_from "$prefix"
# Moved elsewhere, the wrappers find their scripts relative to themselves.
mv "$prefix" "$dir/moved"
used_from "$dir/moved"
finish
