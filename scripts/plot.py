#!/usr/bin/env python3
"""Plots columns of a cfii CSV (or any CSV with a header row) against t, or
against another column with --x, in one panel or several stacked panels that
share the horizontal axis, with the input limits and the expect bounds.

    scripts/plot.py CSV [COLUMN...] [--panel C1,C2,...]... [-o OUT.png|.pdf|.svg]
                    [--scenario FILE [--set PATH=VALUE]...] [--limit COLUMN=UM]...
                    [--bound COLUMN=B[@AFTER[:BEFORE]]]... [--xlim LO:HI] [--ylim N=LO:HI]...
                    [--x COLUMN] [--title TEXT] [--dpi N] [--size WxH] [--no-pdf]
                    [--dump-data FILE.json]

The COLUMNs are the first panel, each --panel one more. --scenario draws the
input limits (at +-uM on every panel that shows S.u or S.v of a subsystem
S) and the expect bounds (+-max_abs over [after, before]) that cfii resolves
the scenario to, with the --set overrides: `cfii check --json`, of $CFII,
else the cfii installed beside this script, else the source tree's
build/cfii, else cfii on the PATH. --limit and --bound add to them or
replace them. The output's extension chooses its format; a PNG is also
written as a PDF beside it unless --no-pdf (default OUT: the CSV's name
with .png).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import cfiiplot  # noqa: E402
from cfiiplot import fail  # noqa: E402


def main():
    ap = argparse.ArgumentParser(prog="plot.py", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    ap.add_argument("csv")
    ap.add_argument("columns", nargs="*", metavar="COLUMN", help="the first panel's columns")
    ap.add_argument("--panel", action="append", default=[], metavar="C1,C2,...",
                    help="one more panel, of these columns (may be repeated)")
    ap.add_argument("--x", default="t", metavar="COLUMN",
                    help="the column on the horizontal axis (default t)")
    cfiiplot.add_ref_args(ap)
    cfiiplot.add_range_args(ap)
    cfiiplot.add_output_args(ap, "the CSV's name with .png")
    a = ap.parse_args()

    groups = ([a.columns] if a.columns else []) + [[c.strip() for c in p.split(",") if c.strip()]
                                                   for p in a.panel]
    if not groups or not all(groups):
        fail("name the columns to plot: COLUMN... or --panel C1,C2 (an empty --panel is refused)")
    cfiiplot.check_output_args(a, os.path.splitext(a.csv)[0] + ".png")
    limits, bounds = cfiiplot.refs(a)

    run = cfiiplot.Run(a.csv)
    x = run[a.x]
    for g in groups:
        for c in g:
            run[c]  # a missing column is an error before anything is drawn
    lo, hi = run.span(a.x)
    xlim, ylims, span = cfiiplot.ranges(a, len(groups), lo, hi)
    fig, axes = cfiiplot.panels(len(groups), a.title or os.path.basename(a.csv), a.size, a.dpi)
    for ax, cols in zip(axes, groups):
        colour = {c: f"C{j % 10}" for j, c in enumerate(cols)}
        for c in cols:
            ax.plot(x, run[c], lw=1.0, color=colour[c], label=c, gid=f"data:{c}")
        cfiiplot.ref_lines(ax, cols, colour, limits, bounds, *span, a.x)
        if len(", ".join(cols)) <= 40:
            ax.set_ylabel(", ".join(cols), fontsize=8)
        cfiiplot.legend_outside(ax)
    axes[-1].set_xlabel("t (s)" if a.x == "t" else a.x, fontsize=9)
    cfiiplot.apply_ranges(axes, xlim, ylims, lo, hi)
    cfiiplot.finish(fig, a, {"script": "plot.py", "csv": a.csv, "x": a.x, "panels": groups})


if __name__ == "__main__":
    main()
