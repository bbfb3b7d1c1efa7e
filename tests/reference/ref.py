#!/usr/bin/env python3
"""Independent reference implementation of the closed loop of docs/model.md.

Written from docs/model.md and docs/scenario-format.md alone (never from
cfii's C sources), so that a wrong equation in either shows up as a
disagreement.  It reads a cfii scenario (YAML), applies --set overrides,
translates the muparser expressions into Python, builds the closed loop
(plant, exosystems, one controller block per subsystem, in the state layout of
docs/model.md section 2) and integrates it with SciPy's Radau method,
stopping and restarting at every switching |v_j| = uM_j of the saturation so
that no step straddles the kink.

Usage:
  ref.py SCENARIO [--set P=V]... -o OUT.csv[.gz] [--every K] [--rtol R] [--atol A]
  ref.py SCENARIO [--set P=V]... --rhs-t T --rhs-y "Y1 Y2 ..."   (one right-hand side)
  ref.py SCENARIO [--set P=V]... --layout                          (state layout)
"""

import argparse
import gzip
import math
import re
import sys
import time as _time

import numpy as np
import yaml
from scipy.integrate import Radau
from scipy.optimize import brentq


class ScenarioError(Exception):
    pass


# ---------------------------------------------------------------- YAML, --set

def unshare(node):
    """Deep copy that does NOT preserve YAML aliases (an override changes the
    path it names and nothing else, docs/scenario-format.md)."""
    if isinstance(node, dict):
        return {k: unshare(v) for k, v in node.items()}
    if isinstance(node, list):
        return [unshare(v) for v in node]
    return node


def load_yaml(path):
    with open(path) as fh:
        tree = yaml.safe_load(fh)
    if not isinstance(tree, dict):
        raise ScenarioError("%s: not a mapping" % path)
    return unshare(tree)


def apply_set(tree, assignment):
    if "=" not in assignment:
        raise ScenarioError("--set %s: expected PATH=VALUE" % assignment)
    path, text = assignment.split("=", 1)
    value = yaml.safe_load(text) if text.strip() != "" else None
    parts = path.split(".")
    node = tree
    for i, key in enumerate(parts):
        last = i == len(parts) - 1
        if isinstance(node, list):
            idx = int(key)
            if last:
                node[idx] = value
            else:
                node = node[idx]
        elif isinstance(node, dict):
            if last:
                node[key] = value
            else:
                if key not in node or node[key] is None:
                    node[key] = {}
                node = node[key]
        else:
            raise ScenarioError("--set %s: %s is not a mapping or list" % (assignment, key))


# ---------------------------------------------------------------- expressions

_TOKEN = re.compile(r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)"
                    r"|(?P<id>[A-Za-z_][A-Za-z0-9_]*)"
                    r"|(?P<op>&&|\|\||<=|>=|==|!=|[-+*/^(),?:<>]))")

# muparser's built-in functions (docs/scenario-format.md): name -> (python, arity)
# name -> (numpy version, scalar version, arity; -1: variadic)
FUNCS = {
    "sin": (np.sin, math.sin, 1), "cos": (np.cos, math.cos, 1), "tan": (np.tan, math.tan, 1),
    "asin": (np.arcsin, math.asin, 1), "acos": (np.arccos, math.acos, 1),
    "atan": (np.arctan, math.atan, 1),
    "sinh": (np.sinh, math.sinh, 1), "cosh": (np.cosh, math.cosh, 1), "tanh": (np.tanh, math.tanh, 1),
    "asinh": (np.arcsinh, math.asinh, 1), "acosh": (np.arccosh, math.acosh, 1),
    "atanh": (np.arctanh, math.atanh, 1),
    "exp": (np.exp, math.exp, 1), "ln": (np.log, math.log, 1),
    "log": (np.log, math.log, 1),      # muparser >= 2: log is the natural logarithm
    "log2": (np.log2, math.log2, 1), "log10": (np.log10, math.log10, 1),
    "sqrt": (np.sqrt, math.sqrt, 1),
    "abs": (np.abs, abs, 1), "sign": (np.sign, lambda x: (x > 0) - (x < 0) + 0.0, 1),
    "rint": (np.rint, lambda x: float(round(x)), 1),
    "min": (None, None, -1), "max": (None, None, -1), "sum": (None, None, -1), "avg": (None, None, -1),
}
CONSTS = {"pi": repr(math.pi), "_pi": repr(math.pi), "_e": repr(math.e)}


def _min(*a):
    r = a[0]
    for x in a[1:]:
        r = np.minimum(r, x)
    return r


def _max(*a):
    r = a[0]
    for x in a[1:]:
        r = np.maximum(r, x)
    return r


def _sum(*a):
    r = a[0]
    for x in a[1:]:
        r = r + x
    return r


def _avg(*a):
    return _sum(*a) / len(a)


def _b(c):
    return np.where(c, 1.0, 0.0)


def _spow(a, b):
    try:
        return math.pow(a, b)
    except (ValueError, OverflowError):
        return float(np.power(a, b))


# the same compiled expression runs on Python floats (one right-hand side) or
# on NumPy rows (the columns of a difference-quotient Jacobian at once)
VEC_GLOBALS = {"F_min": _min, "F_max": _max, "F_sum": _sum, "F_avg": _avg,
               "F_b": _b, "F_where": lambda c, a, b: np.where(c != 0, a, b),
               "F_pow": np.power, "__builtins__": {}}
SCA_GLOBALS = {"F_min": min, "F_max": max, "F_sum": lambda *a: sum(a),
               "F_avg": lambda *a: sum(a) / len(a),
               "F_b": lambda c: 1.0 if c else 0.0, "F_where": lambda c, a, b: a if c != 0 else b,
               "F_pow": _spow, "__builtins__": {}}
for _k, (_v, _s, _n) in FUNCS.items():
    if _v is not None:
        VEC_GLOBALS["F_" + _k] = _v
        SCA_GLOBALS["F_" + _k] = _s


class _Parser:
    """Recursive descent for muparser syntax -> Python source.
    Precedence, lowest first: ?:, ||, &&, comparisons, + -, * /, unary - +,
    ^ (right associative; -a^b = -(a^b), a^-b allowed)."""

    def __init__(self, text):
        self.text = text
        self.toks = []
        pos = 0
        text = text.rstrip()
        while pos < len(text):
            m = _TOKEN.match(text, pos)
            if not m or m.end() == pos:
                raise ScenarioError("expression %r: cannot parse at %d" % (self.text, pos))
            pos = m.end()
            kind = m.lastgroup
            self.toks.append((kind, m.group(kind)))
        self.i = 0
        self.names = set()

    def peek(self):
        return self.toks[self.i] if self.i < len(self.toks) else (None, None)

    def take(self, op=None):
        tok = self.peek()
        if op is not None and tok[1] != op:
            raise ScenarioError("expression %r: expected %r" % (self.text, op))
        self.i += 1
        return tok

    def parse(self):
        out = self.ternary()
        if self.i != len(self.toks):
            raise ScenarioError("expression %r: trailing %r" % (self.text, self.peek()[1]))
        return out

    def ternary(self):
        c = self.lor()
        if self.peek()[1] == "?":
            self.take()
            a = self.ternary()
            self.take(":")
            b = self.ternary()
            return "F_where(%s, %s, %s)" % (c, a, b)
        return c

    def lor(self):
        a = self.land()
        while self.peek()[1] == "||":
            self.take()
            b = self.land()
            a = "F_b(((%s) != 0) | ((%s) != 0))" % (a, b)
        return a

    def land(self):
        a = self.cmp()
        while self.peek()[1] == "&&":
            self.take()
            b = self.cmp()
            a = "F_b(((%s) != 0) & ((%s) != 0))" % (a, b)
        return a

    def cmp(self):
        a = self.add()
        while self.peek()[1] in ("<", ">", "<=", ">=", "==", "!="):
            op = self.take()[1]
            b = self.add()
            a = "F_b((%s) %s (%s))" % (a, op, b)
        return a

    def add(self):
        a = self.mul()
        while self.peek()[1] in ("+", "-"):
            op = self.take()[1]
            b = self.mul()
            a = "(%s %s %s)" % (a, op, b)
        return a

    def mul(self):
        a = self.unary()
        while self.peek()[1] in ("*", "/"):
            op = self.take()[1]
            b = self.unary()
            a = "(%s %s %s)" % (a, op, b)
        return a

    def unary(self):
        if self.peek()[1] in ("-", "+"):
            op = self.take()[1]
            a = self.unary()
            return "(%s%s)" % (op, a)
        return self.power()

    def power(self):
        a = self.primary()
        if self.peek()[1] == "^":
            self.take()
            b = self.unary()          # right associative, allows a^-b
            return "F_pow(%s, %s)" % (a, b)
        return a

    def primary(self):
        kind, val = self.take()
        if kind == "num":
            return repr(float(val))
        if kind == "id":
            if self.peek()[1] == "(":
                if val not in FUNCS:
                    raise ScenarioError("expression %r: unknown function %s" % (self.text, val))
                self.take("(")
                args = [self.ternary()]
                while self.peek()[1] == ",":
                    self.take()
                    args.append(self.ternary())
                self.take(")")
                arity = FUNCS[val][2]
                if arity >= 0 and len(args) != arity:
                    raise ScenarioError("expression %r: %s takes %d argument(s)" % (self.text, val, arity))
                return "F_%s(%s)" % (val, ", ".join(args))
            if val in CONSTS:
                return CONSTS[val]
            self.names.add(val)
            return "V_" + val
        if val == "(":
            a = self.ternary()
            self.take(")")
            return "(%s)" % a
        raise ScenarioError("expression %r: unexpected %r" % (self.text, val))


class Expr:
    def __init__(self, text):
        if isinstance(text, bool):
            raise ScenarioError("expected an expression, got %r" % text)
        if isinstance(text, (int, float)):
            text = repr(float(text))
        self.text = str(text)
        p = _Parser(self.text)
        self.py = p.parse()
        self.names = p.names
        self.code = compile(self.py, "<expr %s>" % self.text, "eval")

    def __call__(self, ns, G=VEC_GLOBALS):
        return eval(self.code, G, ns)


def topo_order(items, deps):
    """items: ordered names; deps: name -> set of names (only items count)."""
    order, state = [], {}

    def visit(n, stack):
        s = state.get(n)
        if s == 2:
            return
        if s == 1:
            raise ScenarioError("signal cycle through %s" % n)
        state[n] = 1
        for d in sorted(deps[n] & set(items), key=items.index):
            visit(d, stack + [n])
        state[n] = 2
        order.append(n)

    for n in items:
        visit(n, [])
    return order


# ---------------------------------------------------------------- the model

BUILTIN_GAINS = {"k": 5.0, "c": 5.0, "eps": 1.5, "gamma": 2.0, "sigma": 0.01, "h": 5.0,
                 "psi": 1e-4, "Psi": 0.01, "vartheta": 0.01, "gamma_N": None}
GAIN_KEYS = list(BUILTIN_GAINS)


class Channel:
    pass


class Subsystem:
    pass


class Model:
    def __init__(self, tree):
        self.tree = tree
        # parameters, in order
        self.params = {}
        for name, val in (tree.get("parameters") or {}).items():
            self.params[name] = self._num(val)
        self.base_ns = {"V_" + k: v for k, v in self.params.items()}

        plant = tree["plant"]
        self.state_names = list(plant["states"].keys())
        self.state_init = [self._num((plant["states"][s] or {}).get("init", 0)) for s in self.state_names]
        self.state_rate = [Expr(plant["states"][s]["rate"]) for s in self.state_names]
        self.inputs = list(plant["inputs"].keys())
        self.limits = {u: self._num(plant["inputs"][u]["limit"]) for u in self.inputs}

        # exosystems
        self.exo = []          # list of dicts
        idx = len(self.state_names)
        for dname, d in (tree.get("disturbances") or {}).items():
            e = {"name": dname, "offset": idx}
            if "W" in d:
                W = self._mat(d["W"])
                r = W.shape[0]
                e["kind"] = "linear"
                e["W"] = W
                e["C"] = [self._num(c) for c in d["C"]]
                e["Wl"] = W.tolist()
                e["init"] = [self._num(x) for x in (d.get("init") or [0] * r)]
                vp = d.get("varpi")
                e["varpi"] = [Expr(x) for x in vp] if vp is not None else None
                e["r"] = r
                e["snames"] = []
            else:
                e["kind"] = "general"
                e["snames"] = list(d["states"].keys())
                e["init"] = [self._num((d["states"][s] or {}).get("init", 0)) for s in e["snames"]]
                e["rates"] = [Expr(d["states"][s]["rate"]) for s in e["snames"]]
                e["output"] = Expr(d["output"])
                e["r"] = len(e["snames"])
            idx += e["r"]
            self.exo.append(e)
        self.n_truth = idx

        # signals
        sig = tree.get("signals") or {}
        self.signal_names = list(sig.keys())
        sexpr = {k: Expr(v) for k, v in sig.items()}
        order = topo_order(self.signal_names, {k: sexpr[k].names for k in self.signal_names})
        self.signals = [(k, sexpr[k]) for k in order]

        # controller
        ctl = tree["controller"]
        self.adaptation = ctl.get("adaptation") or "ii"
        self.last_step = ctl.get("last_step") or "bounding"
        if self.adaptation not in ("ii", "lyapunov"):
            raise ScenarioError("controller.adaptation: %r" % self.adaptation)
        if self.last_step not in ("bounding", "nussbaum"):
            raise ScenarioError("controller.last_step: %r" % self.last_step)
        self.tau = self._num(ctl.get("tau", 1.0), 1.0)
        self.tau_alpha = self._num(ctl.get("tau_alpha", 0.01), 0.01)
        defaults = dict(BUILTIN_GAINS)
        for k, v in (ctl.get("defaults") or {}).items():
            if v is not None:
                defaults[k] = v
        self.subs = []
        for sd in ctl["subsystems"]:
            s = Subsystem()
            s.name = sd["name"]
            s.input = sd["input"]
            s.uM = self.limits[s.input]
            s.yr = Expr(sd["yr"])
            s.yr_dot = Expr(sd["yr_dot"])
            s.chihat0 = self._num(sd.get("chihat0", 0), 0.0)
            g = dict(defaults)
            for k in GAIN_KEYS:
                if sd.get(k) is not None:
                    g[k] = sd[k]
            chans = sd["channels"]
            n = len(chans)
            s.n = n
            s.k = self._list(g["k"], n + 1)
            s.c = self._list(g["c"], n + 1)
            s.eps = self._num(g["eps"])
            s.h = self._num(g["h"])
            s.psi = self._num(g["psi"])
            s.Psi = self._num(g["Psi"])
            s.vartheta = self._num(g["vartheta"])
            s.gamma_N = self._num(g["gamma_N"]) if g["gamma_N"] is not None else s.psi
            # eps^i c_i, i = 1..n+1 (eqs. 8, 24, 36, 38)
            s.ec = [s.eps ** (i + 1) * s.c[i] for i in range(n + 1)]
            sub_gamma = self._num(g["gamma"])
            sub_sigma = self._num(g["sigma"])
            s.ch = []
            for i, cd in enumerate(chans):
                c = Channel()
                c.state = Expr(cd["state"])
                phi = cd.get("phi") or []
                c.phi = [Expr(p) for p in phi]
                c.q = len(c.phi)
                th0 = cd.get("thhat0")
                c.thhat0 = [self._num(x) for x in th0] if th0 is not None else [0.0] * c.q
                c.f = Expr(cd["f"]) if cd.get("f") is not None else None
                if cd.get("k") is not None:
                    s.k[i] = self._num(cd["k"])
                c.gamma = self._num(cd["gamma"]) if cd.get("gamma") is not None else sub_gamma
                c.sigma = self._num(cd["sigma"]) if cd.get("sigma") is not None else sub_sigma
                dm = cd.get("disturbance")
                if dm is not None:
                    c.W = self._mat(dm["W"])
                    c.r = c.W.shape[0]
                    c.Wl = c.W.tolist()
                    c.Cl = [self._num(x) for x in dm["C"]]
                    c.Gl = [self._num(x) for x in dm["Gamma"]]
                    if len(c.Cl) != c.r or len(c.Gl) != c.r or c.W.shape != (c.r, c.r):
                        raise ScenarioError("%s: observer dimensions" % s.name)
                    e0 = dm.get("etahf0")
                    c.etahf0 = [self._num(x) for x in e0] if e0 is not None else [0.0] * c.r
                else:
                    c.r = 0
                s.ch.append(c)
            s.Q = sum(c.q for c in s.ch)
            s.R = sum(c.r for c in s.ch)
            s.size = 3 * n + 4 + 2 * s.Q + s.R
            self.subs.append(s)
        # layout
        off = self.n_truth
        for s in self.subs:
            s.off = off
            s.i_v = off
            s.i_chi = off + 1
            s.i_xi = off + 2
            s.i_zf = s.i_xi + n_plus(s)
            s.i_af = s.i_zf + n_plus(s)
            o = s.i_af + s.n
            for c in s.ch:
                c.i_phif = o
                o += c.q
            for c in s.ch:
                c.i_th = o
                o += c.q
            for c in s.ch:
                c.i_eta = o
                o += c.r
            assert o == off + s.size
            off += s.size
        self.N = off
        inert = ctl.get("inertia")
        if inert is not None:
            self.M = self._mat(inert)
            m = len(self.subs)
            if self.M.shape != (m, m):
                raise ScenarioError("controller.inertia must be %dx%d" % (m, m))
            self.Minv = np.linalg.inv(self.M)
            self.Ml = self.M.tolist()
            self.Minvl = self.Minv.tolist()
        else:
            self.M = None
        tm = tree["time"]
        self.t0 = self._num(tm.get("start", 0), 0.0)
        self.t_end = self._num(tm["end"])
        self.t_step = self._num(tm.get("step", 0.01), 0.01)
        self.driven = {s.input: s for s in self.subs}

    # ---- helpers
    def _num(self, val, default=None):
        if val is None:
            if default is None:
                raise ScenarioError("missing number")
            return float(default)
        if isinstance(val, bool):
            raise ScenarioError("expected a number, got %r" % val)
        if isinstance(val, (int, float)):
            return float(val)
        e = Expr(val)
        ns = {"V_" + k: v for k, v in self.params.items()}
        return float(e(ns))

    def _list(self, val, n):
        if isinstance(val, list):
            if len(val) != n:
                raise ScenarioError("gain list of length %d, expected %d" % (len(val), n))
            return [self._num(x) for x in val]
        return [self._num(val)] * n

    def _mat(self, val):
        return np.array([[self._num(x) for x in row] for row in val], dtype=float)

    # ---- columns
    def columns(self):
        cols = ["t"] + self.state_names + [e["name"] for e in self.exo] + self.signal_names
        for s in self.subs:
            p = s.name + "."
            cols += [p + "yr", p + "y", p + "e", p + "v", p + "u", p + "w",
                     p + ("nussbaum_X" if self.last_step == "nussbaum" else "chihat")]
            for i, c in enumerate(s.ch):
                cols += [p + "est%d_%d" % (i + 1, k + 1) for k in range(c.q)]
            for i, c in enumerate(s.ch):
                if c.r:
                    cols.append(p + "dhat%d" % (i + 1))
        return cols

    def value_columns(self):
        """The columns of rhs.txt's `value` lines."""
        out = []
        for s in self.subs:
            p = s.name + "."
            out += [p + "w", p + "u", p + "v"]
            for i, c in enumerate(s.ch):
                out += [p + "est%d_%d" % (i + 1, k + 1) for k in range(c.q)]
            for i, c in enumerate(s.ch):
                if c.r:
                    out.append(p + "dhat%d" % (i + 1))
            out.append(p + "e")
        return out

    def layout(self):
        names = list(self.state_names)
        for e in self.exo:
            if e["kind"] == "linear":
                names += ["%s.eta%d" % (e["name"], k + 1) for k in range(e["r"])]
            else:
                names += list(e["snames"])
        for s in self.subs:
            p = s.name + "."
            names += [p + "v", p + "chihat"]
            names += [p + "xi%d" % (i + 1) for i in range(s.n + 1)]
            names += [p + "zf%d" % (i + 1) for i in range(s.n + 1)]
            names += [p + "af%d" % (i + 1) for i in range(s.n)]
            for i, c in enumerate(s.ch):
                names += [p + "phif%d_%d" % (i + 1, k + 1) for k in range(c.q)]
            for i, c in enumerate(s.ch):
                names += [p + "thhat%d_%d" % (i + 1, k + 1) for k in range(c.q)]
            for i, c in enumerate(s.ch):
                names += [p + "etahf%d_%d" % (i + 1, k + 1) for k in range(c.r)]
        return names

    # ---- saturation modes: -1 (u = -uM), 0 (u = v), +1 (u = uM)
    def mode_of(self, y):
        m = []
        for s in self.subs:
            v = y[s.i_v]
            m.append(1 if v > s.uM else (-1 if v < -s.uM else 0))
        return tuple(m)

    # ---- the truth's namespace (t, parameters, states, inputs, disturbances, signals)
    def _namespace(self, t, y, mode, G=VEC_GLOBALS):
        ns = dict(self.base_ns)
        ns["V_t"] = t
        for i, name in enumerate(self.state_names):
            ns["V_" + name] = y[i]
        zero = 0.0 * y[0]
        for u in self.inputs:
            ns["V_" + u] = zero
        for j, s in enumerate(self.subs):
            v = y[s.i_v]
            if mode is None:
                u = np.clip(v, -s.uM, s.uM) if G is VEC_GLOBALS else min(max(v, -s.uM), s.uM)
            elif mode[j] == 0:
                u = v
            else:
                u = mode[j] * s.uM + zero
            ns["V_" + s.input] = u
        for e in self.exo:
            o = e["offset"]
            if e["kind"] == "linear":
                d = zero
                for k in range(e["r"]):
                    d = d + e["C"][k] * y[o + k]
            else:
                for k, sn in enumerate(e["snames"]):
                    ns["V_" + sn] = y[o + k]
                d = e["output"](ns, G)
            ns["V_" + e["name"]] = d
        for name, ex in self.signals:
            ns["V_" + name] = ex(ns, G)
        return ns

    # ---- the closed-loop right-hand side (docs/model.md section 3, 6)
    def rhs(self, t, y, mode=None, want=False):
        if y.ndim == 2 and y.shape[1] == 1:
            # Radau's vectorized single call
            return self.rhs(t, y[:, 0], mode, want)[:, None]
        if y.ndim == 1:
            # one right-hand side: Python floats and the math module
            G = SCA_GLOBALS
            tanh, sqrt, cos = math.tanh, math.sqrt, math.cos
            y = y.tolist()
            ydot = [0.0] * self.N
            t = float(t)
        else:
            # the columns of a difference-quotient Jacobian, as NumPy rows
            G = VEC_GLOBALS
            tanh, sqrt, cos = np.tanh, np.sqrt, np.cos
            ydot = np.zeros_like(y, dtype=float)
        ns = self._namespace(t, y, mode, G)
        zero = 0.0 * y[0]
        # plant
        for i, ex in enumerate(self.state_rate):
            ydot[i] = ex(ns, G)
        # exosystems
        for e in self.exo:
            o = e["offset"]
            if e["kind"] == "linear":
                W = e["Wl"]
                for a in range(e["r"]):
                    acc = zero
                    for b in range(e["r"]):
                        if W[a][b] != 0.0:
                            acc = acc + W[a][b] * y[o + b]
                    if e["varpi"] is not None:
                        acc = acc + e["varpi"][a](ns, G)
                    ydot[o + a] = acc
            else:
                for k, ex in enumerate(e["rates"]):
                    ydot[o + k] = ex(ns, G)

        tau, tau_a = self.tau, self.tau_alpha
        inertia = self.M is not None
        vals = {}
        W_ = []   # per-subsystem work dicts
        # steps 1-3 for all subsystems
        for s in self.subs:
            n = s.n
            d = {}
            d["yr"] = s.yr(ns, G) + zero
            d["yrd"] = s.yr_dot(ns, G) + zero
            x = [c.state(ns, G) + zero for c in s.ch]
            d["x"] = x
            d["phi"] = [[p(ns, G) + zero for p in c.phi] for c in s.ch]
            d["f"] = [(c.f(ns, G) + zero) if c.f is not None else zero for c in s.ch]
            v = y[s.i_v]
            th = tanh(v / s.uM)
            g = s.uM * th
            chi = 1.0 - th * th
            d["v"], d["g"], d["chi"] = v, g, chi
            xi = [y[s.i_xi + i] for i in range(n + 1)]
            zf = [y[s.i_zf + i] for i in range(n + 1)]
            af = [y[s.i_af + i] for i in range(n)]
            d["xi"], d["zf"], d["af"] = xi, zf, af
            # step 2: errors (eq. 7)
            z = [None] * (n + 1)
            z[0] = x[0] - d["yr"] - xi[0]
            for i in range(1, n):
                z[i] = x[i] - af[i - 1] - xi[i]
            z[n] = g - af[n - 1] - xi[n]
            d["z"] = z
            # step 3: command filters (eq. 6)
            zfd = [(z[i] - zf[i]) / tau for i in range(n + 1)]
            d["zfd"] = zfd
            phif, phifd = [], []
            for i, c in enumerate(s.ch):
                pf = [y[c.i_phif + k] for k in range(c.q)]
                pfd = [(d["phi"][i][k] - pf[k]) / tau for k in range(c.q)]
                phif.append(pf)
                phifd.append(pfd)
                for k in range(c.q):
                    ydot[c.i_phif + k] = pfd[k]
            d["phif"], d["phifd"] = phif, phifd
            for i in range(n + 1):
                ydot[s.i_zf + i] = zfd[i]
            W_.append(d)
        # p = M zf_{.,n}, pdot = M zfdot_{.,n}  (section 6.2)
        m = len(self.subs)
        if inertia:
            p, pd = [], []
            for a in range(m):
                acc, accd = zero, zero
                for b in range(m):
                    sb = self.subs[b]
                    acc = acc + self.Ml[a][b] * W_[b]["zf"][sb.n - 1]
                    accd = accd + self.Ml[a][b] * W_[b]["zfd"][sb.n - 1]
                p.append(acc)
                pd.append(accd)
        # step 4 for all subsystems
        for j, s in enumerate(self.subs):
            d = W_[j]
            n = s.n
            zf, zfd, xi, af = d["zf"], d["zfd"], d["xi"], d["af"]
            alpha = [None] * n
            afd = [None] * n
            d["est"], d["dhat"] = [], []
            for i in range(n):
                c = s.ch[i]
                ki = s.k[i]
                zfm1 = zf[i - 1] if i > 0 else zero
                zfdm1 = zfd[i - 1] if i > 0 else zero
                S = -zfm1 - ki * zf[i] + zf[i + 1]
                if inertia and i == n - 1:
                    zed, zedd = p[j], pd[j]
                else:
                    zed, zedd = zf[i], zfd[i]
                pf, pfd = d["phif"][i], d["phifd"][i]
                # (b) estimator
                Theta, Thetad = [], []
                for k in range(c.q):
                    th_ = y[c.i_th + k]
                    gm, sg = c.gamma, c.sigma
                    if self.adaptation == "ii":
                        beta = gm * pf[k] * zed
                        Th = th_ + beta
                        thd = -gm * pf[k] * S - gm * pfd[k] * zed - gm * sg * Th
                        betad = gm * (pfd[k] * zed + pf[k] * zedd)
                        Thd = thd + betad
                    else:
                        Th = th_
                        thd = gm * pf[k] * zf[i] - gm * sg * th_
                        Thd = thd
                    ydot[c.i_th + k] = thd
                    Theta.append(Th)
                    Thetad.append(Thd)
                d["est"].append(Theta)
                # (c) observer
                if c.r:
                    eh = [y[c.i_eta + a] for a in range(c.r)]
                    arg = [eh[a] + c.Gl[a] * zed for a in range(c.r)]
                    ehd = []
                    for a in range(c.r):
                        acc = zero
                        for b in range(c.r):
                            if c.Wl[a][b] != 0.0:
                                acc = acc + c.Wl[a][b] * arg[b]
                        ehd.append(acc - c.Gl[a] * S)
                        ydot[c.i_eta + a] = ehd[a]
                    dhat = zero
                    dhatd = zero
                    for a in range(c.r):
                        dhat = dhat + c.Cl[a] * arg[a]
                        dhatd = dhatd + c.Cl[a] * (ehd[a] + c.Gl[a] * zedd)
                    d["dhat"].append(dhat)
                else:
                    dhat = zero
                    dhatd = zero
                # (d) filtered equivalent virtual control
                thphi = zero
                thdphi = zero
                thphid = zero
                for k in range(c.q):
                    thphi = thphi + Theta[k] * pf[k]
                    thdphi = thdphi + Thetad[k] * pf[k]
                    thphid = thphid + Theta[k] * pfd[k]
                abf = -zfm1 - ki * zf[i] - thphi - dhat
                # (e) its rate
                abfd = -zfdm1 - ki * zfd[i] - thdphi - thphid - dhatd
                # (f) undo the command filter
                ab = tau * abfd + abf
                prev = d["yrd"] if i == 0 else afd[i - 1]
                if inertia and i == n - 1:
                    d["abar_n"] = ab
                    d["a_n"] = prev
                else:
                    # (g) virtual control
                    alpha[i] = ab - s.ec[i] * xi[0] - d["f"][i] + prev
                    # (h) virtual-control filter
                    afd[i] = (alpha[i] - af[i]) / tau_a
            d["alpha"], d["afd"] = alpha, afd
        # M-weighted last step: alpha_{.,n}, xi_{.,n}' (section 6.2)
        if inertia:
            E = [s.ec[s.n - 1] for s in self.subs]
            for a in range(m):
                sa = self.subs[a]
                acc = W_[a]["abar_n"] - W_[a]["f"][sa.n - 1]
                for b in range(m):
                    if self.Ml[a][b] != 0.0:
                        acc = acc - self.Ml[a][b] * E[b] * W_[b]["xi"][0] + self.Ml[a][b] * W_[b]["a_n"]
                W_[a]["alpha"][sa.n - 1] = acc
                W_[a]["afd"][sa.n - 1] = (acc - W_[a]["af"][sa.n - 1]) / tau_a
            rvec = []
            for b in range(m):
                sb = self.subs[b]
                db = W_[b]
                rvec.append(db["xi"][sb.n] + db["af"][sb.n - 1] - db["alpha"][sb.n - 1])
            xin_dot = []
            for a in range(m):
                acc = -E[a] * W_[a]["xi"][0]
                for b in range(m):
                    if self.Minvl[a][b] != 0.0:
                        acc = acc + self.Minvl[a][b] * rvec[b]
                xin_dot.append(acc)
        # steps 5 and 6
        for j, s in enumerate(self.subs):
            d = W_[j]
            n = s.n
            xi, af, alpha, afd = d["xi"], d["af"], d["alpha"], d["afd"]
            for i in range(n):
                ydot[s.i_af + i] = afd[i]
                if inertia and i == n - 1:
                    ydot[s.i_xi + i] = xin_dot[j]
                else:
                    ydot[s.i_xi + i] = -s.ec[i] * xi[0] + xi[i + 1] + af[i] - alpha[i]
            ydot[s.i_xi + n] = -s.ec[n] * xi[0]
            zn1 = d["z"][n]
            v, chi = d["v"], d["chi"]
            chh = y[s.i_chi]
            wbar = s.k[n] * zn1 - chi * s.h * v - afd[n - 1] + s.ec[n] * xi[0]
            if self.last_step == "bounding":
                a2 = chh * chh * wbar * wbar
                w = -a2 * zn1 / sqrt(a2 * zn1 * zn1 + s.vartheta * s.vartheta)
                chd = s.psi * wbar * zn1 - s.psi * s.Psi * chh
            else:
                w = chh * chh * cos(chh) * wbar
                chd = s.gamma_N * wbar * zn1
            ydot[s.i_chi] = chd
            ydot[s.i_v] = -s.h * v + w
            if want:
                p_ = s.name + "."
                vals[p_ + "yr"] = d["yr"]
                vals[p_ + "y"] = d["x"][0]
                vals[p_ + "e"] = d["x"][0] - d["yr"]
                vals[p_ + "v"] = v
                vals[p_ + "u"] = min(max(v, -s.uM), s.uM) if G is SCA_GLOBALS else np.clip(v, -s.uM, s.uM)
                vals[p_ + "w"] = w
                vals[p_ + ("nussbaum_X" if self.last_step == "nussbaum" else "chihat")] = chh
                for i, c in enumerate(s.ch):
                    for k in range(c.q):
                        vals[p_ + "est%d_%d" % (i + 1, k + 1)] = d["est"][i][k]
                di = 0
                for i, c in enumerate(s.ch):
                    if c.r:
                        vals[p_ + "dhat%d" % (i + 1)] = d["dhat"][di]
                        di += 1
                vals[p_ + "z%d" % (n + 1)] = zn1
                vals[p_ + "wbar"] = wbar
        if want:
            for name in self.state_names:
                vals[name] = ns["V_" + name]
            for e in self.exo:
                vals[e["name"]] = ns["V_" + e["name"]]
            for name in self.signal_names:
                vals[name] = ns["V_" + name]
            return np.asarray(ydot, dtype=float), vals
        return np.asarray(ydot, dtype=float) if G is SCA_GLOBALS else ydot

    # ---- initial state (section 5)
    def initial_state(self):
        y = np.zeros(self.N)
        y[:len(self.state_names)] = self.state_init
        for e in self.exo:
            y[e["offset"]:e["offset"] + e["r"]] = e["init"]
        for s in self.subs:
            y[s.i_chi] = s.chihat0
            for c in s.ch:
                for k in range(c.q):
                    y[c.i_th + k] = c.thhat0[k]
                for a in range(c.r):
                    y[c.i_eta + a] = c.etahf0[a]
        ns = self._namespace(self.t0, y, None)   # v = 0: u = 0
        for s in self.subs:
            yr = float(s.yr(ns))
            x = [float(c.state(ns)) for c in s.ch]
            y[s.i_zf] = x[0] - yr
            for i in range(1, s.n):
                y[s.i_zf + i] = x[i]
            y[s.i_zf + s.n] = 0.0
            for c in s.ch:
                for k, p in enumerate(c.phi):
                    y[c.i_phif + k] = float(p(ns))
        return y

    def output_times(self):
        t0, t1, h = self.t0, self.t_end, self.t_step
        n = int(math.floor((t1 - t0) / h + 1e-9))
        ts = [t0 + k * h for k in range(n + 1)]
        if ts[-1] > t1:
            ts[-1] = t1
        if t1 - ts[-1] > 1e-9 * max(1.0, abs(t1)):
            ts.append(t1)
        return ts

    def row(self, t, y, cols):
        _, vals = self.rhs(t, y, None, want=True)
        out = [t]
        for cname in cols[1:]:
            out.append(float(vals[cname]))
        return out


def n_plus(s):
    return s.n + 1


# ---------------------------------------------------------------- integration

class Integrator:
    """Radau between output times and saturation switchings."""

    def __init__(self, model, rtol=1e-10, atol=1e-12, max_step=np.inf, verbose=False):
        self.m = model
        self.rtol, self.atol, self.max_step = rtol, atol, max_step
        self.verbose = verbose
        self.nfev = 0
        self.nsteps = 0
        self.nevents = 0

    def _fun(self, mode):
        m = self.m

        def f(t, y):
            self.nfev += 1
            return m.rhs(t, y, mode)
        return f

    def _solver(self, t, y, t_bound, mode, first_step=None):
        if first_step is not None:
            first_step = min(first_step, abs(t_bound - t))
            if first_step <= 0:
                first_step = None
        return Radau(self._fun(mode), t, y, t_bound, rtol=self.rtol, atol=self.atol,
                     vectorized=True, first_step=first_step, max_step=self.max_step)

    def _to(self, t, y, te, mode, h):
        """Integrate exactly (no events) from t to te with a fixed mode."""
        if te <= t:
            return y.copy()
        sv = self._solver(t, y, te, mode, first_step=min(h, te - t) if h else None)
        while sv.status == "running":
            sv.step()
            self.nsteps += 1
            if sv.status == "failed":
                raise RuntimeError("Radau failed at t=%g" % sv.t)
        return sv.y.copy()

    def _boundary(self, j, active, new):
        uM = self.m.subs[j].uM
        if active == 1 or (active == 0 and new == 1):
            return uM, (0 if active == 1 else 1)
        return -uM, (0 if active == -1 else -1)

    def run(self, times, record):
        m = self.m
        t = times[0]
        y = m.initial_state()
        mode = m.mode_of(y)
        record(t, y)
        h = None
        k = 1
        sv = None
        while k < len(times):
            if sv is None:
                sv = self._solver(t, y, times[k], mode, first_step=h)
            t_old, y_old = sv.t, sv.y.copy()
            h_before = sv.h_abs
            sv.step()
            self.nsteps += 1
            if sv.status == "failed":
                raise RuntimeError("Radau failed at t=%g: %s" % (sv.t, sv.status))
            newmode = m.mode_of(sv.y)
            if newmode != mode:
                # earliest switching in (t_old, sv.t]
                dense = sv.dense_output()
                best = None
                for j, (a, b) in enumerate(zip(mode, newmode)):
                    if a == b:
                        continue
                    level, target = self._boundary(j, a, b)
                    iv = m.subs[j].i_v

                    def g(tt, iv=iv, level=level):
                        return dense(tt)[iv] - level
                    g0, g1 = y_old[iv] - level, sv.y[iv] - level
                    if g0 == 0.0 or np.sign(g0) == np.sign(g1):
                        te = t_old
                    else:
                        te = brentq(lambda tt: g(tt) if tt < sv.t else g1, t_old, sv.t,
                                    xtol=1e-15, rtol=4 * np.finfo(float).eps)
                    if best is None or te < best[0]:
                        best = (te, j, level, target)
                te, j, level, target = best
                hh = h_before
                ye = self._to(t_old, y_old, te, mode, hh)
                # refine the switching time with Newton steps on v_j(te) - level
                iv = m.subs[j].i_v
                for _ in range(3):
                    gval = ye[iv] - level
                    if abs(gval) <= 1e-13 * max(1.0, abs(level)):
                        break
                    gd = m.rhs(te, ye, mode)[iv]
                    if gd == 0.0:
                        break
                    te_new = te - gval / gd
                    te_new = min(max(te_new, t_old), max(sv.t, t_old))
                    if te_new == te:
                        break
                    te = te_new
                    ye = self._to(t_old, y_old, te, mode, hh)
                mode = tuple(target if i == j else mm for i, mm in enumerate(mode))
                self.nevents += 1
                if self.verbose:
                    print("  switching at t=%.12g: %s -> mode %s" % (te, m.subs[j].name, mode),
                          file=sys.stderr)
                t, y = te, ye
                h = hh
                # outputs exactly at te (te == times[k])
                if t >= times[k]:
                    record(times[k], y)
                    k += 1
                sv = None
                continue
            if sv.status == "finished":
                t, y = sv.t, sv.y.copy()
                record(times[k], y)
                if self.verbose and k % 10 == 0:
                    print("  t=%.4g steps=%d rhs=%d h=%.3g" % (t, self.nsteps, self.nfev, sv.h_abs),
                          file=sys.stderr)
                k += 1
                if k < len(times):
                    # keep the solver (history, Jacobian); a clipped last step
                    # must not shrink the step size
                    sv.t_bound = times[k]
                    sv.status = "running"
                    sv.direction = 1.0
                    if sv.h_abs < h_before:
                        sv.h_abs = h_before
                        sv.h_abs_old = None
                        sv.error_norm_old = None
                h = sv.h_abs
        return


def simulate(model, rtol, atol, every=1, verbose=False, max_step=np.inf):
    cols = model.columns()
    times = model.output_times()
    rows = []
    idx = [0]

    def record(t, y):
        if idx[0] % every == 0 or idx[0] == len(times) - 1:
            rows.append(model.row(t, y, cols))
        idx[0] += 1

    it = Integrator(model, rtol, atol, verbose=verbose, max_step=max_step)
    it.run(times, record)
    return cols, rows, it


def write_csv(path, cols, rows, digits=12):
    fmt = "%%.%dg" % digits
    lines = [",".join(cols)]
    for r in rows:
        lines.append(",".join(fmt % x for x in r))
    data = ("\n".join(lines) + "\n").encode()
    if path == "-":
        sys.stdout.write(data.decode())
    elif path.endswith(".gz"):
        # mtime=0: deterministic bytes
        with open(path, "wb") as fh:
            with gzip.GzipFile(filename="", mode="wb", fileobj=fh, mtime=0) as gz:
                gz.write(data)
    else:
        with open(path, "wb") as fh:
            fh.write(data)


def build(scenario, sets):
    tree = load_yaml(scenario)
    for s in sets or []:
        apply_set(tree, s)
    return Model(tree)


def rhs_block(model, t, y):
    """ydot and the values of the rhs.txt `value` lines at (t, y)."""
    y = np.asarray(y, dtype=float)
    ydot, vals = model.rhs(t, y, None, want=True)
    return ydot, [(c, float(vals[c])) for c in model.value_columns()]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenario")
    ap.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    ap.add_argument("-o", "--output")
    ap.add_argument("--every", type=int, default=1)
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--atol", type=float, default=1e-12)
    ap.add_argument("--digits", type=int, default=12)
    ap.add_argument("--rhs-t", type=float)
    ap.add_argument("--rhs-y")
    ap.add_argument("--layout", action="store_true")
    ap.add_argument("-v", "--verbose", action="store_true")
    a = ap.parse_args(argv)
    model = build(a.scenario, a.set)
    if a.layout:
        for i, n in enumerate(model.layout()):
            print(i, n)
        return 0
    if a.rhs_y is not None:
        y = [float(x) for x in a.rhs_y.replace(",", " ").split()]
        if len(y) != model.N:
            raise SystemExit("--rhs-y: %d values, the loop has %d states" % (len(y), model.N))
        t = a.rhs_t if a.rhs_t is not None else model.t0
        ydot, vals = rhs_block(model, t, y)
        print("t %.17g" % t)
        print("y " + " ".join("%.17g" % v for v in y))
        print("ydot " + " ".join("%.17g" % v for v in ydot))
        for c, v in vals:
            print("value %s %.17g" % (c, v))
        return 0
    if not a.output:
        raise SystemExit("-o OUT.csv[.gz] required")
    t0 = _time.time()
    cols, rows, it = simulate(model, a.rtol, a.atol, a.every, a.verbose)
    write_csv(a.output, cols, rows, a.digits)
    print("%s: %d rows, %d steps, %d rhs calls, %d switchings, %.1f s"
          % (a.output, len(rows), it.nsteps, it.nfev, it.nevents, _time.time() - t0), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
