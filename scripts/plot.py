#!/usr/bin/env python3
"""Plots any columns of a cfii CSV (or any CSV with a header row) against t,
or against another column with --x.

    scripts/plot.py CSV COLUMN... [-o OUT.png] [--x COLUMN] [--title TEXT]

Writes OUT.png and OUT.pdf (default: the CSV's name with .png).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cfiiplot  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("columns", nargs="+", metavar="COLUMN")
    ap.add_argument("-o", "--output", help="the PNG to write (a PDF is written beside it)")
    ap.add_argument("--x", default="t", help="the column on the horizontal axis (default t)")
    ap.add_argument("--title", help="the figure's title (default: the CSV's name)")
    a = ap.parse_args()
    run = cfiiplot.Run(a.csv)
    x = run[a.x]
    ys = [run[c] for c in a.columns]
    fig, axes = cfiiplot.figure(1, 1, a.title or os.path.basename(a.csv))
    ax = axes[0][0]
    for c, y in zip(a.columns, ys):
        ax.plot(x, y, lw=1, label=c)
    ax.set_xlabel(a.x)
    ax.legend(fontsize=8)
    out = a.output or os.path.splitext(a.csv)[0] + ".png"
    base, _ = os.path.splitext(out)
    png = cfiiplot.save(fig, os.path.dirname(base) or ".", os.path.basename(base))
    print(f"cfii plot: wrote {png} and {base}.pdf")


if __name__ == "__main__":
    main()
