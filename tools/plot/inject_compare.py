#!/usr/bin/env python3
"""p*-q* curves of several `fluidize inject` runs on one figure (the paper's figure 18 collapse
test for viscosity or diameter, and figure 19 for the aperture).

    /usr/bin/python3 tools/plot/inject_compare.py OUT.png DIR1 [DIR2 ...]

Each DIR holds levels.csv and summary.json; the legend shows its mu, D and a*. Only the
increasing branch is drawn (up to the top level).
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(png, dirs):
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.5))
    for d in dirs:
        with open(os.path.join(d, "levels.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        with open(os.path.join(d, "summary.json")) as f:
            sm = json.load(f)
        q = [float(r["q_star"]) for r in rows]
        top = max(range(len(q)), key=lambda i: q[i]) if q else -1
        rows = rows[: top + 1]
        lab = "mu={:g}, D={:.4f} m, a*={:.2f}".format(sm["viscosity_pa_s"], sm["diameter_m"], sm["aperture_star"])
        axs[0].plot([float(r["q_star"]) for r in rows], [float(r["p_star"]) for r in rows], "o-", ms=3, label=lab)
        axs[1].plot([float(r["Q"]) for r in rows], [float(r["p_inlet_pa"]) for r in rows], "o-", ms=3, label=lab)
    axs[0].set_xlabel("q*")
    axs[0].set_ylabel("p*")
    axs[1].set_xlabel("Q [m^3/s]")
    axs[1].set_ylabel("P inlet [Pa]")
    for a in axs:
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit("usage: inject_compare.py OUT.png DIR1 [DIR2 ...]")
    main(sys.argv[1], sys.argv[2:])
