#!/usr/bin/env python3
"""Figures of one `fluidize inject` run (the paper's figures 16 and 17).

    /usr/bin/python3 tools/plot/inject_levels.py OUTDIR

reads OUTDIR/levels.csv, OUTDIR/summary.json (and OUTDIR/series.csv if present) and writes
  OUTDIR/inject_pq.png      p* against q*: increasing branch (up to the top level) and decreasing
                            branch, error bars = standard deviation over the level's last window;
  OUTDIR/inject_pqk.png     p* against q*_k (Kozeny-Carman K of the current porosity above the
                            inlet, and the same calibrated on the PFV permeability of the initial
                            layer), with the analytic line p* = f(a*, H/l) q*_k of the band model;
  OUTDIR/inject_series.png  inlet p*, q* and bed height against simulated time.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in (rows[0].keys() if rows else [])}


def branches(q):
    """Indices of the increasing branch (up to the first maximum) and of the decreasing one."""
    if not q:
        return [], []
    top = max(range(len(q)), key=lambda i: q[i])
    return list(range(0, top + 1)), list(range(top, len(q)))


def main(out):
    lv = read_csv(os.path.join(out, "levels.csv"))
    with open(os.path.join(out, "summary.json")) as f:
        sm = json.load(f)
    q, p, e = lv["q_star"], lv["p_star"], lv["p_star_std"]
    up, down = branches(q)
    title = "a* = {:.2f}, H/l = {:.2f}, mu = {:g} Pa s, {} spheres".format(
        sm["aperture_star"], sm["aspect"], sm["viscosity_Pa_s"], sm["particles"])

    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.errorbar([q[i] for i in up], [p[i] for i in up], yerr=[e[i] for i in up], fmt="o-", ms=3,
                capsize=2, label="increasing flux")
    if len(down) > 1:
        ax.errorbar([q[i] for i in down], [p[i] for i in down], yerr=[e[i] for i in down], fmt="s--",
                    ms=3, capsize=2, label="decreasing flux")
    ax.axhline(1.0, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("q* = q mu / (D^2 sigma'0)")
    ax.set_ylabel("p* = P_inlet / sigma'0")
    ax.set_title(title, fontsize=9)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "inject_pq.png"), dpi=130)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4.5))
    qk = lv["qk_star"]
    ax.plot([qk[i] for i in up], [p[i] for i in up], "s-", ms=3, label="DEM-PFV, K Kozeny-Carman (n above inlet)")
    if "qk_pfv_star" in lv:
        qp = lv["qk_pfv_star"]
        ax.plot([qp[i] for i in up], [p[i] for i in up], "^-", ms=3, label="DEM-PFV, K of the PFV (calibrated KC)")
    slope = sm.get("analytic_inlet_slope") or 0.0  # null for a disc run
    if slope > 0:
        xmax = max(max(qk), max(lv.get("qk_pfv_star", [0])))
        ax.plot([0, xmax], [0, slope * xmax], "r-", lw=1.2, label="analytic band model, slope {:.3f}".format(slope))
    ax.set_xlabel("q*_k = q / (K sigma'0)")
    ax.set_ylabel("p*")
    ax.set_title(title + " (increasing branch)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "inject_pqk.png"), dpi=130)
    plt.close(fig)

    sp = os.path.join(out, "series.csv")
    if os.path.exists(sp):
        se = read_csv(sp)
        if se:
            fig, axs = plt.subplots(3, 1, figsize=(7, 6), sharex=True)
            axs[0].plot(se["time_s"], se["p_star"], lw=0.6)
            axs[0].set_ylabel("p*")
            axs[1].plot(se["time_s"], se["q_star"], lw=0.8)
            axs[1].set_ylabel("q*")
            axs[2].plot(se["time_s"], se["height_m"], lw=0.8)
            axs[2].set_ylabel("height [m]")
            axs[2].set_xlabel("simulated time [s]")
            fig.tight_layout()
            fig.savefig(os.path.join(out, "inject_series.png"), dpi=110)
            plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) == 2 and sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        sys.exit(0)
    if len(sys.argv) != 2 or sys.argv[1].startswith("-"):
        sys.exit("usage: inject_levels.py OUTDIR  (--help: what it reads and writes)")
    if not os.path.isfile(os.path.join(sys.argv[1], "levels.csv")):
        sys.exit("inject_levels.py: %s has no levels.csv (give the --out folder of a fluidize inject run)" % sys.argv[1])
    main(sys.argv[1])
