#!/usr/bin/python3
"""Time series of a `fluidize deposit` run as a PNG: kinetic energy, unbalanced force ratio and
layer height versus simulated time (phase 2 = contact friction restored, shaded).

usage: deposit_series.py SERIES.csv OUT.png [--summary summary.json] [--title TEXT]
"""
import argparse, csv, json, sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("series")
    ap.add_argument("out")
    ap.add_argument("--summary", default=None)
    ap.add_argument("--title", default="fluidize deposit")
    a = ap.parse_args()
    try:
        rows = list(csv.DictReader(open(a.series)))
    except OSError as e:
        print("deposit_series.py: SERIES = %s: %s" % (a.series, e.strerror), file=sys.stderr)
        sys.exit(2)
    if not rows or "kinetic_energy_J" not in rows[0]:
        print("deposit_series.py: SERIES = %s: not a fluidize deposit series.csv" % a.series, file=sys.stderr)
        sys.exit(2)
    t = [float(r["time_s"]) for r in rows]
    ke = [max(float(r["kinetic_energy_J"]), 1e-30) for r in rows]
    ket = [max(float(r["kinetic_energy_translation_J"]), 1e-30) for r in rows]
    unb = [(float(r["unbalanced"]) if float(r["unbalanced"]) > 0 else float("nan")) for r in rows]
    h = [float(r["height_m"]) for r in rows]
    top = [float(r["top_m"]) for r in rows]
    phase = [int(float(r["phase"])) for r in rows]
    t2 = next((ti for ti, p in zip(t, phase) if p == 2), None)

    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    ax[0].semilogy(t, ke, label="total")
    ax[0].semilogy(t, ket, "--", label="translational")
    ax[0].set_ylabel("kinetic energy [J]")
    ax[0].legend()
    ax[1].semilogy(t, unb)
    ax[1].set_ylabel("unbalanced force ratio [-]")
    ax[2].plot(t, h, label="surface height H")
    ax[2].plot(t, top, ":", label="highest sphere top")
    ax[2].set_ylabel("height [m]")
    ax[2].set_xlabel("simulated time [s]")
    ax[2].legend()
    for x in ax:
        x.grid(True, alpha=0.3)
        if t2 is not None:
            x.axvspan(t2, t[-1], color="0.9", zorder=0)
    title = a.title
    if a.summary:
        s = json.load(open(a.summary))
        title += "\nN = %d, porosity = %.4f, H/D = %.2f, coordination = %.2f" % (
            s["N"], s["porosity_volume"], s["H_over_D"], s["coordination"])
    ax[0].set_title(title)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(a.out)


if __name__ == "__main__":
    main()
