#!/usr/bin/env python3
"""Cavity height against flow rate in the experiment's walled box (the paper's figure
new_figures:experimental_DEM_curves, without the experiment's points, which the seed lacks).

    /usr/bin/python3 tools/plot/experimental_DEM_curves.py OUT.png RUNDIR [RUNDIR ...]

Each RUNDIR is one variant of studies/experiment/run (OUTDIR/upscaled, OUTDIR/real, ...) holding
summary.json, measure/measure.csv (the level-end measures of `fluidize inject`) and analytic.json
(`fluidize analytic cavity --geometry disc` of the same box with that run's measured K; its
cavity.csv beside it). Draws H_c/H0 against Q [m^3/s] (log axis: the real beads' flow rates are
several times smaller) for every run, increasing (filled, solid) and decreasing (open, dashed),
and the analytic model of each run (thin line, same colour). Left panel: the paper's criterion
sigma'_yy / sigma'_yy,0 < 0.1; right panel: the experiment's grain-motion criterion. H0 is the
run's initial bed height; a chimney is H_c = H.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = ["C0", "C3", "C2", "C1"]


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def branches(rows, key, h0):
    """(Q, H_c/H0) of the increasing and of the decreasing levels (direction +1 / -1); the top
    level closes the increasing branch and opens the decreasing one."""
    up, down = [], []
    for r in rows:
        q, d = float(r["q"]), int(float(r["direction"]))
        point = (q, float(r[key]) / h0)
        (up if d > 0 else down).append(point)
    if up and down:
        down.insert(0, up[-1])
    return up, down


def main(png, runs):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
    criteria = (("cavity_height_m", "sigma'_yy / sigma'_yy,0 < 0.1 (the paper's)"),
                ("cavity_height_motion_m", "grain motion (the experiment's)"))
    for k, run in enumerate(runs):
        colour = COLOURS[k % len(COLOURS)]
        with open(os.path.join(run, "summary.json")) as f:
            sm = json.load(f)
        with open(os.path.join(run, "analytic.json")) as f:
            an = json.load(f)
        rows = read_rows(os.path.join(run, "measure", "measure.csv"))
        # Q of every level from levels.csv (measure.csv holds q*)
        levels = {int(float(r["level"])): float(r["Q_m3_per_s"]) for r in read_rows(os.path.join(run, "levels.csv"))}
        for r in rows:
            r["q"] = levels[int(float(r["level"]))]
        rows = [r for r in rows if r["q"] > 0]
        h0 = sm["initial_height_m"]
        acsv = os.path.join(run, "analytic", "cavity.csv")
        aq, ah = [], []
        if os.path.exists(acsv):
            for r in read_rows(acsv):
                if float(r["Q_m3_per_s"]) > 0:
                    aq.append(float(r["Q_m3_per_s"]))
                    ah.append(float(r["cavity_ratio"]))
        name = "{} ({} beads, D = {:.0f} mm, H0 = {:.1f} D)".format(
            os.path.basename(os.path.normpath(run)), sm["particles"], 1e3 * sm["diameter_m"],
            h0 / sm["diameter_m"])
        for ax, (key, _) in zip(axes, criteria):
            up, down = branches(rows, key, h0)
            if up:
                ax.plot([p[0] for p in up], [p[1] for p in up], "o-", color=colour, ms=4, lw=1.2,
                        label=name + ", increasing")
            if down:
                ax.plot([p[0] for p in down], [p[1] for p in down], "o--", color=colour, ms=4, lw=1.0,
                        mfc="white", label=name + ", decreasing")
            if aq:
                ax.plot(aq, ah, "-", color=colour, lw=0.8, alpha=0.7,
                        label="analytic disc model, K of {} ({:.2g} m^2/(Pa s))".format(
                            os.path.basename(os.path.normpath(run)), an["K"]))
    for ax, (_, title) in zip(axes, criteria):
        ax.set_xscale("log")
        ax.set_xlabel("Q [m^3/s]")
        ax.set_title("cavity height: " + title, fontsize=9)
        ax.axhline(1.0, color="0.7", lw=0.6, ls=":")
        ax.axhline(0.5, color="0.85", lw=0.6, ls=":")
        ax.set_ylim(-0.02, 1.15)
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
    axes[0].set_ylabel("H_c / H0")
    axes[1].legend(fontsize=7, loc="upper left")
    fig.suptitle("Walled box 0.20 x 0.08 m, 14 mm disc orifice: DEM-PFV runs and the analytic model "
                 "(experiment's points not in the seed)", fontsize=9)
    fig.tight_layout()
    tmp = png + ".tmp.png"
    fig.savefig(tmp, dpi=130)
    os.replace(tmp, png)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0)
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
