#!/usr/bin/env python3
"""Draws the paper's figures from cfii's CSV of the paper scenarios.

    scripts/paper_figures.py CSVDIR OUTDIR

CSVDIR holds example1.csv, example1_nussbaum.csv, usv_c1.csv (Controller 1,
Lyapunov adaptation) and usv_c2.csv (Controller 2, I&I), as
scripts/reproduce-paper.sh writes them. OUTDIR receives, as PNG and PDF:
fig2 (Example 1: tracking errors and control inputs with the saturation
limits), fig3 (disturbance estimates against the true and the filtered
disturbance, parameter estimates against the truth), fig4
(Nussbaum against bounding), fig5 and fig6 (USV tracking errors and control
inputs, Controller 1 against Controller 2) and usv_path (the USV's path in
the plane against the reference). Columns are read by name.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import cfiiplot  # noqa: E402
from cfiimetrics import lowpass  # noqa: E402

LIMITS = {"s1": 80, "s2": 170, "surge": 60, "sway": 60, "yaw": 5}


def fig2(e1, out):
    t = e1["t"]
    fig, ax = cfiiplot.figure(2, 2, "Fig. 2: Example 1, tracking errors and control inputs")
    for j, s in enumerate(("s1", "s2")):
        a = ax[0][j]
        a.plot(t, e1[f"{s}.e"], lw=1, color="C0")
        a.set_title(f"tracking error e{j + 1} = x{j + 1}1 - y{j + 1}r", fontsize=9)
        a.set_xlabel("t (s)", fontsize=8)
        ins = a.inset_axes([0.45, 0.45, 0.5, 0.45])
        late = t >= 10
        ins.plot(t[late], e1[f"{s}.e"][late], lw=0.8, color="C0")
        ins.axhline(0.02, color="r", ls=":", lw=0.8)
        ins.axhline(-0.02, color="r", ls=":", lw=0.8)
        ins.set_title("t >= 10 s, bound 0.02", fontsize=7)
        ins.tick_params(labelsize=6)
        b = ax[1][j]
        b.plot(t, e1[f"{s}.u"], lw=1, color="C1", label=f"u{j + 1} = sat(v{j + 1})")
        cfiiplot.limits(b, t, LIMITS[s])
        b.set_xlim(0, 3)
        b.set_title(f"control input u{j + 1} (first 3 s)", fontsize=9)
        b.set_xlabel("t (s)", fontsize=8)
        b.legend(fontsize=7, loc="lower right")
    return cfiiplot.save(fig, out, "fig2")


def fig3(e1, out):
    t = e1["t"]
    fig, ax = cfiiplot.figure(2, 2, "Fig. 3: Example 1, disturbance and parameter estimates")
    for j, (s, ch, d) in enumerate((("s1", 2, "d1"), ("s2", 1, "d2"))):
        a = ax[0][j]
        a.plot(t, e1[d], lw=1.2, color="k", label=f"true {d}")
        a.plot(t, lowpass(t, e1[d], 1.0), lw=1, color="0.5", label=f"{d} through the filter (6)")
        a.plot(t, e1[f"{s}.dhat{ch}"], lw=1, color="C2", ls="--", label=f"estimate {s}.dhat{ch}")
        a.set_title(f"disturbance {d}", fontsize=9)
        a.legend(fontsize=7)
        a.set_xlabel("t (s)", fontsize=8)
    for j, (s, col) in enumerate((("s1", "s1.est1_1"), ("s2", "s2.est2_1"))):
        a = ax[1][j]
        a.plot(t, e1[col], lw=1, color="C3", label=f"estimate {col}")
        a.axhline(1.0, color="k", lw=1.2, label=f"true theta{j + 1} = 1")
        a.set_title(f"parameter theta{j + 1}", fontsize=9)
        a.legend(fontsize=7)
        a.set_xlabel("t (s)", fontsize=8)
    return cfiiplot.save(fig, out, "fig3")


def fig4(e1, nu, out):
    t = e1["t"]
    fig, ax = cfiiplot.figure(2, 2, "Fig. 4: Nussbaum last step against the bounding estimation")
    for j, s in enumerate(("s1", "s2")):
        a = ax[0][j]
        a.plot(t, e1[f"{s}.e"], lw=1, label="bounding (39)")
        a.plot(nu["t"], nu[f"{s}.e"], lw=1, ls="--", label="Nussbaum")
        a.set_title(f"tracking error e{j + 1}", fontsize=9)
        a.set_xlim(0, 10)
        a.legend(fontsize=7)
        a.set_xlabel("t (s)", fontsize=8)
        b = ax[1][j]
        b.plot(t, e1[f"{s}.u"], lw=1, label="bounding (39)")
        b.plot(nu["t"], nu[f"{s}.u"], lw=1, ls="--", label="Nussbaum")
        cfiiplot.limits(b, t, LIMITS[s])
        b.set_xlim(0, 3)
        b.set_title(f"control input u{j + 1} (first 3 s)", fontsize=9)
        b.legend(fontsize=7, loc="lower right")
        b.set_xlabel("t (s)", fontsize=8)
    return cfiiplot.save(fig, out, "fig4")


def fig5(c1, c2, out):
    fig, ax = cfiiplot.figure(3, 1, "Fig. 5: USV tracking errors eta - eta_r")
    for i, (col, label) in enumerate((("ex", "x error (m)"), ("ey", "y error (m)"),
                                      ("epsi", "yaw error (rad)"))):
        a = ax[i][0]
        a.plot(c1["t"], c1[col], lw=1, label="Controller 1 (Lyapunov)")
        a.plot(c2["t"], c2[col], lw=1, ls="--", label="Controller 2 (I&I)")
        a.set_ylabel(label, fontsize=8)
        a.legend(fontsize=7)
    ax[2][0].set_xlabel("t (s)", fontsize=8)
    return cfiiplot.save(fig, out, "fig5")


def fig6(c1, c2, out):
    fig, ax = cfiiplot.figure(3, 1, "Fig. 6: USV control inputs")
    for i, (s, label) in enumerate((("surge", "tau1 (N)"), ("sway", "tau2 (N)"),
                                    ("yaw", "tau3 (N m)"))):
        a = ax[i][0]
        a.plot(c1["t"], c1[f"{s}.u"], lw=1, label="Controller 1 (Lyapunov)")
        a.plot(c2["t"], c2[f"{s}.u"], lw=1, ls="--", label="Controller 2 (I&I)")
        cfiiplot.limits(a, c1["t"], LIMITS[s])
        a.set_ylabel(label, fontsize=8)
        a.set_ylim(-1.3 * LIMITS[s], 1.8 * LIMITS[s])
    ax[0][0].legend(fontsize=7, loc="upper center", ncol=3, framealpha=1)
    ax[2][0].set_xlabel("t (s)", fontsize=8)
    return cfiiplot.save(fig, out, "fig6")


def usv_path(c1, c2, out):
    fig, ax = cfiiplot.figure(1, 1, "USV path in the plane")
    a = ax[0][0]
    a.plot(c2["yr"], c2["xr"], "k", lw=1.5, label="reference")
    a.plot(c1["y"], c1["x"], lw=1, label="Controller 1 (Lyapunov)")
    a.plot(c2["y"], c2["x"], lw=1, ls="--", label="Controller 2 (I&I)")
    a.plot(c2["y"][0], c2["x"][0], "o", color="C2", label="start")
    a.set_xlabel("y (m, east)", fontsize=8)
    a.set_ylabel("x (m, north)", fontsize=8)
    a.set_aspect("equal", adjustable="datalim")
    a.legend(fontsize=7)
    return cfiiplot.save(fig, out, "usv_path")


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: scripts/paper_figures.py CSVDIR OUTDIR")
    src, out = sys.argv[1:]
    e1 = cfiiplot.Run(os.path.join(src, "example1.csv"))
    nu = cfiiplot.Run(os.path.join(src, "example1_nussbaum.csv"))
    c1 = cfiiplot.Run(os.path.join(src, "usv_c1.csv"))
    c2 = cfiiplot.Run(os.path.join(src, "usv_c2.csv"))
    for png in (fig2(e1, out), fig3(e1, out), fig4(e1, nu, out), fig5(c1, c2, out),
                fig6(c1, c2, out), usv_path(c1, c2, out)):
        print(f"cfii figures: wrote {png}")


if __name__ == "__main__":
    main()
