#!/usr/bin/env python3
"""Error map of the PFV pressure against the analytic band solution (paper figs. 13-14).

usage: pfv_error_map.py band_error.csv permeability.json out.png

band_error.csv is written by `fluidize permeability PACKING --band-check FILE`: one row per
(x*, y*) bin with the pore-volume-weighted PFV and analytic pressures and their relative error.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    d = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
    info = json.load(open(sys.argv[2]))
    xs = np.unique(d["x_star"])
    ys = np.unique(d["y_star"])
    err = np.full((len(ys), len(xs)), np.nan)
    pn = np.full_like(err, np.nan)
    pa = np.full_like(err, np.nan)
    for row in d:
        i = np.searchsorted(ys, row["y_star"])
        j = np.searchsorted(xs, row["x_star"])
        err[i, j] = 100.0 * row["rel_error"]
        pn[i, j] = row["p_pfv_Pa"]
        pa[i, j] = row["p_analytic_Pa"]
    dx = xs[1] - xs[0] if len(xs) > 1 else 1.0
    dy = ys[1] - ys[0] if len(ys) > 1 else 1.0
    extent = [xs[0] - dx / 2, xs[-1] + dx / 2, ys[0] - dy / 2, ys[-1] + dy / 2]
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2), constrained_layout=True)
    vmax = np.nanmax(pa)
    im0 = ax[0].imshow(pn, origin="lower", extent=extent, aspect="auto", vmin=0, vmax=vmax,
                       cmap="viridis")
    ax[0].contour(xs, ys, pa, levels=8, colors="w", linewidths=0.8)
    ax[0].set_title("PFV pressure [Pa] (white: analytic contours)")
    fig.colorbar(im0, ax=ax[0])
    im1 = ax[1].imshow(err, origin="lower", extent=extent, aspect="auto", vmin=-20, vmax=20,
                       cmap="RdBu_r")
    ax[1].set_title(f"(PFV - analytic) / analytic [%], a* = {info.get('band_a_star', 0.1):g}")
    fig.colorbar(im1, ax=ax[1])
    for a in ax:
        a.set_xlabel("x* = (x - x0) / l")
        a.set_ylabel("y* = y / H_eq")
    fig.suptitle(f"{info['spheres']} spheres, K = {info['K_bulk']:.3g} m$^2$/(Pa s) (bulk), "
                 f"max |error| away from the inlet {100 * info['band_max_rel_error_away']:.1f} %")
    fig.savefig(sys.argv[3], dpi=120)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0)
    main()
