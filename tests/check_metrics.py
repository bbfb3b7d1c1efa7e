#!/usr/bin/env python3
"""A second computation of cfii's summary metrics, from the CSV alone.

    tests/check_metrics.py CSV SUMMARY.json [--check CHECK.json | --cfii CFII] [-v]

Recomputes every subsystem metric of the summary (max_abs_e,
max_abs_e_after_settle, iae, ise, rms_e_after_settle, time_saturated,
control_energy), every expect item's observed value, `at` and pass, and
t_reached and rows, as docs/metrics.md defines them, from the CSV's rows, the
summary's settle_time, t_start, t_end and each expect item's window and
bound, and the input limits and output.precision of `cfii check SCENARIO
--json -` with the summary's own --set overrides (given as --check FILE, or
run here with --cfii CFII, default $CFII). It was written from
docs/metrics.md, docs/scenario-format.md, the man page and cfii's output
only, not from cfii's sources.

Exit status: 0 when every value agrees, 1 when one does not (each printed:
subsystem or expect item, metric, cfii's value, this one's), 2 when an input
cannot be used (one line: check_metrics: FILE: reason).

The tolerance is derived, not chosen. Every CSV number is the double cfii
used rounded to P significant digits (P = output.precision, or the digits
the number shows when more, as t may have), so it is within half a unit of
its last digit, h = 0.5 * 10^(E - P + 1) with E its decimal exponent; at
P = 17 the decimal identifies the double exactly (h = 0). Every number in
the summary JSON is printed with (at least) 10 significant digits (not
documented: what cfii writes), so cfii's value is within half a unit of its
10th digit. From the per-sample bounds this script propagates a rigorous
interval for each metric, in which the value computed from the unrounded
samples must lie:

- a maximum: [max(|x|-h), max(|x|+h)];
- a trapezoidal sum T = sum (t_{k+1}-t_k)(f_k+f_{k+1})/2: exactly,
  T - T~ = sum dt~_k (phi_k+phi_{k+1})/2 + sum_k tau_k c_k + sum (tau_{k+1}-tau_k)(phi_k+phi_{k+1})/2
  with tau_k, phi_k the errors of t_k and f_k (|.| <= a_k, b_k; b = h for
  |e|, h(2|e|+h) for e^2) and c_k the coefficients of the summation by parts
  (-(f_K+f_{K+1})/2, (f_{k-1}-f_{k+1})/2, (f_{N-1}+f_N)/2): the rounding of
  t cancels between neighbouring intervals, which keeps the bound near
  1e-9 relative at 10 digits instead of 1e-6 (5e-9 on a step of 0.01);
- time saturated: each maximal run of saturated intervals [t_a, t_b] is
  t_b - t_a within a_a + a_b; a sample whose |v| is within its h of uM may
  count or not (both are accepted);
- the RMS: sqrt(I/(t_N - t_s)) over the intervals of I and of the span;
- floating point: the sums' rounding, (N + 10) * 2^-53 * sum|terms| for
  cfii's summation in any order and this one's.

A sample whose time is within its rounding of the settle time or of an
expect window's edge may be on either side: each possibility is tried, and
the summary must agree with one (the same for every metric of the run). The
summary's input numbers (settle_time, t_start, t_end, after, before, max_abs,
the limits) are taken as the decimals they show when they show fewer than 10
digits (values written in the scenario, or sums of them such as the middle
of the run); --fuzzy-inputs gives them half a unit of the 10th digit too.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
from decimal import Decimal, InvalidOperation

JSON_DIGITS = 10  # what cfii prints in its JSON (observed; not documented)
ULP = 2.0 ** -52


class Unusable(Exception):
    pass


def sig_digits(s):
    """Significant digits a decimal string shows, and its decimal exponent (None for zero)."""
    try:
        d = Decimal(s)
    except InvalidOperation:
        raise ValueError(s)
    if not d.is_finite():
        raise ValueError(s)
    if d == 0:
        return 0, None
    digits = d.as_tuple().digits
    i = 0
    while i < len(digits) - 1 and digits[i] == 0:
        i += 1
    return len(digits) - i, d.adjusted()


def half_unit(s, prec):
    """Half a unit of the last digit of s printed with at least prec significant digits."""
    n, e = sig_digits(s)
    if e is None:
        return 0.0  # %g prints a non-zero value as non-zero
    p = max(prec, n)
    if p >= 17:
        return 0.0  # %.17g identifies a double exactly
    return 0.5 * 10.0 ** (e - p + 1)


class Num:
    """A number of the summary JSON, with its text."""

    def __init__(self, s):
        self.s = s
        self.v = float(s)

    def h(self):
        return half_unit(self.s, JSON_DIGITS)

    def __repr__(self):
        return self.s


def load_json(path):
    try:
        with open(path, "rb") as f:
            text = f.read().decode("utf-8")
        return json.loads(text, parse_float=Num, parse_int=Num)
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise Unusable(f"{path}: {getattr(e, 'strerror', None) or e}")


def fmt(x):
    if x is None:
        return "null"
    return repr(x) if isinstance(x, bool) else f"{x:.12g}"


class Run:
    """A CSV's samples: t and its rounding (t, a), the columns read so far, and
    the values computed from them (memo)."""

    def __init__(self, path, prec):
        try:
            with open(path, newline="", encoding="utf-8") as f:
                rows = list(csv.reader(f))
        except (OSError, UnicodeDecodeError, csv.Error) as e:
            raise Unusable(f"{path}: {getattr(e, 'strerror', None) or e}")
        if not rows:
            raise Unusable(f"{path}: empty, no header row")
        header = rows[0]
        if not header or header[0] != "t":
            raise Unusable(f"{path}: the first column is not t")
        if len(set(header)) != len(header):
            raise Unusable(f"{path}: a column name twice")
        self.text = rows[1:]
        if not self.text:
            raise Unusable(f"{path}: a header but no samples")
        for n, row in enumerate(self.text, 2):
            if len(row) != len(header):
                raise Unusable(f"{path}:{n}: {len(row)} fields, the header has {len(header)}")
        self.col = {name: i for i, name in enumerate(header)}
        self.path, self.prec = path, prec
        self.cache, self.memo = {}, {}
        self.t, self.a = self.column("t")
        for k in range(1, len(self.t)):
            if not self.t[k] > self.t[k - 1]:
                raise Unusable(f"{path}:{k + 2}: t does not increase")
        self.N = len(self.t) - 1

    def column(self, name):
        """The column's values and the half units of their last digits."""
        if name in self.cache:
            return self.cache[name]
        if name not in self.col:
            raise Unusable(f"{self.path}: no column '{name}'")
        j = self.col[name]
        x, h = [], []
        for n, row in enumerate(self.text, 2):
            s = row[j]
            try:
                v = float(s)
                if not math.isfinite(v):
                    raise ValueError
                # and the conversion of the decimal to a double, but for 17 digits
                h.append(half_unit(s, self.prec) + abs(v) * (0 if self.prec >= 17 else 2.0 ** -53))
            except ValueError:
                raise Unusable(f"{self.path}:{n}: {name}: '{s}' is not a finite number")
            x.append(v)
        self.cache[name] = (x, h)
        return x, h


_runs = {}


def read_csv(path, prec):
    """The CSV's samples, read once per file (its version) and precision."""
    try:
        st = os.stat(path)
        key = (path, prec, st.st_ino, st.st_size, st.st_mtime_ns) if os.path.isfile(path) else None
    except OSError:
        key = None
    if key in _runs:
        return _runs[key]
    r = Run(path, prec)
    if key:
        _runs[key] = r
    return r


# ---- intervals: a list of alternatives, each None (no value) or (lo, nominal, hi)

def trapezoid(r, f, b, K):
    """The trapezoidal sum of f over the intervals starting at samples K..N-1, with its error bound."""
    t, a, N = r.t, r.a, r.N
    if N - K < 1:
        return 0.0, 0.0
    ks = range(K, N)
    terms = [(t[k + 1] - t[k]) * (f[k] + f[k + 1]) / 2 for k in ks]
    val = math.fsum(terms)
    t1 = math.fsum((t[k + 1] - t[k]) * (b[k] + b[k + 1]) / 2 for k in ks)
    t2 = a[K] * abs(f[K] + f[K + 1]) / 2 + a[N] * abs(f[N - 1] + f[N]) / 2
    t2 += math.fsum(a[k] * abs(f[k - 1] - f[k + 1]) / 2 for k in range(K + 1, N))
    t3 = math.fsum((a[k] + a[k + 1]) * (b[k] + b[k + 1]) / 2 for k in ks)
    fp = 2 * (N - K + 10) * 2.0 ** -53 * math.fsum(abs(x) for x in terms)
    return val, (t1 + t2 + t3) * (1 + 1e-6) + fp


def maximum(x, h, lo, hi):
    """max |x_k| over samples lo..hi: (lo, nominal, hi), None when empty."""
    if lo > hi:
        return None
    m = max(abs(x[k]) for k in range(lo, hi + 1))
    return (max(abs(x[k]) - h[k] for k in range(lo, hi + 1)), m,
            max(abs(x[k]) + h[k] for k in range(lo, hi + 1)))


class Checker:
    def __init__(self, verbose):
        self.verbose = verbose
        self.n = 0
        self.bad = []
        self.worst = {}

    def compare(self, where, what, got, alts, record=True):
        """got: a Num, None or a bool; alts: the alternatives. Returns True when got fits one."""
        fits = False
        for alt in alts:
            if alt is None or isinstance(alt, bool):
                if (got is None and alt is None) or (isinstance(got, bool) and got is alt):
                    fits = True
            elif isinstance(got, Num):
                lo, nom, hi = alt
                hj = got.h()
                if got.v + hj >= lo and got.v - hj <= hi:
                    fits = True
                    if record and nom != 0 and math.isfinite(hi) and math.isfinite(lo):
                        w = max(hi - nom, nom - lo, 0) + hj
                        self.worst[what] = max(self.worst.get(what, 0), w / abs(nom))
        if record:
            self.n += 1
            if not fits:
                self.bad.append((where, what, got, alts))
        return fits

    def describe(self, alts):
        out = []
        for alt in alts:
            if alt is None or isinstance(alt, bool):
                out.append(fmt(alt))
            else:
                lo, nom, hi = alt
                out.append(f"{nom:.12g} [{lo:.12g}, {hi:.12g}]")
        return " or ".join(out)


def boundary(r, edge, edge_h, side):
    """Candidates for the first index k with t_k >= edge (side 'ge') or the last
    with t_k <= edge (side 'le'), given t's rounding and the edge's."""
    t, a, N = r.t, r.a, r.N
    lo_e, hi_e = edge - edge_h, edge + edge_h
    cand = []
    if side == "ge":
        # sample k is surely >= edge, surely < edge, or either
        for k in range(N + 1):
            sl = 4 * ULP * max(1.0, abs(t[k]), abs(edge)) if a[k] or edge_h else 0.0
            if t[k] - a[k] - sl >= hi_e:
                cand.append(k)
                return cand
            if t[k] + a[k] + sl >= lo_e:
                cand.append(k)
        cand.append(N + 1)
        return cand
    for k in range(N, -1, -1):
        sl = 4 * ULP * max(1.0, abs(t[k]), abs(edge)) if a[k] or edge_h else 0.0
        if t[k] + a[k] + sl <= lo_e:
            cand.append(k)
            return cand
        if t[k] - a[k] - sl <= hi_e:
            cand.append(k)
    cand.append(-1)
    return cand


def input_num(x, fuzzy):
    """An input number of the summary (a Num): value and half-width."""
    if x is None or not isinstance(x, Num):
        return None
    n, _ = sig_digits(x.s)
    return x.v, (x.h() if fuzzy or n >= JSON_DIGITS else 0.0)


def expect_results(r, x, hx, los, his, B, B_h, outside):
    """Per candidate window: the alternatives of observed, at and pass."""
    windows = [(lo, hi) for lo in los for hi in his]
    results = []
    for lo, hi in windows:
        mx = maximum(x, hx, lo, hi)
        if mx is None:
            # no sample: no value, and no bound that holds (the doc says
            # pass is null only for a window outside the run)
            pas = [None] if outside else [False, None]
            results.append(([None], [None], pas, None))
            continue
        # `at`: the first sample whose |x| is the maximum
        at_alts = []
        for k in range(lo, hi + 1):
            if abs(x[k]) + hx[k] < mx[0]:
                continue  # surely below the maximum
            if any(abs(x[j]) - hx[j] >= abs(x[k]) + hx[k] for j in range(lo, k)):
                continue  # an earlier sample surely reaches it
            at_alts.append((k, (r.t[k] - r.a[k], r.t[k], r.t[k] + r.a[k]),
                            (abs(x[k]) - hx[k], abs(x[k]), abs(x[k]) + hx[k])))
        if mx[2] <= B - B_h:
            pas = [True]
        elif mx[0] > B + B_h:
            pas = [False]
        else:
            pas = [True, False]
        results.append(([mx], at_alts, pas, mx))
    return results


def memo(r, key, fn, *args):
    """fn(*args), computed once per CSV: the CSV's values do not change between summaries."""
    if key not in r.memo:
        r.memo[key] = fn(*args)
    return r.memo[key]


def subsystem(r, S, uM, uM_h, Ks, ts, ts_h):
    """Subsystem S's metrics as alternatives, and per candidate K the after-settle ones."""
    N = r.N
    settle = {}
    e, he = r.column(S + ".e")
    v, hv = r.column(S + ".v")
    u, hu = r.column(S + ".u")
    m = {}
    m["max_abs_e"] = [maximum(e, he, 0, N)]
    fa = [abs(x) for x in e]
    fs = [x * x for x in e]
    bs = [h * (2 * abs(x) + h) for x, h in zip(e, he)]
    val, b = trapezoid(r, fa, he, 0)
    m["iae"] = [(val - b, val, val + b)]
    val, b = trapezoid(r, fs, bs, 0)
    m["ise"] = [(val - b, val, val + b)]
    fu = [x * x for x in u]
    bu = [h * (2 * abs(x) + h) for x, h in zip(u, hu)]
    val, b = trapezoid(r, fu, bu, 0)
    m["control_energy"] = [(val - b, val, val + b)]
    # time saturated: intervals [t_k, t_{k+1}] whose first sample has |v_k| >= uM
    sure, maybe, nominal = [], [], []
    for k in range(N):
        sl = 4 * ULP * max(abs(v[k]), uM) if hv[k] or uM_h else 0.0
        if abs(v[k]) - hv[k] - sl >= uM + uM_h:
            sure.append(k)
            maybe.append(k)
        elif abs(v[k]) + hv[k] + sl >= uM - uM_h:
            maybe.append(k)
        if abs(v[k]) >= uM:
            nominal.append(k)

    def runs_total(ks, sign):
        tot, err, cnt = [], [], 0
        i = 0
        while i < len(ks):
            j = i
            while j + 1 < len(ks) and ks[j + 1] == ks[j] + 1:
                j += 1
            tot.append(r.t[ks[j] + 1] - r.t[ks[i]])
            err.append(r.a[ks[i]] + r.a[ks[j] + 1])
            cnt += j - i + 1
            i = j + 1
        s = math.fsum(tot)
        return s + sign * (math.fsum(err) + 2 * (cnt + 10) * 2.0 ** -53 * s)

    m["time_saturated"] = [(runs_total(sure, -1), runs_total(nominal, 0), runs_total(maybe, +1))]
    for K in Ks:
        sm = settle.setdefault(K, {})
        sm["max_abs_e_after_settle"] = maximum(e, he, K, N)
        # sqrt(I / (t_N - t_s)), I over the intervals starting at or after t_s
        d_lo = r.t[N] - r.a[N] - ts - ts_h
        d_hi = r.t[N] + r.a[N] - ts + ts_h
        d_nom = r.t[N] - ts
        alts = []
        if K > N or d_lo <= 0:
            alts.append(None)
        if K <= N and d_hi > 0:
            val, b = trapezoid(r, fs, bs, K)
            i_lo, i_hi = max(val - b, 0.0), val + b
            rel = 4 * ULP
            lo = math.sqrt(i_lo / d_hi) * (1 - rel)
            hi = math.sqrt(i_hi / d_lo) * (1 + rel) if d_lo > 0 else math.inf
            nom = math.sqrt(max(val, 0) / d_nom) if d_nom > 0 else math.inf
            alts.append((lo, min(max(nom, lo), hi), hi))
        sm["rms_e_after_settle"] = alts
    return m, settle


def main(argv):
    ap = argparse.ArgumentParser(prog="check_metrics", description=__doc__.split("\n")[0])
    ap.add_argument("csv")
    ap.add_argument("summary")
    ap.add_argument("--check", help="the output of cfii check SCENARIO --json - with the run's --set overrides")
    ap.add_argument("--cfii", help="run CFII check on the summary's scenario and overrides (default: $CFII)")
    ap.add_argument("--fuzzy-inputs", action="store_true",
                    help="the summary's settle time, windows, bounds and limits known to 10 digits only")
    ap.add_argument("-v", "--verbose", action="store_true", help="print every comparison's resolution")
    args = ap.parse_args(argv)
    summ = load_json(args.summary)
    if not isinstance(summ, dict) or not isinstance(summ.get("subsystems"), dict):
        raise Unusable(f"{args.summary}: not a cfii summary (no subsystems)")
    if args.check:
        chk = load_json(args.check)
        where = args.check
    else:
        prog = args.cfii or os.environ.get("CFII")
        if not prog:
            raise Unusable("no --check FILE, --cfii CFII or $CFII to ask for the limits")
        if not isinstance(summ.get("scenario"), str):
            raise Unusable(f"{args.summary}: no scenario")
        cmd = [prog, "check", summ["scenario"], "--json", "-", "--quiet"]
        for o in summ.get("overrides") or []:
            cmd += ["--set", o]
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        if p.returncode != 0:
            raise Unusable(f"{prog} check: exit {p.returncode}: {p.stderr.decode(errors='replace').strip()}")
        try:
            chk = json.loads(p.stdout.decode("utf-8"), parse_float=Num, parse_int=Num)
        except ValueError as e:
            raise Unusable(f"{prog} check --json: {e}")
        where = f"{prog} check"
    try:
        prec = int(chk["precision"].s)
        limits = {s["name"]: s["limit"] for s in chk["subsystems"]}
        for key in ("t_start", "t_end"):
            if chk[key].v != summ[key].v:
                raise Unusable(f"{where}: {key} {chk[key]} is not the summary's {summ[key]}: another run's")
        if set(limits) != set(summ["subsystems"]):
            raise Unusable(f"{where}: subsystems {sorted(limits)}, the summary's {sorted(summ['subsystems'])}")
        fz = args.fuzzy_inputs
        t_start, t_start_h = input_num(summ["t_start"], fz)
        t_end, t_end_h = input_num(summ["t_end"], fz)
        ts, ts_h = input_num(summ["settle_time"], fz)
    except (KeyError, TypeError, AttributeError, ValueError) as e:
        raise Unusable(f"{where} or {args.summary}: not what cfii writes ({e!r})")

    r = read_csv(args.csv, prec)
    ck = Checker(args.verbose)
    N = r.N

    # The run: its samples and where they end.
    ck.compare("run", "rows", summ.get("rows"), [(N + 1, N + 1, N + 1)])
    ck.compare("run", "t_reached", summ.get("t_reached"), [(r.t[N] - r.a[N], r.t[N], r.t[N] + r.a[N])])

    # The settle time: before the start is the start (which the summary
    # gives); after the end, no value.
    ck.compare("run", "settle_time", summ.get("settle_time"), [(t_start - t_start_h, ts, math.inf)])
    if ts + ts_h < t_start - t_start_h:
        ts, ts_h = t_start, t_start_h
    after_end = [False]
    if ts - ts_h > t_end + t_end_h:
        after_end = [True]
    elif ts + ts_h > t_end - t_end_h and (ts_h or t_end_h):
        after_end = [False, True]
    Ks = boundary(r, ts, ts_h, "ge")

    # Per subsystem: the metrics that do not depend on the settle time, and,
    # per candidate first sample K after it, those that do.
    fixed, settle = {}, {}
    for S in sorted(summ["subsystems"]):
        if not isinstance(limits[S], Num):
            raise Unusable(f"{where}: subsystem {S}: no limit")
        uM, uM_h = input_num(limits[S], fz)
        m, sm = memo(r, ("subsystem", S, uM, uM_h, tuple(Ks), ts, ts_h), subsystem, r, S, uM, uM_h, Ks, ts, ts_h)
        fixed[S] = m
        for K in Ks:
            settle.setdefault(K, {})[S] = sm[K]

    for S in sorted(summ["subsystems"]):
        got = summ["subsystems"][S]
        if not isinstance(got, dict):
            raise Unusable(f"{args.summary}: subsystems.{S} is not an object")
        for name in ("max_abs_e", "iae", "ise", "time_saturated", "control_energy"):
            ck.compare(S, name, got.get(name), fixed[S][name])

    # The after-settle metrics: one candidate K (and one answer to "after the
    # end?") must fit every subsystem.
    def settle_alts(K, S, name, end):
        if end:
            return [None]
        a = settle[K][S][name]
        return a if isinstance(a, list) else [a]

    choices = [(K, end) for K in Ks for end in after_end]
    best = None
    for K, end in choices:
        if all(ck.compare(S, name, summ["subsystems"][S].get(name), settle_alts(K, S, name, end), record=False)
               for S in summ["subsystems"] for name in ("max_abs_e_after_settle", "rms_e_after_settle")):
            best = (K, end)
            break
    K, end = best or choices[0]
    if best is None and len(choices) > 1:
        print(f"check_metrics: no first sample after the settle time fits; candidates t = "
              f"{', '.join(fmt(r.t[k]) if k <= N else 'none' for k in Ks)}; shown for the first")
    for S in sorted(summ["subsystems"]):
        for name in ("max_abs_e_after_settle", "rms_e_after_settle"):
            ck.compare(S, name, summ["subsystems"][S].get(name), settle_alts(K, S, name, end))
    ambiguous = len(choices) > 1

    # The expect items.
    items = summ.get("expect") or []
    if not isinstance(items, list):
        raise Unusable(f"{args.summary}: expect is not a list")
    for i, it in enumerate(items):
        try:
            X = it["signal"]
            aft, aft_h = input_num(it["after"], fz)
            bef, bef_h = input_num(it["before"], fz)
            B, B_h = input_num(it["max_abs"], fz)
        except (KeyError, TypeError) as e:
            raise Unusable(f"{args.summary}: expect[{i}]: not what cfii writes ({e!r})")
        x, hx = r.column(X)
        where = f"expect[{i}] {X}"
        outside = aft - aft_h > t_end + t_end_h or bef + bef_h < t_start - t_start_h
        los = boundary(r, aft - 1e-12, aft_h, "ge")
        his = boundary(r, bef + 1e-12, bef_h, "le")
        ambiguous |= len(los) > 1 or len(his) > 1
        results = memo(r, ("expect", X, tuple(los), tuple(his), B, B_h, outside), expect_results,
                       r, x, hx, los, his, B, B_h, outside)
        got = (it.get("observed"), it.get("at"), it.get("pass"))
        fit = None
        for res in results:
            obs_alts, at_alts, pas, mx = res
            if mx is None:
                ok = (ck.compare(where, "observed", got[0], obs_alts, record=False)
                      and ck.compare(where, "at", got[1], [None], record=False))
            else:
                ok = any(ck.compare(where, "observed", got[0], [ov], record=False)
                         and ck.compare(where, "at", got[1], [tv], record=False) for _, tv, ov in at_alts)
            if ok and ck.compare(where, "pass", got[2], pas, record=False):
                fit = res
                break
        obs_alts, at_alts, pas, mx = fit or results[0]
        if mx is None:
            ck.compare(where, "observed", got[0], obs_alts)
            ck.compare(where, "at", got[1], [None])
        else:
            ck.compare(where, "observed", got[0], [mx])
            good = [tv for _, tv, ov in at_alts if ck.compare(where, "observed", got[0], [ov], record=False)]
            ck.compare(where, "at", got[1], good or [tv for _, tv, _ in at_alts])
        ck.compare(where, "pass", got[2], pas)

    for where, what, got, alts in ck.bad:
        print(f"MISMATCH {where} {what}: cfii {fmt(got.v) if isinstance(got, Num) else fmt(got)}, "
              f"recomputed {ck.describe(alts)}")
    if ck.verbose:
        for what in sorted(ck.worst):
            print(f"  {what}: agreement required to {ck.worst[what]:.2g} relative (largest)")
    note = " (a sample on the settle time or a window's edge within the rounding: either side accepted)" \
        if ambiguous else ""
    if ck.bad:
        print(f"check_metrics: {args.csv}: {len(ck.bad)} of {ck.n} comparisons disagree{note}")
        return 1
    print(f"check_metrics: {args.csv}: {ck.n} comparisons agree{note}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except Unusable as e:
        print(f"check_metrics: {e}", file=sys.stderr)
        sys.exit(2)
