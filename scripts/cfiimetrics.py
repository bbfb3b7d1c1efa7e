"""Helpers shared by scripts/results.py, the studies and the plot scripts
(pure Python, no packages needed)."""


def lowpass(t, x, tau):
    """The command filter (6), tau y' + y = x with y(0) = x(0), on the samples
    (t, x) by the trapezoidal rule: what the filtered-disturbance observer
    (15)/(31) estimates is the disturbance seen through this filter."""
    y = [x[0]]
    for k in range(1, len(t)):
        a = (t[k] - t[k - 1]) / (2 * tau)
        y.append(((1 - a) * y[-1] + a * (x[k] + x[k - 1])) / (1 + a))
    return y


# The settings of the tight reference run the studies compare against.
TIGHT = ["solver.rtol=1e-11", "solver.atol=1e-13", "solver.max_steps=10000000"]


def e_deviation(rows, tight, cols=None):
    """The largest abs(e - e_tight) over the output samples both runs have and
    the columns cols (default: every tracking error, *.e), with where it is:
    (deviation, t, column); (nan, nan, None) without a sample."""
    if cols is None:
        cols = [c for c in tight[0] if c.endswith(".e")] if tight else []
    return max(((abs(a[c] - b[c]), a["t"], c) for a, b in zip(rows, tight) for c in cols),
               default=(float("nan"), float("nan"), None))


def run_cfii(cfii, scenario, sets, workdir, name):
    """Runs `cfii run SCENARIO --set ...` into WORKDIR/NAME.csv and .json.
    Returns (summary dict or None, rows as dicts of floats); the rows are those
    of the partial CSV when the run failed."""
    import csv
    import json
    import os
    import subprocess

    out = os.path.join(workdir, name + ".csv")
    summ = os.path.join(workdir, name + ".json")
    cmd = [cfii, "run", scenario, "-q", "-o", out, "--summary", summ]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, capture_output=True, text=True)
    try:
        with open(summ) as f:
            data = json.load(f)
    except FileNotFoundError:
        return None, []
    path = out if os.path.exists(out) else out + ".partial"
    with open(path) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    return data, rows


def write_doc(path, text, echo=True):
    """Writes a generated page (text, or a list of lines) to path, and
    prints it unless echo is false."""
    if not isinstance(text, str):
        text = "\n".join(text)
    with open(path, "w") as f:
        f.write(text)
    if echo:
        print(text)


def script_fail(script, msg, code=2):
    """Prints 'cfii: SCRIPT: MSG' to stderr and exits with code (2: usage)."""
    import sys

    print(f"cfii: {script}: {msg}", file=sys.stderr)
    sys.exit(code)


def check_settings(script, usage, cfii, scenario, sets):
    """The checks a study script makes before it runs: every setting is
    PATH=VALUE, cfii is an executable file, and `cfii check` takes the
    scenario with the settings (else cfii's own message, exit 2)."""
    import os
    import subprocess
    import sys

    bad = [a for a in sets if "=" not in a or a.startswith("-")]
    if bad:
        script_fail(script, f"not a PATH=VALUE setting: {bad[0]} ({usage})")
    if not (os.path.isfile(cfii) and os.access(cfii, os.X_OK)):
        script_fail(script, f"{cfii} is not an executable file (scripts/build.sh builds it)")
    flags = [a for kv in sets for a in ("--set", kv)]
    chk = subprocess.run([cfii, "check", scenario, *flags], capture_output=True, text=True)
    if chk.returncode != 0:
        sys.stderr.write(chk.stderr)
        sys.exit(2)


def run_ok(data, rows):
    """A run that finished (its bounds may have failed) and wrote rows."""
    return data is not None and data["status"] in ("ok", "bound failed") and bool(rows)


def plant_states(cfii, scenario, sets, row):
    """The plant's states, from a run's first CSV row: the columns after t
    that cfii takes as plant.states.NAME (the disturbances' outputs come
    next, then the subsystems' S.* columns)."""
    import subprocess

    flags = [a for kv in sets for a in ("--set", kv)]
    names = []
    for c in list(row)[1:]:
        if "." in c:
            break
        probe = subprocess.run(
            [cfii, "check", scenario, *flags, "--set", f"plant.states.{c}.init={row[c]!r}"],
            capture_output=True, text=True)
        if probe.returncode == 0:
            names.append(c)
    return names
