#!/usr/bin/env python3
"""Inlet pressure against flow rate of an experiment-study run (studies/experiment/run).

    /usr/bin/python3 tools/plot/experiment_pressure.py RUNDIR ANALYTIC.json OUT.png

reads RUNDIR/levels.csv and RUNDIR/summary.json of a `fluidize inject` run with the disc orifice
and ANALYTIC.json of `fluidize analytic cavity --geometry disc` for the same box with the run's
PFV permeability, and draws p* = P_inlet / sigma'0 against Q [m^3/s] for the increasing and the
decreasing flow, with the analytic frozen-layer line p = (inlet pressure per unit Q) Q and the
analytic flow rates of cavity onset and chimney.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(run, analytic, png):
    with open(os.path.join(run, "levels.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(run, "summary.json")) as f:
        sm = json.load(f)
    with open(analytic) as f:
        an = json.load(f)
    q = [float(r["Q_m3_per_s"]) for r in rows]
    p = [float(r["p_star"]) for r in rows]
    top = max(range(len(q)), key=lambda i: q[i]) if q else 0
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(q[: top + 1], p[: top + 1], "o-", ms=3, label="DEM-PFV, increasing Q")
    if len(q) > top + 1:
        ax.plot(q[top:], p[top:], "s--", ms=3, label="DEM-PFV, decreasing Q")
    qmax = max(q) if q else 1.0
    slope = an["inlet_Pa_per_m3s"] / sm["sigma0_Pa"]
    ax.plot([0, qmax], [0, slope * qmax], "r-", lw=1, label="analytic disc model, frozen layer")
    for key, style in (("cavity_Q", ":"), ("chimney_Q", "-.")):
        if an.get(key, 0) and an[key] < 1.5 * qmax:
            ax.axvline(an[key], color="0.4", lw=0.8, ls=style, label="analytic " + key.replace("_Q", ""))
    ax.axhline(1.0, color="0.7", lw=0.6, ls=":")
    ax.set_ylim(0, max(1.5, 1.1 * max(p) if p else 1.5))
    ax.set_xlabel("Q [m^3/s]")
    ax.set_ylabel("p* = P_inlet / sigma'0")
    ax.set_title("walled box {:g} x {:g} m, orifice {:g} mm, {} beads, D = {:.1f} mm".format(
        an["L"], an["S"], 1e3 * an["d"], sm["particles"], 1e3 * sm["diameter_m"]), fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0)
    if len(sys.argv) != 4:
        sys.exit("usage: experiment_pressure.py RUNDIR ANALYTIC.json OUT.png")
    main(*sys.argv[1:])
