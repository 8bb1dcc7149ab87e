#!/usr/bin/env python3
"""p*-q* (left) and porosity above the inlet against q* (right) for several `fluidize inject`
results folders, each with its own legend label (for sweeps over a parameter that summary.json
does not record, e.g. the contact friction angle).

    /usr/bin/python3 studies/inject/compare_labeled.py OUT.png "LABEL=DIR" ["LABEL=DIR" ...]

Increasing branch only (up to the top level); the paper's band 1.0-1.25 for the a* = 0.1 peak and
its value 1.10 are drawn as a shaded band and a dashed line.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(png, specs):
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.5))
    for spec in specs:
        label, d = spec.rsplit("=", 1)
        with open(os.path.join(d, "levels.csv"), newline="") as f:
            rows = [r for r in csv.DictReader(f) if int(r["direction"]) > 0]
        q = [float(r["q_star"]) for r in rows]
        axs[0].plot(q, [float(r["p_star"]) for r in rows], "o-", ms=3, label=label)
        axs[1].plot(q, [float(r["porosity"]) for r in rows], "o-", ms=3, label=label)
    axs[0].axhspan(1.0, 1.25, color="0.9", zorder=0, label="issue 5 band 1.0-1.25")
    axs[0].axhline(1.10, color="k", ls="--", lw=0.8, label="paper peak 1.10")
    axs[0].set_xlabel("q*")
    axs[0].set_ylabel("p* (inlet)")
    axs[1].set_xlabel("q*")
    axs[1].set_ylabel("porosity above the inlet")
    for a in axs:
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit('usage: compare_labeled.py OUT.png "LABEL=DIR" ["LABEL=DIR" ...]')
    main(sys.argv[1], sys.argv[2:])
