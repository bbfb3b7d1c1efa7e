#!/usr/bin/env python3
"""Plots a cfii sweep: a metric of its summary.csv against the swept values
(line, heat) or a signal's median and percentile band over time across the
runs' CSVs (band).

    scripts/plot-sweep.py line SWEEP --metric M [--metric M2]... [--x PATH] [--by PATH]
    scripts/plot-sweep.py heat SWEEP --metric M [--x PATH] [--y PATH]
    scripts/plot-sweep.py band SWEEP --signal COLUMN [--signal C2]... [--by PATH]
                          [--percentiles 5,95] [--scenario FILE [--set PATH=VALUE]...]
                          [--limit COLUMN=UM]... [--bound COLUMN=B[@AFTER[:BEFORE]]]...
    common options: [--where PATH=VALUE]... [--all] [--stat median|mean|min|max]
                    [-o OUT.png|.pdf|.svg] [--title T] [--dpi N] [--size WxH] [--no-pdf]
                    [--dump-data FILE.json]

SWEEP is the sweep's output directory (or its summary.csv). A metric is any
numeric column of summary.csv (s1.iae, s2.max_abs_e_after_settle, steps,
...); an empty field has no value. line: the metric against the swept PATH
--x (default: the first swept path), one line per value of --by (default:
the second, if any), one panel per metric. heat: a heat map of the metric
over --x (default the first swept path) and --y (default the second), each
cell annotated. Runs that share a point (random draws, other swept paths)
are combined by --stat (default median). band: the median and the
--percentiles band of each signal over t across the runs whose CSV the
sweep kept (cfii sweep --keep-csv: OUTDIR/runs/ID.csv), one band per value of
--by, one panel per signal; --scenario draws the limits and bounds as
plot.py does (with the sweep's own --set overrides from sweep.def), and
warns when they differ between the runs drawn (cfii asked at up to 20 of
their swept points). Runs whose status is not ok are left out (and counted)
unless --all; --where keeps only the runs with PATH=VALUE.
"""
import argparse
import glob
import math
import os
import sys
import warnings

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import cfiicsv  # noqa: E402
import cfiiplot  # noqa: E402
from cfiiplot import fail, np, shown, warn  # noqa: E402

cfiiplot.PROG = "plot-sweep"
STATS = ("max", "mean", "median", "min")  # numpy's functions of these names


class Sweep:
    """summary.csv of a sweep: its rows, swept paths and metric columns."""

    def __init__(self, where):
        if os.path.isdir(where):
            self.dir, self.path = where, os.path.join(where, "summary.csv")
            shards = sorted(glob.glob(os.path.join(where, "summary-shard-*.csv")))
            if not os.path.exists(self.path) and shards:
                fail(f"{where} holds shards ({', '.join(os.path.basename(p) for p in shards)}) "
                     f"but no summary.csv: join them with `cfii merge {where}` (and the other "
                     f"shards' folders), or give one shard's file")
        else:
            self.dir, self.path = os.path.dirname(where) or ".", where
        try:
            rows = list(cfiicsv.Reader(self.path))
            if not rows:
                fail(f"{shown(self.path, 400)}: empty, not a sweep's summary.csv")
            self.header = rows[0][1]
            h = self.header
            if "run" not in h or "status" not in h or h.index("status") < h.index("run"):
                fail(f"{shown(self.path, 400)}: not a sweep's summary.csv (no run and status "
                     "columns)")
            for line, r in rows[1:]:
                cfiicsv.check_width(self.path, h, line, r)
        except cfiicsv.CSVError as e:
            fail(str(e))
        self.swept = h[h.index("run") + 1:h.index("status")]
        self.rows = [dict(zip(h, r)) for _, r in rows[1:]]
        if not self.rows:
            fail(f"{shown(self.path, 400)}: a header but no runs")

    def sets(self):
        """The sweep's own --set assignments, from OUTDIR/sweep.def."""
        path = os.path.join(self.dir, "sweep.def")
        try:
            with open(path, "rb") as f:
                data = f.read(cfiicsv.MAX_LINE + 1)
        except FileNotFoundError:
            warn(f"no {shown(path, 400)}: the limits and bounds drawn are the scenario's without "
                 "the sweep's --set")
            return []
        except OSError as e:
            fail(f"{shown(path, 400)}: {e.strerror or e}")
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            fail(f"{shown(path, 400)}: not UTF-8 text, not a sweep.def")
        if len(data) > cfiicsv.MAX_LINE or "\0" in text or not text.startswith("cfii-sweep "):
            fail(f"{shown(path, 400)}: not a sweep.def")
        return [ln[4:] for ln in text.split("\n") if ln.startswith("set=")]

    def keep(self, everything, where):
        """The rows to plot, status ok (unless everything) and every --where,
        and the rows of every --where whatever their status (whose swept
        values are the points of the plot, with a value or without)."""
        rows = self.rows
        for w in where:
            path, eq, value = w.partition("=")
            if not eq or path not in self.swept:
                fail(f"--where {w}: not PATH=VALUE with PATH a swept path "
                     f"({', '.join(self.swept) or 'none'})")
            rows = [r for r in rows if same(r[path], value)]
            if not rows:
                fail(f"--where {w}: no run has that value")
        self.points = rows
        if not everything:
            bad = [r for r in rows if r["status"] != "ok"]
            if bad:
                kinds = {}
                for r in bad:
                    kinds[r["status"]] = kinds.get(r["status"], 0) + 1
                warn(f"left out {len(bad)} of {len(rows)} runs whose status is not ok ("
                     + ", ".join(f"{k}: {n}" for k, n in sorted(kinds.items()))
                     + "); --all keeps them")
                rows = [r for r in rows if r["status"] == "ok"]
            if not rows:
                fail("no run ended ok (--all plots them anyway)")
        return rows

    def path_arg(self, given, default_index, what):
        if given is not None:
            if given not in self.swept:
                fail(f"{what} {given}: not a swept path (swept: {', '.join(self.swept) or 'none'})")
            return given
        if len(self.swept) <= default_index:
            return None
        return self.swept[default_index]

    def metric(self, m):
        if m not in self.header or m in ("run", "status", "message") or m in self.swept:
            numeric = [c for c in self.header if c not in ("run", "status", "message")
                       and c not in self.swept]
            fail(f"--metric {m}: not a metric of {self.path} (metrics: {', '.join(numeric[:14])}"
                 f"{', ...' if len(numeric) > 14 else ''})")
        return m


def same(a, b):
    if a == b:
        return True
    try:
        return float(a) == float(b)
    except ValueError:
        return False


def value(text, what):
    """A metric's field: a number, or NaN when it is empty."""
    if text is None or text.strip() == "":
        return math.nan
    try:
        return float(text)
    except ValueError:
        fail(f"{what}: '{shown(text)}' is not a number")


def levels(rows, path):
    """The values of a swept path among rows, in order (numbers by value,
    else in the order they come), and whether they are all numbers."""
    seen = []
    for r in rows:
        if r[path] not in seen:
            seen.append(r[path])
    try:
        nums = [float(v) for v in seen]
    except ValueError:
        return seen, False
    order = sorted(range(len(seen)), key=lambda i: nums[i])
    return [seen[i] for i in order], True


def combine(vals, stat):
    vals = [v for v in vals if not math.isnan(v)]
    return float(getattr(np, stat)(vals)) if vals else math.nan


def short(path):
    """A swept path's last part for a legend (controller.defaults.eps: eps)."""
    return path.rsplit(".", 1)[-1]


def per_point(sw, rows, keys):
    """(the largest number of runs at one point, the runs per point)."""
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in keys), []).append(r)
    return max(len(g) for g in groups.values()), groups


def note(n, stat):
    return f" ({stat} of up to {n} runs per point)" if n > 1 else ""


def line(sw, rows, a):
    x = sw.path_arg(a.x, 0, "--x")
    if x is None:
        fail("the sweep has no swept path")
    by = sw.path_arg(a.by, 1, "--by") if a.by != "" else None
    if by == x:
        by = None
    metrics = [sw.metric(m) for m in a.metric]
    xs, numeric = levels(sw.points, x)
    bys = levels(sw.points, by)[0] if by else [None]
    n, groups = per_point(sw, rows, [x] + ([by] if by else []))
    fig, axes = cfiiplot.panels(len(metrics), a.title or f"{', '.join(metrics)} against {short(x)}"
                                + note(n, a.stat), a.size, a.dpi)
    pos = [float(v) for v in xs] if numeric else list(range(len(xs)))
    for ax, m in zip(axes, metrics):
        for j, b in enumerate(bys):
            ys = [combine([value(r[m], f"{shown(sw.path, 400)}: {m} of run {shown(r['run'])}")
                           for r in groups.get((v,) + ((b,) if by else ()), [])], a.stat)
                  for v in xs]
            ax.plot(pos, ys, "o-", ms=4, lw=1.2, color=f"C{j % 10}",
                    label=f"{short(by)} = {b}" if by else m, gid=f"{m}|{b}" if by else m)
        ax.set_ylabel(m, fontsize=8)
        if a.log:
            ax.set_yscale("log")
        if by:
            leg = ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False,
                            title=by, title_fontsize=7, borderaxespad=0.0)
            leg._legend_box.align = "left"
    if a.logx and numeric:
        axes[0].set_xscale("log")
    if not numeric:
        axes[-1].set_xticks(pos, xs)
    axes[-1].set_xlabel(x, fontsize=9)
    return fig, {"kind": "line", "x": x, "by": by, "metrics": metrics, "x_values": xs,
                 "by_values": bys if by else []}


def heat(sw, rows, a):
    x = sw.path_arg(a.x, 0, "--x")
    y = sw.path_arg(a.y, 1, "--y")
    if x is None or y is None or x == y:
        fail("a heat map needs two swept paths (--x and --y)")
    if len(a.metric) != 1:
        fail("heat: one --metric")
    m = sw.metric(a.metric[0])
    xs, ys = levels(sw.points, x)[0], levels(sw.points, y)[0]
    n, groups = per_point(sw, rows, [x, y])
    _, everyone = per_point(sw, sw.points, [x, y])
    z = np.array([[combine([value(r[m], f"{shown(sw.path, 400)}: {m} of run {shown(r['run'])}") for r in groups.get((vx, vy), [])],
                           a.stat) for vx in xs] for vy in ys])
    fig, axes = cfiiplot.panels(1, a.title or f"{m} over {short(x)} and {short(y)}" + note(n, a.stat),
                                a.size, a.dpi)
    ax = axes[0]
    ax.grid(False)
    ax.set_facecolor("0.85")  # the cells without a value
    zm = np.ma.masked_invalid(z)
    norm = None
    if a.log:
        if not (zm.compressed() > 0).all():
            fail(f"--log: {m} has values <= 0")
        if not zm.count():
            fail(f"--log: {m} has no finite value to colour")
        cfiiplot.mpl()
        norm = cfiiplot.matplotlib.colors.LogNorm()
    mesh = ax.pcolormesh(np.arange(len(xs) + 1) - 0.5, np.arange(len(ys) + 1) - 0.5, zm,
                         cmap="viridis", norm=norm, shading="flat", gid=f"heat:{m}")
    mesh.cfii_grid = {"x": xs, "y": ys}
    cb = fig.colorbar(mesh, ax=ax, pad=0.02)
    cb.set_label(m, fontsize=8)
    cb.ax.tick_params(labelsize=7)
    if len(xs) * len(ys) <= 200:
        for i in range(len(ys)):
            for j in range(len(xs)):
                v = z[i, j]
                if math.isnan(v):
                    ran = (xs[j], ys[i]) in everyone
                    ax.text(j, i, "not ok" if ran and (xs[j], ys[i]) not in groups else
                            "no value" if ran else "no run", ha="center", va="center",
                            fontsize=7, color="0.3")
                    continue
                r, g, b, _ = mesh.cmap(mesh.norm(v))
                ax.text(j, i, f"{v:.4g}", ha="center", va="center", fontsize=8,
                        color="k" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "w")
    ax.set_xticks(range(len(xs)), xs)
    ax.set_yticks(range(len(ys)), ys)
    ax.set_xlabel(x, fontsize=9)
    ax.set_ylabel(y, fontsize=9)
    return fig, {"kind": "heat", "x": x, "y": y, "metric": m}


def read_run(sw, rid, partial):
    """The columns of run rid's CSV (OUTDIR/runs/ID.csv; with partial, the
    ID.csv.partial of a run that did not end when there is no ID.csv), or
    None when there is none."""
    path = os.path.join(sw.dir, "runs", rid + ".csv")
    if os.path.exists(path):
        return cfiiplot.Run(path)
    if partial and os.path.exists(path + ".partial"):
        return cfiiplot.Run(path + ".partial", partial=True)
    return None


def band(sw, rows, a):
    if not a.signal:
        fail("band: name a signal, --signal COLUMN")
    try:
        lo_p, hi_p = (float(p) for p in a.percentiles.split(","))
    except ValueError:
        fail(f"--percentiles {a.percentiles}: not LO,HI")
    if not 0 <= lo_p < hi_p <= 100:
        fail(f"--percentiles {a.percentiles}: need 0 <= LO < HI <= 100")
    by = sw.path_arg(a.by, 99, "--by") if a.by else None
    runs, missing = {}, []
    for r in rows:
        run = read_run(sw, r["run"], a.all)
        if run is None:
            missing.append(r["run"])
        else:
            runs[r["run"]] = run
    if not runs:
        fail(f"no run's CSV in {os.path.join(sw.dir, 'runs')} (run the sweep with --keep-csv)")
    if missing:
        warn(f"no CSV of {len(missing)} of {len(rows)} runs ({', '.join(missing[:5])}"
             f"{', ...' if len(missing) > 5 else ''}); left out")
    for run in runs.values():  # refused before anything is drawn: a time that goes back or
        run.times()            # is not finite, a missing column, a value that is no number
        for sig in a.signal:
            run[sig]
    sets = sw.sets() if a.scenario else []
    drawn = [[f"{p}={r[p]}" for p in sw.swept] for r in rows if r["run"] in runs]
    limits, bounds = cfiiplot.refs(a, sets, drawn, a.signal)
    # One time grid: the longest run's; a run that ends earlier has no value after its end.
    first = max(runs.values(), key=len)
    t = first["t"]
    if len(t) == 1:
        first.span("t")  # one sample: says so
    groups = {}
    for r in rows:
        if r["run"] in runs:
            groups.setdefault(r[by] if by else None, []).append(r["run"])
    order = levels([r for r in rows if r["run"] in runs], by)[0] if by else [None]
    lo, hi = float(t[0]), float(t[-1])
    xlim, ylims, span = cfiiplot.ranges(a, len(a.signal), lo, hi)
    fig, axes = cfiiplot.panels(len(a.signal), a.title or (
        f"{', '.join(a.signal)}: median and {lo_p:g}\u2013{hi_p:g} % of {len(runs)} runs"),
        a.size, a.dpi)
    pct = f"{lo_p:g}\u2013{hi_p:g} %"
    for n, (ax, sig) in enumerate(zip(axes, a.signal)):
        # the bands' legend on the top panel only; below, the limits and bounds
        legend = n == 0
        colour = {}
        for j, g in enumerate(order):
            ids = groups[g]
            stack = []
            for i in ids:
                rt, rv = runs[i]["t"], runs[i][sig]
                if len(rt) == len(t) and np.array_equal(rt, t):
                    stack.append(rv)
                else:
                    stack.append(np.interp(t, rt, rv, left=np.nan, right=np.nan))
            stack = np.vstack(stack)
            with warnings.catch_warnings():  # a time that no run reaches: NaN, a gap
                warnings.simplefilter("ignore", RuntimeWarning)
                med = np.nanmedian(stack, axis=0)
                plo, phi = np.nanpercentile(stack, [lo_p, hi_p], axis=0)
            c = f"C{j % 10}"
            colour[sig] = c
            name = f"{short(by)} = {g}: " if by else ""
            suffix = f"|{g}" if by else ""
            ax.fill_between(t, plo, phi, color=c, alpha=0.25, lw=0, gid=f"fill:{sig}{suffix}",
                            label=f"{name}{pct}" if legend else "_nolegend_")
            ax.plot(t, plo, color=c, lw=0.5, alpha=0.7, label="_nolegend_",
                    gid=f"p{lo_p:g}:{sig}{suffix}")
            ax.plot(t, phi, color=c, lw=0.5, alpha=0.7, label="_nolegend_",
                    gid=f"p{hi_p:g}:{sig}{suffix}")
            ax.plot(t, med, color=c, lw=1.3, gid=f"median:{sig}{suffix}",
                    label=f"{name}median ({len(ids)} runs)" if legend else "_nolegend_")
        if len(order) > 1:
            colour[sig] = "k"
        cfiiplot.ref_lines(ax, [sig], colour, limits, bounds, *span, "t")
        ax.set_ylabel(sig, fontsize=8)
        cfiiplot.legend_outside(ax)
    axes[-1].set_xlabel("t (s)", fontsize=9)
    cfiiplot.apply_ranges(axes, xlim, ylims, lo, hi)
    return fig, {"kind": "band", "signals": a.signal, "by": by, "percentiles": [lo_p, hi_p],
                 "runs": {"all" if g is None else g: groups[g] for g in order}}


def main():
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("sweep", metavar="SWEEP", help="the sweep's OUTDIR or its summary.csv")
    common.add_argument("--where", action="append", default=[], metavar="PATH=VALUE",
                        help="only the runs with this value of a swept path (may be repeated)")
    common.add_argument("--all", action="store_true", help="also the runs whose status is not ok")
    cfiiplot.add_output_args(common, "OUTDIR/KIND-METRIC.png")
    ap = argparse.ArgumentParser(prog="plot-sweep.py", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    sub = ap.add_subparsers(dest="kind", metavar="KIND", required=True)
    p = sub.add_parser("line", parents=[common], help="a metric against a swept value")
    p.add_argument("--metric", action="append", required=True, metavar="M",
                   help="a column of summary.csv; several: one panel each")
    p.add_argument("--x", metavar="PATH", help="the swept path on the horizontal axis")
    p.add_argument("--by", metavar="PATH", help="one line per value of this swept path "
                   "(default: the second swept path; --by= for none)")
    p.add_argument("--stat", choices=STATS, default="median",
                   help="how runs at the same point are combined (default median)")
    p.add_argument("--log", action="store_true", help="a logarithmic metric axis")
    p.add_argument("--logx", action="store_true", help="a logarithmic swept axis")
    p = sub.add_parser("heat", parents=[common], help="a heat map of a metric over two swept paths")
    p.add_argument("--metric", action="append", required=True, metavar="M")
    p.add_argument("--x", metavar="PATH", help="the swept path across (default: the first)")
    p.add_argument("--y", metavar="PATH", help="the swept path up (default: the second)")
    p.add_argument("--stat", choices=STATS, default="median",
                   help="how runs in the same cell are combined (default median)")
    p.add_argument("--log", action="store_true", help="a logarithmic colour scale")
    p = sub.add_parser("band", parents=[common],
                       help="median and percentile band of a signal over t across the kept runs")
    p.add_argument("--signal", action="append", default=[], metavar="COLUMN",
                   help="a column of the runs' CSV; several: one panel each")
    p.add_argument("--by", metavar="PATH", help="one band per value of this swept path")
    p.add_argument("--percentiles", default="5,95", metavar="LO,HI",
                   help="the band's edges in per cent (default 5,95)")
    cfiiplot.add_range_args(p)
    cfiiplot.add_ref_args(p)
    a = ap.parse_args()

    sw = Sweep(a.sweep)
    what = "-".join(a.metric if a.kind != "band" else a.signal) or a.kind
    cfiiplot.check_output_args(a, os.path.join(sw.dir, f"{a.kind}-{what}.png"))
    rows = sw.keep(a.all, a.where)
    fig, extra = {"line": line, "heat": heat, "band": band}[a.kind](sw, rows, a)
    extra.update(script="plot-sweep.py", summary=sw.path, runs_plotted=[r["run"] for r in rows])
    cfiiplot.finish(fig, a, extra)


if __name__ == "__main__":
    main()
