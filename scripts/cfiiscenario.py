"""What the plot scripts need from a cfii scenario, without a YAML package:
the input limits of the subsystems (plant.inputs.<U>.limit through
controller.subsystems[].name/input) and the expect bounds.

The reader knows the part of YAML that scenario files are written in: block
mappings and sequences, flow collections ([...], {...}, over several lines
too), plain and quoted scalars, comments, block scalars (| and >), anchors
and aliases and << merges. Every scalar is kept as text; a number is read as
cfii reads it, or as an expression of the scenario's parameters (+ - * / ^,
parentheses, the usual functions, pi). Anything else is a ScenarioError
naming the file and line; --limit and --bound of the scripts then give the
values by hand.
"""
import ast
import math
import re


class ScenarioError(Exception):
    pass


# ---------------------------------------------------------------- the reader

def _strip_comment(s):
    """s without a trailing # comment (a # at the start or after white space,
    outside quotes)."""
    q = None
    for i, ch in enumerate(s):
        if q:
            if ch == q:
                q = None
        elif ch in "'\"" and (i == 0 or s[i - 1] in " \t[{,:-"):
            q = ch
        elif ch == "#" and (i == 0 or s[i - 1] in " \t"):
            return s[:i].rstrip()
    return s.rstrip()


def _split_key(s):
    """(key, rest) when s is 'key: rest' or 'key:' (outside quotes and
    brackets), else None."""
    q, depth = None, 0
    for i, ch in enumerate(s):
        if q:
            if ch == q:
                q = None
        elif ch in "'\"" and i == 0:
            q = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == ":" and depth == 0 and (i + 1 == len(s) or s[i + 1] in " \t"):
            return _scalar(s[:i].strip()), s[i + 1:].strip()
    return None


def _scalar(s):
    s = s.strip()
    if len(s) >= 2 and s[0] == s[-1] == "'":
        return s[1:-1].replace("''", "'")
    if len(s) >= 2 and s[0] == s[-1] == '"':
        return re.sub(r'\\(.)', lambda m: {"n": "\n", "t": "\t"}.get(m.group(1), m.group(1)),
                      s[1:-1])
    if s in ("~", "null", "Null", "NULL"):
        return None
    return s


class _Reader:
    def __init__(self, text, path):
        self.path = path
        self.anchors = {}
        self.lines = []  # (indent, text, line number), no blank or comment lines
        self.raw = text.split("\n")
        for n, line in enumerate(self.raw, 1):
            if "\t" in line[:len(line) - len(line.lstrip())]:
                self.fail(n, "a tab in the indentation")
            body = _strip_comment(line)
            if not body.strip() or body.startswith(("%", "---", "...")):
                continue
            self.lines.append((len(body) - len(body.lstrip()), body.strip(), n))
        self.i = 0

    def fail(self, n, msg):
        raise ScenarioError(f"{self.path}:{n}: {msg}")

    def parse(self):
        if not self.lines:
            return {}
        v = self.block(self.lines[0][0])
        if self.i < len(self.lines):
            self.fail(self.lines[self.i][2], "unexpected indentation")
        return v

    def block(self, ind):
        _, text, n = self.lines[self.i]
        if text == "-" or text.startswith("- "):
            return self.sequence(ind)
        if _split_key(text) is not None:
            return self.mapping(ind)
        self.i += 1
        return self.value(text, n, ind)

    def sequence(self, ind):
        out = []
        while self.i < len(self.lines):
            li, text, n = self.lines[self.i]
            if li != ind or not (text == "-" or text.startswith("- ")):
                break
            rest = text[1:].lstrip()
            if not rest:
                self.i += 1
                out.append(self.nested(ind, n))
            else:
                # "- key: v" opens a mapping at the column of its key.
                self.lines[self.i] = (ind + len(text) - len(rest), rest, n)
                out.append(self.block(ind + len(text) - len(rest)))
        return out

    def mapping(self, ind):
        out = {}
        while self.i < len(self.lines):
            li, text, n = self.lines[self.i]
            if li != ind:
                if li > ind:
                    self.fail(n, "unexpected indentation")
                break
            kv = _split_key(text)
            if kv is None:
                self.fail(n, f"expected 'key: value', found '{text}'")
            key, rest = kv
            self.i += 1
            if rest and rest[0] in "&":
                name, _, rest = rest.partition(" ")
                v = self.value(rest, n, ind) if rest.strip() else self.nested(ind, n, True)
                self.anchors[name[1:]] = v
            elif rest:
                v = self.value(rest, n, ind)
            else:
                v = self.nested(ind, n, True)
            if key == "<<" and isinstance(v, dict):
                for k, x in v.items():
                    out.setdefault(k, x)
            else:
                out[key] = v
        return out

    def nested(self, ind, n, seq_same_indent=False):
        """The block under a 'key:' or '-' line (None when there is none)."""
        if self.i < len(self.lines):
            li, text, _ = self.lines[self.i]
            if li > ind or (seq_same_indent and li == ind and (text == "-" or text.startswith("- "))):
                return self.block(li)
        return None

    def value(self, text, n, ind):
        text = re.sub(r"^!!?\w*\s+", "", text)
        if text.startswith("*"):
            if text[1:] not in self.anchors:
                self.fail(n, f"unknown alias {text}")
            return self.anchors[text[1:]]
        if text[0] in "|>":
            return self.block_scalar(n, ind, text[0] == ">")
        if text[0] in "[{":
            while _depth(text) > 0 and self.i < len(self.lines):
                text += " " + self.lines[self.i][1]
                self.i += 1
            v, pos = _flow(text, 0, lambda m: self.fail(n, m))
            if text[pos:].strip():
                self.fail(n, f"unexpected '{text[pos:].strip()}' after a flow collection")
            return v
        # a plain scalar continued on more indented lines
        while self.i < len(self.lines) and self.lines[self.i][0] > ind:
            text += " " + self.lines[self.i][1]
            self.i += 1
        return _scalar(text)

    def block_scalar(self, n, ind, folded):
        body = []
        k = n  # line numbers are 1-based: self.raw[k] is the next line
        while k < len(self.raw):
            line = self.raw[k]
            if line.strip() and len(line) - len(line.lstrip()) <= ind:
                break
            body.append(line.strip())
            k += 1
        while self.i < len(self.lines) and self.lines[self.i][2] <= k:
            self.i += 1
        return (" " if folded else "\n").join(body).strip()


def _depth(s):
    d, q = 0, None
    for ch in s:
        if q:
            q = None if ch == q else q
        elif ch in "'\"":
            q = ch
        elif ch in "[{":
            d += 1
        elif ch in "]}":
            d -= 1
    return d


def _flow(s, pos, fail):
    """(value, next position) of the flow node at s[pos:]."""
    while pos < len(s) and s[pos] == " ":
        pos += 1
    if pos >= len(s):
        fail("a flow collection is not closed")
    ch = s[pos]
    if ch in "[{":
        close = "]" if ch == "[" else "}"
        out = [] if ch == "[" else {}
        pos += 1
        while True:
            while pos < len(s) and s[pos] == " ":
                pos += 1
            if pos < len(s) and s[pos] == close:
                return out, pos + 1
            if ch == "[":
                v, pos = _flow(s, pos, fail)
                out.append(v)
            else:
                k, pos = _flow(s, pos, fail)
                while pos < len(s) and s[pos] == " ":
                    pos += 1
                if pos < len(s) and s[pos] == ":":
                    v, pos = _flow(s, pos + 1, fail)
                else:
                    v = None
                out[k] = v
            while pos < len(s) and s[pos] == " ":
                pos += 1
            if pos < len(s) and s[pos] == ",":
                pos += 1
            elif pos < len(s) and s[pos] == close:
                return out, pos + 1
            else:
                fail("a flow collection is not closed")
    if ch in "'\"":
        end = pos + 1
        while end < len(s):
            if s[end] == ch:
                if ch == "'" and s[end + 1:end + 2] == "'":
                    end += 2
                    continue
                break
            end += 2 if ch == '"' and s[end] == "\\" else 1
        return _scalar(s[pos:end + 1]), end + 1
    end = pos
    while end < len(s) and s[end] not in ",]}" and not (
            s[end] == ":" and (end + 1 == len(s) or s[end + 1] in " ,]}")):
        end += 1
    return _scalar(s[pos:end]), end


def load(path):
    """The scenario file as dicts, lists and text."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise ScenarioError(f"cannot read {path}: {e.strerror}")
    except UnicodeDecodeError:
        raise ScenarioError(f"{path}: not UTF-8 text")
    try:
        tree = _Reader(text, path).parse()
    except (RecursionError, TypeError, IndexError) as e:
        raise ScenarioError(f"{path}: beyond the YAML this reader knows ({type(e).__name__})")
    if not isinstance(tree, dict):
        raise ScenarioError(f"{path}: not a mapping at the top")
    return tree


def apply_set(tree, assignment):
    """--set PATH=VALUE as cfii applies it: list items by their 0-based index,
    a missing mapping key added; a value in brackets is a flow collection."""
    path, eq, value = assignment.partition("=")
    if not eq or not path:
        raise ScenarioError(f"--set {assignment}: not PATH=VALUE")
    keys = path.split(".")
    node = tree
    for j, k in enumerate(keys):
        last = j == len(keys) - 1
        if isinstance(node, list):
            if not k.isdigit() or int(k) >= len(node):
                raise ScenarioError(f"--set {assignment}: no item {k} in the list at "
                                    f"{'.'.join(keys[:j]) or 'the top'}")
            k = int(k)
        elif not isinstance(node, dict):
            raise ScenarioError(f"--set {assignment}: {'.'.join(keys[:j])} is not a mapping or a list")
        if last:
            v = value.strip()
            if v[:1] in ("[", "{"):
                def bad(m):
                    raise ScenarioError(f"--set {assignment}: {m}")
                v = _flow(v, 0, bad)[0]
            else:
                v = _scalar(v)
            node[k] = v
        else:
            if isinstance(node, dict) and k not in node:
                node[k] = {}
            node = node[k]


# ---------------------------------------------------------------- the values

_FUNCS = {f: getattr(math, f) for f in ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh",
                                         "tanh", "asinh", "acosh", "atanh", "exp", "sqrt", "log2",
                                         "log10")}
_FUNCS.update(ln=math.log, log=math.log10, abs=abs, sign=lambda x: (x > 0) - (x < 0),
              rint=round, min=min, max=max, sum=lambda *a: sum(a), avg=lambda *a: sum(a) / len(a))
_CONSTS = {"pi": math.pi, "_pi": math.pi, "_e": math.e}


def evaluate(text, params):
    """A number, or an expression of the parameters (muparser's syntax, the
    part a limit or a bound is written in); ScenarioError otherwise."""
    if isinstance(text, (int, float)):
        return float(text)
    if not isinstance(text, str) or not text.strip():
        raise ScenarioError(f"'{text}' is not a number")
    try:
        return float(text)
    except ValueError:
        pass
    try:
        tree = ast.parse(text.replace("^", "**"), mode="eval")
    except SyntaxError:
        raise ScenarioError(f"cannot read '{text}'")

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return float(node.value)
        if isinstance(node, ast.Name):
            if node.id in params:
                return params[node.id]
            if node.id in _CONSTS:
                return _CONSTS[node.id]
            raise ScenarioError(f"'{text}': unknown name {node.id}")
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub)):
            v = ev(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp):
            a, b = ev(node.left), ev(node.right)
            ops = {ast.Add: lambda: a + b, ast.Sub: lambda: a - b, ast.Mult: lambda: a * b,
                   ast.Div: lambda: a / b, ast.Pow: lambda: a ** b}
            if type(node.op) in ops:
                return float(ops[type(node.op)]())
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id in _FUNCS and not node.keywords):
            return float(_FUNCS[node.func.id](*[ev(x) for x in node.args]))
        raise ScenarioError(f"cannot evaluate '{text}'")

    try:
        return ev(tree)
    except (ArithmeticError, ValueError, TypeError):
        raise ScenarioError(f"cannot evaluate '{text}'")


def parameters(tree):
    """The parameters, each evaluated in order."""
    out = {}
    for name, v in (tree.get("parameters") or {}).items():
        out[name] = evaluate(v, out)
    return out


def limits(tree):
    """{column: uM} for S.u and S.v of every subsystem S whose input has a limit."""
    params = parameters(tree)
    inputs = ((tree.get("plant") or {}).get("inputs")) or {}
    out = {}
    for s in ((tree.get("controller") or {}).get("subsystems")) or []:
        if not isinstance(s, dict) or "name" not in s:
            continue
        spec = inputs.get(s.get("input"))
        if isinstance(spec, dict) and spec.get("limit") is not None:
            um = evaluate(spec["limit"], params)
            out[f"{s['name']}.u"] = out[f"{s['name']}.v"] = um
    return out


def bounds(tree):
    """The expect bounds: a list of (signal, after, before, max_abs), the
    window's open ends as -inf and inf."""
    params = parameters(tree)
    out = []
    for e in tree.get("expect") or []:
        if not isinstance(e, dict) or "signal" not in e or "max_abs" not in e:
            raise ScenarioError("an expect item without signal or max_abs")
        after = evaluate(e["after"], params) if e.get("after") is not None else -math.inf
        before = evaluate(e["before"], params) if e.get("before") is not None else math.inf
        out.append((e["signal"], after, before, evaluate(e["max_abs"], params)))
    return out


def depends(tree):
    """The dotted paths whose value the limits and bounds depend on:
    plant.inputs, expect and the parameters their expressions use (directly
    or through other parameters), as prefixes."""
    def names(v):
        return set(re.findall(r"[A-Za-z_]\w*", v)) if isinstance(v, str) else set()
    used = set()
    for spec in (((tree.get("plant") or {}).get("inputs")) or {}).values():
        if isinstance(spec, dict):
            used |= names(spec.get("limit"))
    for e in tree.get("expect") or []:
        if isinstance(e, dict):
            for k in ("after", "before", "max_abs"):
                used |= names(e.get(k))
    params = tree.get("parameters") or {}
    for name in reversed(list(params)):  # a parameter uses only those above it
        if name in used:
            used |= names(params[name])
    return ["plant.inputs", "expect"] + [f"parameters.{p}" for p in params if p in used]


def read(path, sets=()):
    """(limits, bounds, depends) of the scenario at path with the --set
    assignments."""
    tree = load(path)
    for s in sets:
        apply_set(tree, s)
    return limits(tree), bounds(tree), depends(tree)
