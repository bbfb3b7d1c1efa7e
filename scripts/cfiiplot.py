"""Shared helpers of cfii's plot scripts: reading cfii CSV by column name,
one figure style, and saving every figure as PNG and PDF."""
import csv
import os
import sys

try:
    import matplotlib
    import numpy  # noqa: F401
except ImportError as e:
    sys.exit(f"cfii: the plot scripts need matplotlib and numpy, which {sys.executable} lacks "
             f"({e}). Install Debian's python3-matplotlib, or make a venv: python3 -m venv DIR; "
             "DIR/bin/pip install -r requirements.txt (beside this script); then run with "
             "that Python (the installed cfii-plot: CFII_PYTHON=DIR/bin/python).")

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

WIDTH_IN, HEIGHT_IN, DPI = 8.0, 6.0, 150  # every figure: 1200 x 900 pixels


class Run:
    """The columns of one CSV file, by name."""

    def __init__(self, path):
        self.path = path
        try:
            with open(path, newline="") as f:
                rows = list(csv.reader(f))
        except OSError as e:
            sys.exit(f"cfii plot: cannot read {path}: {e.strerror}")
        if len(rows) < 2:
            sys.exit(f"cfii plot: {path} has no data rows")
        self.names = rows[0]
        try:
            data = np.array(rows[1:], dtype=float)
        except ValueError:
            sys.exit(f"cfii plot: {path} has a value that is not a number")
        self.cols = {n: data[:, i] for i, n in enumerate(self.names)}

    def __getitem__(self, name):
        if name not in self.cols:
            sys.exit(f"cfii plot: {self.path} has no column '{name}' "
                     f"(columns: {', '.join(self.names[:12])}{', ...' if len(self.names) > 12 else ''})")
        return self.cols[name]

    def has(self, name):
        return name in self.cols


def figure(rows, cols, title):
    fig, axes = plt.subplots(rows, cols, figsize=(WIDTH_IN, HEIGHT_IN), dpi=DPI, squeeze=False)
    fig.suptitle(title, fontsize=11)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
    return fig, axes


def limits(ax, t, lim):
    """Draws the saturation limits +-lim."""
    for s in (1, -1):
        ax.plot([t[0], t[-1]], [s * lim, s * lim], "k--", lw=0.8,
                label="saturation limit" if s == 1 else None)


def save(fig, outdir, name):
    """Writes OUTDIR/NAME.png and OUTDIR/NAME.pdf; returns the PNG's path."""
    os.makedirs(outdir, exist_ok=True)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    png = os.path.join(outdir, name + ".png")
    # No dates in the files, so that the same runs give the same bytes.
    fig.savefig(png, dpi=DPI, metadata={"Software": None})
    fig.savefig(os.path.join(outdir, name + ".pdf"), metadata={"CreationDate": None})
    plt.close(fig)
    return png
