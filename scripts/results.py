#!/usr/bin/env python3
"""Regenerates docs/results.md: every claim of the paper's simulation section
tested against cfii's runs of the scenarios in scenarios/.

    scripts/results.py [OUT.md]

Needs build/cfii (scripts/build.sh). Only the Python standard library.
"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cfiimetrics import lowpass, run_cfii, write_doc  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CFII = os.path.join(ROOT, "build", "cfii")
TMP = tempfile.mkdtemp(prefix="cfii-results-")


def run(scenario, sets=(), name=None):
    """Runs a scenario; returns (summary dict, rows as dicts of floats)."""
    name = name or os.path.basename(scenario).replace(".yaml", "")
    name += "".join("_" + s.replace("=", "-").replace(".", "_") for s in sets)
    return run_cfii(CFII, os.path.join(ROOT, scenario), sets, TMP, name)


def window(rows, t0, t1):
    return [r for r in rows if t0 - 1e-9 <= r["t"] <= t1 + 1e-9]


def max_abs(rows, col, t0=-1e300, t1=1e300):
    return max(abs(r[col]) for r in window(rows, t0, t1))


def iae(rows, col, t0, t1):
    w = window(rows, t0, t1)
    return sum(0.5 * (b["t"] - a["t"]) * (abs(a[col]) + abs(b[col])) for a, b in zip(w, w[1:]))


def saturation(rows, vcol, limit, t0=-1e300, t1=1e300):
    """(time with |v| >= limit, number of episodes) on [t0, t1]."""
    w = window(rows, t0, t1)
    time = sum(b["t"] - a["t"] for a, b in zip(w, w[1:]) if abs(a[vcol]) >= limit)
    episodes, prev = 0, False
    for r in w:
        sat = abs(r[vcol]) >= limit
        episodes += sat and not prev
        prev = sat
    return time, episodes


def reverse_excursion(rows, col, t1=5.0):
    """Largest excursion of e to the side opposite its initial sign on [0, t1]."""
    s = 1.0 if rows[0][col] >= 0 else -1.0
    return max(0.0, max(-s * r[col] for r in window(rows, 0, t1)))


def f(x, d=4):
    return f"{x:.{d}g}"


def add_filtered(rows, col, tau=1.0):
    """Adds col + "_f", the column seen through the command filter (6)."""
    for r, v in zip(rows, lowpass([r["t"] for r in rows], [r[col] for r in rows], tau)):
        r[col + "_f"] = v


def example1_section(lines):
    base_s, base = run("scenarios/example1.yaml")
    add_filtered(base, "d1")
    add_filtered(base, "d2")
    ex_s, exact = run("scenarios/example1.yaml",
                      ["disturbances.d1.varpi.0=0", "disturbances.d2.varpi.1=0"], "example1_exact")
    nu_s, nu = run("scenarios/example1_nussbaum.yaml")
    lines += [
        "## Example 1 (Figs. 2 and 3)",
        "",
        "`cfii run scenarios/example1.yaml` (the paper's gains; y_r = sin t, which the "
        "paper does not print).",
        "",
        "| figure | s1 | s2 |",
        "|---|---|---|",
        f"| max abs e on [0, 20] | {f(max_abs(base, 's1.e'))} | {f(max_abs(base, 's2.e'))} |",
        f"| max abs e on [10, 20] | {f(max_abs(base, 's1.e', 10, 20))} | "
        f"{f(max_abs(base, 's2.e', 10, 20))} |",
        f"| max abs e on [15, 20] | {f(max_abs(base, 's1.e', 15, 20))} | "
        f"{f(max_abs(base, 's2.e', 15, 20))} |",
        f"| same, observer model exact (varpi = 0) | {f(max_abs(exact, 's1.e', 15, 20))} | "
        f"{f(max_abs(exact, 's2.e', 15, 20))} |",
        f"| time with abs v >= uM (s) | {f(saturation(base, 's1.v', 80)[0])} | "
        f"{f(saturation(base, 's2.v', 170)[0])} |",
        f"| last saturated sample (s) | "
        f"{f(max([r['t'] for r in base if abs(r['s1.v']) >= 80] or [0]))} | "
        f"{f(max([r['t'] for r in base if abs(r['s2.v']) >= 170] or [0]))} |",
        f"| final parameter estimate (theta = 1) | {f(base[-1]['s1.est1_1'])} | "
        f"{f(base[-1]['s2.est2_1'])} |",
        f"| max abs(estimate - 1) on [10, 20] | "
        f"{f(max(abs(r['s1.est1_1'] - 1) for r in window(base, 10, 20)))} | "
        f"{f(max(abs(r['s2.est2_1'] - 1) for r in window(base, 10, 20)))} |",
        f"| max abs(dhat - d) on [10, 20] (s1.dhat2 vs d1, s2.dhat1 vs d2) | "
        f"{f(max(abs(r['s1.dhat2'] - r['d1']) for r in window(base, 10, 20)))} | "
        f"{f(max(abs(r['s2.dhat1'] - r['d2']) for r in window(base, 10, 20)))} |",
        f"| max abs(dhat - d^f) on [10, 20], d^f = d through the filter (6), tau = 1 | "
        f"{f(max(abs(r['s1.dhat2'] - r['d1_f']) for r in window(base, 10, 20)))} | "
        f"{f(max(abs(r['s2.dhat1'] - r['d2_f']) for r in window(base, 10, 20)))} |",
        f"| max abs d and max abs d^f on [10, 20], for scale | {f(max_abs(base, 'd1', 10, 20))}, "
        f"{f(max_abs(base, 'd1_f', 10, 20))} | {f(max_abs(base, 'd2', 10, 20))}, "
        f"{f(max_abs(base, 'd2_f', 10, 20))} |",
        "",
        "The paper's claims: good tracking (the bound 0.02 after 10 s holds: "
        f"{f(max_abs(base, 's1.e', 10, 20))} and {f(max_abs(base, 's2.e', 10, 20))}); "
        "saturation only in the transient (both inputs saturate within the first "
        f"{f(max(r['t'] for r in base if abs(r['s1.v']) >= 80 or abs(r['s2.v']) >= 170), 3)} s "
        "and never after); estimates bounded and close to the truth: the parameter estimates "
        f"end at {f(base[-1]['s1.est1_1'], 3)} and {f(base[-1]['s2.est2_1'], 3)} (theta = 1). "
        "The disturbance estimates are close to the disturbance seen through the command "
        "filter (6), d^f, which is what the observers (15)/(31) are built to estimate "
        "(within 3 % of its amplitude after 10 s), not to d itself: with tau = 1 and the "
        "exosystems' frequency of 1 rad/s, d^f lags d by 45 degrees and has 0.71 of its "
        "amplitude, which is the gap between dhat and d in the table and in Fig. 3. With "
        "that reading, supported. The modelling error varpi sets part of the residual: "
        "removing it (the observer's model then exact) shrinks the residual on [15, 20] by "
        f"{f(100 * (1 - max_abs(exact, 's1.e', 15, 20) / max_abs(base, 's1.e', 15, 20)), 2)} % "
        f"and {f(100 * (1 - max_abs(exact, 's2.e', 15, 20) / max_abs(base, 's2.e', 15, 20)), 2)} %.",
        "",
    ]
    # Fig. 4
    rows = [("", "bounding (39)", "Nussbaum")]
    lines += [
        "## Fig. 4: Nussbaum last step against the bounding estimation",
        "",
        "`cfii run scenarios/example1_nussbaum.yaml` (gamma_N = psi, everything else as "
        "Example 1) against `scenarios/example1.yaml`.",
        "",
        "| figure | bounding s1 | Nussbaum s1 | bounding s2 | Nussbaum s2 |",
        "|---|---|---|---|---|",
    ]
    for label, fn in [
        ("max abs e on [0, 20]", lambda r, j: max_abs(r, f"s{j}.e")),
        ("max abs e on [10, 20]", lambda r, j: max_abs(r, f"s{j}.e", 10, 20)),
        ("IAE of e on [0, 5]", lambda r, j: iae(r, f"s{j}.e", 0, 5)),
        ("reverse excursion of e on [0, 5] (against the sign of e(0))",
         lambda r, j: reverse_excursion(r, f"s{j}.e")),
        ("time with abs v >= uM (s)",
         lambda r, j: saturation(r, f"s{j}.v", 80 if j == 1 else 170)[0]),
        ("saturation episodes", lambda r, j: saturation(r, f"s{j}.v", 80 if j == 1 else 170)[1]),
    ]:
        lines.append(f"| {label} | {f(fn(base, 1))} | {f(fn(nu, 1))} | {f(fn(base, 2))} | "
                     f"{f(fn(nu, 2))} |")
    sat_b = [saturation(base, "s1.v", 80)[0], saturation(base, "s2.v", 170)[0]]
    sat_n = [saturation(nu, "s1.v", 80)[0], saturation(nu, "s2.v", 170)[0]]
    lines += [
        f"| solver steps | {base_s['solver']['steps']} | {nu_s['solver']['steps']} | | |",
        "",
        "The paper: with the Nussbaum law \"the transient tracking performance is relatively "
        "poor\", \"the tracking errors increase reversely in the transient process and the "
        "control inputs have longer saturation time\". Our figures: the residual is much "
        f"worse with the Nussbaum law ({f(max_abs(nu, 's1.e', 10, 20), 3)} and "
        f"{f(max_abs(nu, 's2.e', 10, 20), 3)} after 10 s, against "
        f"{f(max_abs(base, 's1.e', 10, 20), 3)} and {f(max_abs(base, 's2.e', 10, 20), 3)}), "
        "so the bound 0.02 does not hold (the scenario's own expect section records the "
        "measured level). Longer saturation: "
        + ("yes for s1" if sat_n[0] > sat_b[0] else "no for s1")
        + f" ({f(sat_n[0], 3)} s against {f(sat_b[0], 3)} s), "
        + ("yes for s2" if sat_n[1] > sat_b[1] else "no for s2")
        + f" ({f(sat_n[1], 3)} s against {f(sat_b[1], 3)} s). "
        "Reversed transient: s1 swings to the side opposite its initial error with both laws "
        f"(by {f(reverse_excursion(base, 's1.e'), 3)} with bounding, "
        f"{f(reverse_excursion(nu, 's1.e'), 3)} with Nussbaum); s2 swings across with the "
        f"bounding law ({f(reverse_excursion(base, 's2.e'), 3)}) and hardly with the Nussbaum law "
        f"({f(reverse_excursion(nu, 's2.e'), 3)}). So the poorer performance is supported for "
        "the residual and the transient IAE of s1, the longer saturation only for s1, and the "
        "reversed transient is not specific to the Nussbaum law on this reference. The "
        "Nussbaum argument X freezes early "
        f"(X = {f(nu[-1]['s1.nussbaum_X'], 4)} and {f(nu[-1]['s2.nussbaum_X'], 4)} at 20 s, "
        "with gamma_N = psi = 1e-4), after which w = N(X) wbar is a fixed linear gain instead "
        "of the smoothed sign of (39): that is where the larger residual comes from.",
        "",
    ]


def usv_section(lines):
    runs = {}
    for label, adapt in [("Controller 1 (Lyapunov)", "lyapunov"), ("Controller 2 (I&I)", "ii")]:
        runs[label] = run("scenarios/example2_usv.yaml", [f"controller.adaptation={adapt}"])
    lines += [
        "## Figs. 5 and 6: Example 2, the CyberShip II",
        "",
        "`cfii run scenarios/example2_usv.yaml` (Controller 2) and the same with "
        "`--set controller.adaptation=lyapunov` (Controller 1); reference "
        "eta_r = [sin 0.5t, 1 - cos 0.5t, 0.3 sin 0.5t], which the paper does not print.",
        "",
        "| figure | " + " | ".join(runs) + " |",
        "|---|---|---|",
    ]
    for col, label in [("ex", "x error (m)"), ("ey", "y error (m)"), ("epsi", "yaw error (rad)")]:
        lines.append(f"| IAE of {label} on [0, 10] | "
                     + " | ".join(f(iae(r, col, 0, 10)) for _, r in runs.values()) + " |")
        lines.append(f"| IAE of {label} on [10, 30] | "
                     + " | ".join(f(iae(r, col, 10, 30)) for _, r in runs.values()) + " |")
        lines.append(f"| max abs {label} on [20, 30] | "
                     + " | ".join(f(max_abs(r, col, 20, 30)) for _, r in runs.values()) + " |")
    for sub, lim in [("surge", 60), ("sway", 60), ("yaw", 5)]:
        lines.append(f"| {sub}: saturation episodes / time saturated during 5-10 s | "
                     + " | ".join(f"{saturation(r, sub + '.v', lim, 5, 10)[1]} / "
                                  f"{f(saturation(r, sub + '.v', lim, 5, 10)[0])} s"
                                  for _, r in runs.values()) + " |")
        lines.append(f"| {sub}: time saturated over the run (s) | "
                     + " | ".join(f(saturation(r, sub + '.v', lim)[0]) for _, r in runs.values())
                     + " |")
    lines.append("| solver steps | "
                 + " | ".join(str(s["solver"]["steps"]) for s, _ in runs.values()) + " |")
    lines.append("| final chihat (surge, sway, yaw) | "
                 + " | ".join(", ".join(f(r[-1][s + '.chihat'], 3) for s in ('surge', 'sway', 'yaw'))
                              for _, r in runs.values()) + " |")
    c1, c2 = runs["Controller 1 (Lyapunov)"][1], runs["Controller 2 (I&I)"][1]
    better = [col for col in ("ex", "ey", "epsi") if iae(c2, col, 0, 10) < iae(c1, col, 0, 10)]
    gain = [100 * (1 - iae(c2, col, 0, 10) / iae(c1, col, 0, 10)) for col in ("ex", "ey", "epsi")]
    late = [col for col in ("ex", "ey", "epsi") if iae(c2, col, 10, 30) < iae(c1, col, 10, 30)]
    resid = [100 * (1 - max_abs(c2, col, 20, 30) / max_abs(c1, col, 20, 30))
             for col in ("ex", "ey", "epsi")]
    sat510 = sum(saturation(r, sub + ".v", lim, 5, 10)[1] for _, r in runs.values()
                 for sub, lim in (("surge", 60), ("sway", 60), ("yaw", 5)))
    lines += [
        "",
        "The paper: Controller 2 \"outperforms the Lyapunov-based adaptive controller during "
        "the transient stage and the control inputs saturate less times during 5-10 s\". Our "
        f"figures: Controller 2 has the smaller transient IAE (on [0, 10]) in {len(better)} of "
        f"3 earth-frame errors ({', '.join(better) or 'none'}), by "
        + ", ".join(f"{g:.1f} %" for g in gain) + " (x, y, yaw); on [10, 30] it is ahead in "
        f"{', '.join(late) or 'none'}; its residual on [20, 30] is smaller by "
        + ", ".join(f"{g:.0f} %" for g in resid) + " (x, y, yaw). "
        + (f"There are {sat510} saturation episodes during 5-10 s in all." if sat510 else
           "No input saturates during 5-10 s with either controller on this reference "
           "(saturation happens only in the first second), so the saturation claim cannot be "
           "tested on it.")
        + " The transient claim is supported, but the margins are small: a few percent in "
        "the transient, more in the residual of sway and yaw.",
        "",
    ]
    # The investigation.
    base = c2
    lines += [
        "### Why the x error stays near 0.2 m",
        "",
        f"With the paper's gains the x error is still {f(max_abs(base, 'ex', 20, 30), 3)} m after "
        "20 s (y: " + f(max_abs(base, 'ey', 20, 30), 3) + " m). The equations were checked: "
        "`tests/check_controller.c` works one evaluation of the controller's steps by hand, "
        "the Jacobian and the exact last-step derivatives are checked against "
        "differences, M = I reproduces the plain controller bit for bit "
        "(`tests/check_paper.c`), and an independent implementation written from the "
        "equations while cfii was designed gave the same (surge chihat freezing near 0.31, "
        f"sway chihat near 6600: here {f(base[-1]['surge.chihat'], 3)} and "
        f"{f(base[-1]['sway.chihat'], 4)}). "
        "The bounding argument of (39) needs chihat >= 1 / inf chi >= 1, but with "
        "psi_1 = 1e-7 and chihat_1(0) = 0 the surge estimate stops at 0.31 after the start-up "
        "transient, so the surge force misses its command and x lags. The sweep "
        "(Controller 2, one change at a time):",
        "",
        "| change | max abs x error on [20, 30] | max abs y error on [20, 30] | "
        "max abs yaw error on [20, 30] | surge chihat at 30 s | yaw input saturated (s) | status |",
        "|---|---|---|---|---|---|---|",
    ]
    cases = [
        ("none (the paper's gains)", []),
        ("psi_1 = 1e-5", ["controller.subsystems.0.psi=1e-5"]),
        ("psi_1 = 1e-3", ["controller.subsystems.0.psi=1e-3"]),
        ("chihat_1(0) = 1", ["controller.subsystems.0.chihat0=1"]),
        ("chihat(0) = 1 for all three", ["controller.subsystems.0.chihat0=1",
                                         "controller.subsystems.1.chihat0=1",
                                         "controller.subsystems.2.chihat0=1"]),
        ("reference at 0.25 rad/s", ["parameters.wr=0.25"]),
        ("reference at 1 rad/s", ["parameters.wr=1"]),
        ("psi_1 = 1e-5, Controller 1", ["controller.subsystems.0.psi=1e-5",
                                        "controller.adaptation=lyapunov"]),
        ("psi_1 = 1e-5, sway k = 8 (all three steps)", ["controller.subsystems.0.psi=1e-5",
                                                       "controller.subsystems.1.k=8"]),
        ("psi_1 = 1e-5, sway gamma = 30", ["controller.subsystems.0.psi=1e-5",
                                           "controller.subsystems.1.gamma=30"]),
    ]
    sweep = {}
    for k, (label, sets) in enumerate(cases):
        s, r = run("scenarios/example2_usv.yaml", sets, f"usv_case{k}")
        sweep[label] = r
        lines.append(f"| {label} | {f(max_abs(r, 'ex', 20, 30), 3)} | {f(max_abs(r, 'ey', 20, 30), 3)} | "
                     f"{f(max_abs(r, 'epsi', 20, 30), 3)} | {f(r[-1]['surge.chihat'], 3)} | "
                     f"{f(saturation(r, 'yaw.v', 5)[0], 3)} | {s['status']} |")
    slow, fast = sweep["reference at 0.25 rad/s"], sweep["reference at 1 rad/s"]
    lines += [
        "",
        "What the tracking depends on: the surge adaptation gain psi_1 and the initial surge "
        "bound chihat_1(0). Either change that lets chihat_1 reach about 1 brings the x error "
        f"from {f(max_abs(base, 'ex', 20, 30), 3)} to about "
        f"{f(max_abs(sweep['psi_1 = 1e-5'], 'ex', 20, 30), 2)} m; what remains is the y error "
        f"(about {f(max_abs(sweep['psi_1 = 1e-5'], 'ey', 20, 30), 2)} m), from the sway channel: "
        "larger sway gains k bring it to "
        f"{f(max_abs(sweep['psi_1 = 1e-5, sway k = 8 (all three steps)'], 'ey', 20, 30), 2)} m "
        "(and a larger sway gamma to "
        f"{f(max_abs(sweep['psi_1 = 1e-5, sway gamma = 30'], 'ey', 20, 30), 2)} m), as the "
        "estimate of the sway damping converges slowly. The reference speed matters too: at 0.25 rad/s "
        f"the x error is {f(max_abs(slow, 'ex', 20, 30), 2)} m (the same frozen surge bound, a "
        f"smaller lag) but the y error {f(max_abs(slow, 'ey', 20, 30), 2)} m; at 1 rad/s the "
        f"yaw input is saturated for {f(saturation(fast, 'yaw.v', 5)[0], 3)} s of the 30 and "
        f"yaw tracking is lost ({f(max_abs(fast, 'epsi', 20, 30), 2)} rad after 20 s).",
        "",
    ]


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs", "results.md")
    lines = [
        "# The paper's claims, measured",
        "",
        "Generated by `scripts/results.py` from cfii's runs of the scenarios in `scenarios/` "
        "(default solver settings); rerun it to regenerate this file. Errors are tracking "
        "errors e = y - y_r; saturation means abs v >= uM; IAE is the integral of abs e "
        "(trapezoidal rule over the 0.01 s output samples).",
        "",
    ]
    example1_section(lines)
    usv_section(lines)
    lines += [
        "## Figures",
        "",
        "Drawn by `scripts/reproduce-paper.sh` (which also regenerates this file) from the "
        "same runs, in `docs/figures/` as PNG and PDF.",
        "",
        "| | |",
        "|---|---|",
        "| ![Fig. 2](figures/fig2.png) Fig. 2: Example 1, errors and inputs | "
        "![Fig. 3](figures/fig3.png) Fig. 3: disturbance and parameter estimates |",
        "| ![Fig. 4](figures/fig4.png) Fig. 4: Nussbaum against bounding | "
        "![Fig. 5](figures/fig5.png) Fig. 5: USV tracking errors |",
        "| ![Fig. 6](figures/fig6.png) Fig. 6: USV control inputs | "
        "![USV path](figures/usv_path.png) USV path against the reference |",
        "",
    ]
    write_doc(out, lines)


if __name__ == "__main__":
    main()
