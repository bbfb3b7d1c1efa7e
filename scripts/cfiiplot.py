"""Shared helpers of cfii's plot scripts: reading cfii CSV by column name,
one figure style, saving every figure (paper_figures.py: as PNG and PDF;
plot.py and plot-sweep.py: in the format of the output's extension), and
the plotted data as JSON."""
import json
import math
import os
import shutil
import subprocess
import sys
import warnings

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import cfiicsv  # noqa: E402
from cfiicsv import shown  # noqa: E402


def _missing(e):
    sys.exit(f"cfii: the plot scripts need matplotlib and numpy, which {sys.executable} lacks "
             f"({e}). Install Debian's python3-matplotlib, or make a venv: python3 -m venv DIR; "
             "DIR/bin/pip install -r requirements.txt (beside this script); then run with "
             "that Python (the installed cfii-plot: CFII_PYTHON=DIR/bin/python).")


class _Numpy:
    """numpy, imported when first used: what a script refuses (a file, an
    option), it refuses before numpy and matplotlib are imported (half a
    second)."""

    def __getattr__(self, name):
        global np
        try:
            import numpy
        except ImportError as e:
            _missing(e)
        np = numpy
        return getattr(numpy, name)


np = _Numpy()
matplotlib = plt = None


def mpl():
    """matplotlib.pyplot, imported when the first figure is made."""
    global matplotlib, plt
    if plt is None:
        try:
            import matplotlib as mp
            mp.use("Agg")
            import matplotlib.pyplot as pp
        except ImportError as e:
            _missing(e)
        matplotlib, plt = mp, pp
        # Text as given: a column or title with $ is no TeX to parse (and fail on).
        mp.rcParams["text.parse_math"] = False
        warnings.showwarning = _warning
    return plt


def _warning(message, category, filename, lineno, file=None, line=None):
    """matplotlib's warnings in one line each, after the script's name."""
    warn(" ".join(str(message).split()))


WIDTH_IN, HEIGHT_IN, DPI = 8.0, 6.0, 150  # every figure: 1200 x 900 pixels


class Run:
    """The columns of one CSV file, by name (the first of a name), each read
    as numbers when it is first used: another column need not be numbers.
    A file it cannot use: one line (fail), exit 2."""

    def __init__(self, path, partial=False):
        """partial: the CSV of a run that did not end (OUT.partial), whose
        last row may be cut short: such a row is left out."""
        self.path = path
        try:
            rows = list(cfiicsv.Reader(path))
        except cfiicsv.CSVError as e:
            fail(str(e))
        if not rows:
            fail(f"{shown(path, 400)}: empty, no header row")
        self.names = rows[0][1]
        body = rows[1:]
        if partial and body and not self._whole(body[-1][1]):
            body.pop()
        if not body:
            fail(f"{shown(path, 400)}: a header but no data rows")
        for line, row in body:
            try:
                cfiicsv.check_width(path, self.names, line, row)
            except cfiicsv.CSVError as e:
                fail(str(e))
        self.lines = [line for line, _ in body]
        self.rows = [row for _, row in body]
        self.index = {}
        for i, n in enumerate(self.names):
            self.index.setdefault(n, i)
        self.cols = {}

    def _whole(self, row):
        try:
            [float(v) for v in row]
        except ValueError:
            return False
        return len(row) == len(self.names)

    def __len__(self):
        return len(self.rows)

    def __getitem__(self, name):
        if name not in self.index:
            fail(f"{shown(self.path, 400)} has no column '{shown(name)}' "
                 f"(columns: {cfiicsv.columns(self.names)})")
        if name not in self.cols:
            i = self.index[name]
            try:
                self.cols[name] = np.array([float(r[i]) for r in self.rows])
            except ValueError:
                for line, r in zip(self.lines, self.rows):
                    try:
                        cfiicsv.number(self.path, line, name, r[i])
                    except cfiicsv.CSVError as e:
                        fail(str(e))
        return self.cols[name]

    def has(self, name):
        return name in self.index

    def times(self, name="t"):
        """The column name, which must be finite and never decrease (a time
        to interpolate over)."""
        t = self[name]
        bad = np.flatnonzero(~np.isfinite(t))
        if len(bad):
            fail(f"{shown(self.path, 400)}:{self.lines[bad[0]]}: {shown(name)} is {t[bad[0]]}, "
                 "not a time")
        back = np.flatnonzero(np.diff(t) < 0)
        if len(back):
            fail(f"{shown(self.path, 400)}:{self.lines[back[0] + 1]}: {shown(name)} goes back "
                 f"({t[back[0]]:g}, then {t[back[0] + 1]:g})")
        return t

    def span(self, name):
        """(lo, hi) of the finite values of the column name, the range to
        draw over: one sample, no finite value or one value are refused."""
        x = self[name]
        if len(x) == 1:
            fail(f"{shown(self.path, 400)}: one sample ({shown(name)} = {x[0]:g}): a plot needs "
                 "two or more")
        fin = x[np.isfinite(x)]
        if not len(fin):
            fail(f"{shown(self.path, 400)}: {shown(name)} has no finite value")
        lo, hi = float(fin.min()), float(fin.max())
        if lo == hi:
            fail(f"{shown(self.path, 400)}: {shown(name)} is {lo:g} in every sample: no range "
                 "to draw over")
        return lo, hi


def figure(rows, cols, title):
    fig, axes = mpl().subplots(rows, cols, figsize=(WIDTH_IN, HEIGHT_IN), dpi=DPI, squeeze=False)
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


# ------------------------------------------------------------------------
# plot.py and plot-sweep.py: a figure of stacked panels, the output format
# by the file's extension, and the plotted data as JSON (--dump-data).

FORMATS = (".png", ".pdf", ".svg")
# No dates in the files, so that the same runs give the same bytes.
_METADATA = {".png": {"Software": None}, ".pdf": {"CreationDate": None}, ".svg": {"Date": None}}


def panels(n, title, size=None, dpi=DPI, sharex=True):
    """A figure of n panels above each other (sharing x), laid out by
    matplotlib's constrained layout: 8 x 6 in for up to 3 panels, 2 in more
    per panel after that; size (W, H) in inches overrides."""
    w, h = size or (WIDTH_IN, max(HEIGHT_IN, 2.0 * n))
    if not size:
        check_size(w, h, dpi, f"{n} panels make the figure {h:g} in high")
    fig, axes = mpl().subplots(n, 1, figsize=(w, h), dpi=dpi, squeeze=False, sharex=sharex,
                             layout="constrained")
    if title:
        fig.suptitle(title, fontsize=11)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
    return fig, list(axes[:, 0])


def legend_outside(ax):
    """The legend right of the axes, where it covers no data."""
    if any(not h.get_label().startswith("_") for h in ax.get_lines() + ax.collections):
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False,
                  borderaxespad=0.0, handlelength=2.2)


def output_path(out, prog):
    ext = os.path.splitext(out)[1].lower()
    if ext not in FORMATS:
        fail(f"{shown(out, 400)}: the output's extension chooses its format, one of "
             f"{', '.join(FORMATS)}")
    return ext


def write(fig, out, dpi, prog, pdf_beside=True):
    """Writes the figure to out in the format of its extension; a PNG also
    as a PDF beside it unless pdf_beside is false. Returns the paths."""
    ext = output_path(out, prog)
    d = os.path.dirname(out)
    paths = [out]
    if ext == ".png" and pdf_beside:
        paths.append(os.path.splitext(out)[0] + ".pdf")
    p = out
    try:
        if d:
            os.makedirs(d, exist_ok=True)
        for p in paths:
            e = os.path.splitext(p)[1].lower()
            fig.savefig(p, dpi=dpi, metadata=_METADATA[e])
    except (FileExistsError, NotADirectoryError) as err:
        fail(f"{shown(p, 400)}: cannot write: {shown(err.filename or d, 400)} is not a folder")
    except OSError as err:
        fail(f"{shown(err.filename or p, 400)}: cannot write: {err.strerror or err}")
    plt.close(fig)
    return paths


def _nums(a):
    """A JSON list of floats, NaN as null."""
    return [float(v) if math.isfinite(v) else None
            for v in np.asarray(a, dtype=float).ravel().tolist()]


def dump(fig, path, extra=None):
    """Writes, per axis, what is drawn: each line's gid, label and x and y
    arrays, each heat map's grid (with the values its cells stand for), and
    the axis' labels and limits, as JSON."""
    axes = []
    for ax in fig.axes:
        if getattr(ax, "_colorbar", None) is not None or ax.get_label() == "<colorbar>":
            continue
        entry = {"title": ax.get_title(), "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(),
                 "xlim": _nums(ax.get_xlim()), "ylim": _nums(ax.get_ylim()),
                 "xscale": ax.get_xscale(), "yscale": ax.get_yscale(), "lines": [], "grids": []}
        for ln in ax.get_lines():
            entry["lines"].append({"gid": ln.get_gid(), "label": ln.get_label(),
                                   "x": _nums(ln.get_xdata()), "y": _nums(ln.get_ydata())})
        for c in ax.collections:
            meta = getattr(c, "cfii_grid", None)
            if meta is not None:
                z = np.ma.filled(np.ma.asarray(c.get_array(), dtype=float), np.nan)
                z = z.reshape(len(meta["y"]), len(meta["x"]))
                entry["grids"].append({"gid": c.get_gid(), "x": meta["x"], "y": meta["y"],
                                       "z": [_nums(row) for row in z]})
        axes.append(entry)
    data = {"title": fig._suptitle.get_text() if fig._suptitle else "", "axes": axes}
    data.update(extra or {})
    try:
        with open(path, "w") as f:
            json.dump(data, f, indent=1)
            f.write("\n")
    except OSError as e:
        fail(f"{shown(path, 400)}: cannot write: {e.strerror or e}")


# ------------------------------------------------------------------------
# The options plot.py and plot-sweep.py share: output, limits and bounds.

PROG = "plot"  # the script's name in messages; plot-sweep.py sets its own


def fail(msg):
    """A usage error or something the script cannot use: one line, exit 2."""
    print(f"cfii {PROG}: {msg}", file=sys.stderr)
    sys.exit(2)


def warn(msg):
    print(f"cfii {PROG}: {msg}", file=sys.stderr)


def number(text, what):
    try:
        v = float(text)
    except ValueError:
        fail(f"{what}: '{text}' is not a number")
    if not math.isfinite(v):
        fail(f"{what}: '{text}' is not a finite number")
    return v


def interval(text, what):
    lo, sep, hi = text.partition(":")
    if not sep:
        fail(f"{what} {text}: not LO:HI")
    lo, hi = number(lo, what), number(hi, what)
    if not lo < hi:
        fail(f"{what} {text}: LO must be less than HI")
    return lo, hi


MIN_DPI, MIN_IN, MAX_IN, MAX_PIXELS = 10, 1, 200, 16384


def check_size(w, h, dpi, what):
    """A figure of w x h inches at dpi: at most MAX_PIXELS a side."""
    if w * dpi > MAX_PIXELS or h * dpi > MAX_PIXELS:
        fail(f"{what}: {w * dpi:.0f} x {h * dpi:.0f} pixels at --dpi {dpi:g}, more than "
             f"{MAX_PIXELS} a side (give a smaller --size or --dpi)")


def parse_size(text):
    w, x, h = text.lower().partition("x")
    if not x:
        fail(f"--size {text}: not WxH (inches)")
    w, h = number(w, "--size"), number(h, "--size")
    if not (MIN_IN <= w <= MAX_IN and MIN_IN <= h <= MAX_IN):
        fail(f"--size {text}: each side from {MIN_IN} to {MAX_IN} inches")
    return w, h


def add_output_args(ap, what):
    ap.add_argument("-o", "--output", help="the figure to write: .png (with a .pdf beside it), "
                    f".pdf or .svg (default: {what})")
    ap.add_argument("--title", help="the figure's title")
    ap.add_argument("--dpi", type=float, default=DPI,
                    help=f"pixels per inch of a PNG (default {DPI}; {MIN_DPI} or more, at most "
                    f"{MAX_PIXELS} pixels a side)")
    ap.add_argument("--size", metavar="WxH", help="the figure's size in inches (default 8x6; "
                    f"{MIN_IN} to {MAX_IN} a side)")
    ap.add_argument("--no-pdf", action="store_true", help="no PDF beside a PNG")
    ap.add_argument("--dump-data", metavar="FILE.json",
                    help="also write what is drawn (per axis, each line's gid, label, x and y; "
                    "each heat map's grid) as JSON")


def writable(path):
    """Refuses, before anything is drawn, an output that is a folder or
    whose folder is a file."""
    if os.path.isdir(path):
        fail(f"{shown(path, 400)}: cannot write: Is a directory")
    d = os.path.dirname(os.path.abspath(path))
    while not os.path.exists(d) and os.path.dirname(d) != d:
        d = os.path.dirname(d)
    if not os.path.isdir(d):
        fail(f"{shown(path, 400)}: cannot write: {shown(d, 400)} is not a folder")


def check_output_args(a, default):
    if not (math.isfinite(a.dpi) and a.dpi >= MIN_DPI):
        fail(f"--dpi {a.dpi:g}: at least {MIN_DPI} (and at most {MAX_PIXELS} pixels a side)")
    a.output = a.output or default
    if not os.path.splitext(a.output)[1]:
        a.output += ".png"  # as plot.py always did
    output_path(a.output, PROG)
    for path in [a.output] + ([a.dump_data] if a.dump_data else []):
        writable(path)
    a.size = parse_size(a.size) if a.size else None
    if a.size:
        check_size(*a.size, a.dpi, f"--size {a.size[0]:g}x{a.size[1]:g}")
    elif a.dpi * max(WIDTH_IN, HEIGHT_IN) > MAX_PIXELS:
        check_size(WIDTH_IN, HEIGHT_IN, a.dpi, f"--dpi {a.dpi:g}")


def finish(fig, a, extra):
    """--dump-data, then the figure; says what was written."""
    if a.dump_data:
        fig.canvas.draw()
        dump(fig, a.dump_data, extra)
    paths = write(fig, a.output, a.dpi, PROG, not a.no_pdf)
    if len(paths) == 2:
        png = os.path.join(os.path.dirname(a.output) or ".", os.path.basename(a.output))
        print(f"cfii {PROG}: wrote {png} and {paths[1]}")
    else:
        print(f"cfii {PROG}: wrote {paths[0]}")


def add_ref_args(ap):
    ap.add_argument("--scenario", metavar="FILE",
                    help="the scenario the CSV came from: draw its input limits "
                    "and expect bounds, as cfii resolves them (cfii check --json)")
    ap.add_argument("--set", "-S", action="append", default=[], metavar="PATH=VALUE",
                    help="cfii's override of a scenario value (with --scenario)")
    ap.add_argument("--limit", action="append", default=[], metavar="COLUMN=UM",
                    help="draw +-UM on the panels that show COLUMN")
    ap.add_argument("--bound", action="append", default=[], metavar="COLUMN=B[@AFTER[:BEFORE]]",
                    help="draw +-B over AFTER <= t <= BEFORE on the panels that show COLUMN")


def parse_limit(text):
    col, eq, v = text.partition("=")
    if not eq or not col:
        fail(f"--limit {text}: not COLUMN=UM")
    um = number(v, f"--limit {text}")
    if not um > 0:
        fail(f"--limit {text}: the limit must be positive")
    return col, um


def parse_bound(text):
    """COLUMN=B[@AFTER[:BEFORE]] (AFTER or BEFORE may be empty: open)."""
    col, eq, rest = text.partition("=")
    if not eq or not col:
        fail(f"--bound {text}: not COLUMN=B[@AFTER[:BEFORE]]")
    b, _, window = rest.partition("@")
    b = number(b, f"--bound {text}")
    if not b >= 0:
        fail(f"--bound {text}: the bound must be >= 0")
    lo, _, hi = window.partition(":")
    after = number(lo, f"--bound {text}") if lo.strip() else -math.inf
    before = number(hi, f"--bound {text}") if hi.strip() else math.inf
    if not after <= before:
        fail(f"--bound {text}: AFTER must not be greater than BEFORE")
    return col, after, before, b


# ------------------------------------------------------------------------
# The scenario's limits and bounds, as cfii resolves them: `cfii check
# --json -`, never a reading of the scenario here.

HERE = os.path.dirname(os.path.realpath(__file__))
MAX_COMPARED = 20  # the most swept points whose limits and bounds are compared


def _runnable(path):
    return os.path.isfile(path) and os.access(path, os.X_OK)


def find_cfii():
    """The cfii to ask: $CFII; else the installed one (these scripts in
    PREFIX/share/cfii/scripts, whose file cfii-bindir, written by cmake
    --install, holds the way from here to PREFIX/bin); else the source
    tree's build/cfii; else cfii on the PATH."""
    env = os.environ.get("CFII")
    if env:
        return env
    try:
        with open(os.path.join(HERE, "cfii-bindir")) as f:
            installed = os.path.join(HERE, f.read().strip(), "cfii")
        if _runnable(installed):
            return os.path.normpath(installed)
    except (OSError, UnicodeDecodeError):
        pass
    built = os.path.join(os.path.dirname(HERE), "build", "cfii")
    if _runnable(built):
        return built
    found = shutil.which("cfii")
    if found:
        return found
    fail("--scenario needs cfii, which is neither $CFII, installed beside these scripts, "
         f"{built} nor on the PATH (set CFII=/path/to/cfii)")


def _message(stderr):
    """cfii's error line (not its warnings) without its 'cfii: '."""
    lines = [ln.strip() for ln in stderr.decode("utf-8", "replace").splitlines() if ln.strip()]
    errors = [ln for ln in lines if ln.startswith("cfii: ") and ": warning: " not in ln]
    line = (errors or lines or [""])[0]
    return line[len("cfii: "):] if line.startswith("cfii: ") else line


def cfii_check(scenario, sets):
    """What `cfii check SCENARIO --set ...` resolves the scenario to (its JSON
    as a dict), or a str: why it could not."""
    cfii = find_cfii()
    cmd = [cfii, "check", "--json", "-"] + [x for s in sets for x in ("--set", s)] + ["--", scenario]
    try:
        p = subprocess.run(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE)
    except OSError as e:
        fail(f"cannot run cfii ({shown(cfii, 400)}): {e.strerror or e}")
    if p.returncode < 0:
        return f"{shown(cfii, 400)} check ended by signal {-p.returncode}"
    if p.returncode != 0:
        return shown(_message(p.stderr), 2000) or (f"{shown(cfii, 400)} check failed (exit "
                                                   f"{p.returncode}) without a message")
    try:
        data = json.loads(p.stdout)
        limits = {str(k): float(v) for k, v in data["limits"].items() if v is not None}
        bounds = []
        for e in data["expect"]:
            if e["max_abs"] is None:
                continue  # no bound to draw
            after = -math.inf if e["after"] is None else float(e["after"])
            before = math.inf if e["before"] is None else float(e["before"])
            bounds.append((str(e["signal"]), after, before, float(e["max_abs"])))
    except (ValueError, KeyError, TypeError, AttributeError):
        fail(f"{shown(cfii, 400)} check --json gave no resolved scenario (is it cfii 0.1.0 or "
             "later?)")
    return {"limits": limits, "bounds": bounds}


def _differences(results, cols):
    """What differs between the resolved scenarios results (for the columns
    cols): 'limit of s1.u: 60 to 80', 'bound on s1.e: max_abs 0.01 to 0.03'."""
    out = []
    for c in cols:
        vals = sorted({r["limits"].get(c, math.nan) for r in results}, key=str)
        if len(vals) > 1:
            fin = [v for v in vals if not math.isnan(v)]
            out.append(f"limit of {c}: " + (f"{min(fin):g} to {max(fin):g}" if fin else "varies")
                       + (", or none" if len(fin) < len(vals) else ""))
        bnds = {tuple(b for b in r["bounds"] if b[0] == c) for r in results}
        if len(bnds) > 1:
            sizes = {b[3] for bs in bnds for b in bs}
            out.append(f"bound on {c}: " + (f"max_abs {min(sizes):g} to {max(sizes):g}"
                                            if len(sizes) > 1 else "its window"))
    return out


def refs(a, sets=(), points=(), cols=()):
    """{column: uM} and [(column, after, before, B)] from --scenario as cfii
    resolves it (with sets, then --set), --limit and --bound (these replace
    the scenario's for the same column). points: a sweep's runs drawn, each
    its swept assignments (PATH=VALUE); when the limits or bounds of the
    columns cols differ between them (cfii asked for at most MAX_COMPARED
    distinct points), a warning."""
    limits, bounds = {}, []
    if a.set and not a.scenario:
        fail("--set needs --scenario")
    hand = [parse_limit(t) for t in a.limit]
    given = [parse_bound(t) for t in a.bound]
    if a.scenario:
        got = cfii_check(a.scenario, list(sets) + a.set)
        if isinstance(got, str):
            fail(got)
        limits, bounds = got["limits"], got["bounds"]
        cols = [c for c in cols if c not in {h[0] for h in hand} | {b[0] for b in given}]
        distinct = list(dict.fromkeys(tuple(p) for p in points))
        if cols and len(distinct) > 1:
            picked = distinct
            if len(distinct) > MAX_COMPARED:  # spread over the runs' order
                picked = [distinct[round(i * (len(distinct) - 1) / (MAX_COMPARED - 1))]
                          for i in range(MAX_COMPARED)]
            results = []
            for pt in picked:
                r = cfii_check(a.scenario, list(sets) + list(pt))
                if isinstance(r, str):
                    warn(f"the runs with {', '.join(pt)}: {r}")
                else:
                    results.append(r)
            of = ([f"compared at {len(picked)} of the {len(distinct)} swept points drawn "
                   f"(at most {MAX_COMPARED} are)"] if len(picked) < len(distinct) else [])
            diff = _differences(results, cols)
            if not results:
                pass  # nothing compared: each point said why
            elif diff:
                warn(f"the runs drawn differ in their limits or bounds ({'; '.join(diff + of)}): "
                     "the lines drawn are the scenario's with the sweep's --set"
                     + (" and --set" if a.set else ""))
            elif of:
                warn(f"the runs drawn have the same limits and bounds ({of[0]})")
    for col, um in hand:
        limits[col] = um
    cols = {b[0] for b in given}
    return limits, [b for b in bounds if b[0] not in cols] + given


def _window(after, before):
    return f"[{after:g}, {before:g}]"


def ref_lines(ax, cols, colour, limits, bounds, lo, hi, xname):
    """The limit lines (dashed, +-uM over [lo, hi]) and the bound lines
    (dotted, +-B over the bound's window within [lo, hi]) of the columns
    cols, in the colour of their column (colour: column -> colour); a line
    that stands for several columns (the same limit, or the same bound and
    window) is drawn once, in black, its gid naming them all (limit:C1,C2:+,
    bound:C1:-). Bounds are over t: none against another x."""
    lims, bnds = {}, {}
    for c in cols:
        if c in limits:
            lims.setdefault(limits[c], []).append(c)
        for sig, after, before, b in bounds:
            if sig != c:
                continue
            if xname != "t":
                warn(f"the bound on {c} is over t, not drawn against {xname}")
                continue
            t0, t1 = max(after, lo), min(before, hi)
            if not t0 < t1:
                warn(f"the bound |{c}| <= {b:g} on {_window(after, before)} lies outside the "
                     f"data's t range {_window(lo, hi)}; not drawn")
                continue
            bnds.setdefault((b, t0, t1), []).append(c)
    for um, cs in lims.items():
        for s in (1, -1):
            ax.plot([lo, hi], [s * um, s * um], ls="--", lw=0.9,
                    color=colour[cs[0]] if len(cs) == 1 else "k",
                    label=f"limit \u00b1{um:g}" + (f" ({', '.join(cs)})" if len(cs) > 1 else "")
                    if s == 1 else "_nolegend_", gid=f"limit:{','.join(cs)}:{'+' if s == 1 else '-'}")
    for (b, t0, t1), cs in bnds.items():
        for s in (1, -1):
            ax.plot([t0, t1], [s * b, s * b], ls=":", lw=1.5,
                    color=colour[cs[0]] if len(cs) == 1 else "k",
                    label=f"bound \u00b1{b:g}" + (f" ({', '.join(cs)})" if len(cs) > 1 else "")
                    + f", t in {_window(t0, t1)} s" if s == 1 else "_nolegend_",
                    gid=f"bound:{','.join(cs)}:{'+' if s == 1 else '-'}")


def fit_y(ax, xlim):
    """The y range of what is drawn with x in xlim (matplotlib scales y to
    all of the data)."""
    ys = []
    for ln in ax.get_lines():
        xd, yd = np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)
        if ln.get_gid() and ln.get_gid().startswith(("limit:", "bound:")):
            if xd[0] <= xlim[1] and xd[-1] >= xlim[0]:
                ys.extend(yd)
        else:
            ys.extend(yd[(xd >= xlim[0]) & (xd <= xlim[1])])
    ys = np.asarray(ys, float)
    ys = ys[np.isfinite(ys)]
    if len(ys):
        lo, hi = float(ys.min()), float(ys.max())
        pad = 0.05 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.05
        ax.set_ylim(lo - pad, hi + pad)


def add_range_args(ap):
    ap.add_argument("--xlim", metavar="LO:HI", help="the horizontal range (each panel's y "
                    "fitted to it, the limit and bound lines cut to it); --xlim=-1:2 for a "
                    "negative LO")
    ap.add_argument("--ylim", action="append", default=[], metavar="N=LO:HI",
                    help="the vertical range of panel N (1 is the top)")


def ranges(a, npanels, lo, hi):
    """(xlim or None, {panel index: ylim}, the span of the reference lines:
    the data's [lo, hi] within --xlim)."""
    ylims = {}
    for text in a.ylim:
        n, eq, rng = text.partition("=")
        if not eq or not n.isdigit() or not 1 <= int(n) <= npanels:
            fail(f"--ylim {text}: not N=LO:HI with N a panel, 1 to {npanels}")
        ylims[int(n) - 1] = interval(rng, f"--ylim {text}")
    xlim = interval(a.xlim, "--xlim") if a.xlim else None
    span = (max(lo, xlim[0]), min(hi, xlim[1])) if xlim else (lo, hi)
    if not span[0] < span[1]:
        fail(f"--xlim {a.xlim}: outside the data's range [{lo:g}, {hi:g}]")
    return xlim, ylims, span


def apply_ranges(axes, xlim, ylims, lo, hi):
    axes[0].set_xlim(*(xlim or (lo, hi)))
    for i, ax in enumerate(axes):
        if i in ylims:
            ax.set_ylim(*ylims[i])
        elif xlim:
            fit_y(ax, xlim)
