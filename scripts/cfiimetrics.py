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
