#!/usr/bin/env python3
"""p*-q* curves of several `fluidize inject` runs on one figure (the paper's figure 18 collapse
test for viscosity or diameter, figure 19 for the aperture, and sweeps over other parameters).

    /usr/bin/python3 tools/plot/inject_compare.py OUT.png [--right pq|porosity] [--peak-band]
                                                  DIR1|LABEL=DIR1 [DIR2|LABEL=DIR2 ...]

Each DIR holds levels.csv and summary.json. The legend shows the run's mu, D and a* from
summary.json, or LABEL when given as LABEL=DIR (for a parameter summary.json does not record,
e.g. the contact friction). Left: p* against q*. Right: the inlet pressure against Q (`pq`,
default) or the porosity above the inlet against q* (`porosity`). `--peak-band` shades issue 5's
band 1.0-1.25 for the a* = 0.1 peak and draws the paper's 1.10. Only the increasing branch is
drawn (up to the top level).
"""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def increasing_branch(d):
    with open(os.path.join(d, "levels.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    q = [float(r["q_star"]) for r in rows]
    top = max(range(len(q)), key=lambda i: q[i]) if q else -1
    return rows[: top + 1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("png")
    ap.add_argument("runs", nargs="+", metavar="DIR|LABEL=DIR")
    ap.add_argument("--right", choices=("pq", "porosity"), default="pq")
    ap.add_argument("--peak-band", action="store_true")
    a = ap.parse_args()
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.5))
    for spec in a.runs:
        label, d = spec.rsplit("=", 1) if "=" in spec else (None, spec)
        rows = increasing_branch(d)
        if label is None:
            with open(os.path.join(d, "summary.json")) as f:
                sm = json.load(f)
            label = "mu={:g}, D={:.4f} m, a*={:.2f}".format(sm["viscosity_Pa_s"], sm["diameter_m"], sm["aperture_star"])
        q = [float(r["q_star"]) for r in rows]
        axs[0].plot(q, [float(r["p_star"]) for r in rows], "o-", ms=3, label=label)
        if a.right == "pq":
            axs[1].plot([float(r["Q_m3_per_s"]) for r in rows], [float(r["p_inlet_Pa"]) for r in rows], "o-", ms=3, label=label)
        else:
            axs[1].plot(q, [float(r["porosity_volume"]) for r in rows], "o-", ms=3, label=label)
    if a.peak_band:
        axs[0].axhspan(1.0, 1.25, color="0.9", zorder=0, label="issue 5 band 1.0-1.25")
        axs[0].axhline(1.10, color="k", ls="--", lw=0.8, label="paper peak 1.10")
    axs[0].set_xlabel("q*")
    axs[0].set_ylabel("p*")
    if a.right == "pq":
        axs[1].set_xlabel("Q [m^3/s]")
        axs[1].set_ylabel("P inlet [Pa]")
    else:
        axs[1].set_xlabel("q*")
        axs[1].set_ylabel("porosity above the inlet")
    for ax in axs:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.png, dpi=130)


if __name__ == "__main__":
    main()
