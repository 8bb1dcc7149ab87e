#!/usr/bin/python3
"""Figures of the analytic model from the CSV/JSON written by `fluidize analytic ...`.

  analytic_plot.py fields  --quantity p|sigma --dir D1 [--dir D2 ...] [--cols N] --out fig.png
  analytic_plot.py diagram --dir D --out diagram.png      (D holds diagram.csv, diagram.json)
  analytic_plot.py cavity  --dir D [--dir D2 ...] --out cavity.png   (cavity.csv, cavity.json)

Each field folder holds field.csv (x_star,y_star,p_star,sigma_star) and field.json. Every figure
states the kappa0 and H/l it was computed with. Run with Debian's /usr/bin/python3 (matplotlib).
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import TwoSlopeNorm  # noqa: E402

plt.rcParams.update({"font.size": 10, "axes.titlesize": 10, "figure.dpi": 110})


def save(fig, out):
    """Writes the PNG under a temporary name and renames it (never a half-written figure)."""
    tmp = out + ".tmp.png"
    fig.savefig(tmp)
    os.replace(tmp, out)
    print(f"wrote {out}")


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return {h: data[:, i] for i, h in enumerate(head)}


def read_json(path):
    with open(path) as f:
        return json.load(f)


def kappa_note(meta):
    k0 = meta.get("kappa0")
    n = meta.get("porosity")
    src = f"Kozeny-Carman, n = {n:g}" if n is not None else "given"
    return f"$\\kappa_0$ = {k0:.3g} ({src})"


def plot_fields(args):
    quantity = args.quantity
    n = len(args.dir)
    cols = args.cols or n
    rows = (n + cols - 1) // cols
    metas = [read_json(os.path.join(d, "field.json")) for d in args.dir]
    aspect = metas[0]["aspect"]
    fig_w = 5.2 * cols
    fig_h = (3.2 * aspect + 1.6) * rows + 1.0
    fig, axes = plt.subplots(rows, cols, figsize=(fig_w, max(fig_h, 3.2)), squeeze=False,
                             constrained_layout=True)
    col = "p_star" if quantity == "p" else "sigma_star"
    label = "$p^*$ = excess pressure / $\\sigma'_0$ [-]" if quantity == "p" else \
        "$\\sigma'^*$ = $(y-H)/H + p^*$ [-]"
    fields = []
    for d in args.dir:
        f = read_csv(os.path.join(d, "field.csv"))
        xs = np.unique(f["x_star"])
        ys = np.unique(f["y_star"])
        fields.append((xs, ys, f[col].reshape(len(ys), len(xs))))
    # One colour scale for all panels so they compare directly.
    top = max(np.percentile(z, 99.5) for _, _, z in fields)
    if quantity == "p":
        levels = np.linspace(0.0, top, 21)
        norm, cmap = None, "viridis"
    else:
        top = max(top, 0.05)
        levels = np.concatenate([np.linspace(-1.0, 0.0, 11), np.linspace(0.0, top, 11)[1:]])
        norm, cmap = TwoSlopeNorm(0.0, -1.0, top), "RdBu_r"
    for k, ((xs, ys, z), meta) in enumerate(zip(fields, metas)):
        ax = axes[k // cols][k % cols]
        if quantity == "p":  # own scale per panel: the isobars' shape is the point of figure 4
            levels = np.linspace(0.0, np.percentile(z, 99.5), 21)
        zc = np.clip(z, levels[0], levels[-1])
        cs = ax.contourf(xs, ys, zc, levels=levels, cmap=cmap, norm=norm, extend="max")
        if quantity == "p":
            ax.contour(xs, ys, z, levels=levels[::2], colors="k", linewidths=0.4)
        elif z.max() > 1e-9:  # fluidized somewhere below the surface (sigma = 0 on top)
            ax.contour(xs, ys, z, levels=[0.0], colors="k", linewidths=1.8)
            ax.contourf(xs, ys, z, levels=[0.0, np.inf], colors="none", hatches=["//"])
        if quantity == "p":
            cb = fig.colorbar(cs, ax=ax, shrink=0.9, format="%.2f", pad=0.02)
            cb.set_label(label, fontsize=9)
        ax.set_aspect(aspect)
        ax.set_xlabel("$x^* = x/l$ [-]")
        ax.set_ylabel("$y^* = y/H$ [-]")
        hc = meta.get("cavity_ratio", 0.0)
        regime = "static/expansion" if hc <= 0 else ("chimney" if hc >= 1 else f"cavity, $H_c/H$ = {hc:.2f}")
        ax.set_title(f"({chr(97 + k)}) $a^*$ = {meta['aperture']:g}, $q^*$ = {meta['q_star']:.5f}, "
                     f"$q^*_k$ = {meta['qk_star']:.3f}\n{regime}; inlet $p^*$ = {meta['inlet_p_star']:.3f}", fontsize=9)
        ax.axvspan(-meta["aperture"] / 2, meta["aperture"] / 2, ymin=0, ymax=0.025, color="orange")
    if quantity != "p":  # one shared scale: the sign of sigma'* is the point of figure 5
        cb = fig.colorbar(cs, ax=axes.ravel().tolist(), shrink=0.85, format="%.2f", pad=0.02)
        cb.set_label(label)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].axis("off")
    what = "excess pore pressure $p^*$" if quantity == "p" else \
        "effective stress $\\sigma'^*$ (hatched, black line: fluidized $\\sigma'^* \\geq 0$)"
    fig.suptitle(f"{args.title or 'Band aperture'}: {what}\n{kappa_note(metas[0])}, "
                 f"$H/l$ = {aspect:g}; aperture in orange; $q^* = \\kappa_0 q^*_k$", fontsize=10)
    save(fig, args.out)


def plot_diagram(args):
    d = args.dir[0]
    f = read_csv(os.path.join(d, "diagram.csv"))
    meta = read_json(os.path.join(d, "diagram.json"))
    a = f["a_star"]
    cav = f["cavity_q_star"]
    chi = f["chimney_q_star"]
    top = 1.25 * chi.max()
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    ax.fill_between(a, 0, cav, color="#cfe3f3", label="static / expansion")
    ax.fill_between(a, cav, chi, color="#f6d28b", label="cavity")
    ax.fill_between(a, chi, top, color="#e9967a", label="chimney")
    ax.plot(a, cav, "b-", lw=1.5, label="cavity onset")
    ax.plot(a, chi, "r-", lw=1.5, label="chimney")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, top)
    ax.set_xlabel("normalised aperture $a^* = a/l$ [-]")
    ax.set_ylabel("normalised flux $q^* = q\\mu/(D^2\\sigma'_0)$ [-]")
    k0 = meta["kappa0"]
    sec = ax.secondary_yaxis("right", functions=(lambda q: q / k0, lambda qk: qk * k0))
    sec.set_ylabel("$q^*_k = q/(K\\sigma'_0) = q^*/\\kappa_0$ [-]")
    ax.legend(loc="lower right", fontsize=8, framealpha=0.9)
    ax.set_title(f"Regime diagram of the analytical model (band aperture)\n{kappa_note(meta)}, "
                 f"$H/l$ = {meta['aspect']:g}")
    fig.tight_layout()
    save(fig, args.out)


def plot_cavity(args):
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    metas = []
    for d in args.dir:
        f = read_csv(os.path.join(d, "cavity.csv"))
        meta = read_json(os.path.join(d, "cavity.json"))
        metas.append(meta)
        if meta["geometry"] == "band":
            ax.plot(f["q_star"], f["cavity_ratio"], "-", lw=1.8, label=f"band, $a^*$ = {meta['aperture']:g}")
            ax.set_xlabel("normalised flux $q^* = q\\mu/(D^2\\sigma'_0)$ [-]")
            k0 = meta["kappa0"]
            if len(metas) == 1:
                top = ax.secondary_xaxis("top", functions=(lambda q, k0=k0: q / k0, lambda qk, k0=k0: qk * k0))
                top.set_xlabel("$q^*_k = q^*/\\kappa_0$ [-]")
        else:
            ax.plot(f["Q_m3_per_s"] * 1e6, f["cavity_ratio"], "-", lw=1.8,
                    label=f"disc d = {meta['d'] * 1e3:g} mm in {meta['L']:g} x {meta['S']:g} x {meta['H']:g} m box")
            ax.axvline(meta["cavity_Q"] * 1e6, color="b", ls=":", lw=1)
            ax.axvline(meta["chimney_Q"] * 1e6, color="r", ls=":", lw=1)
            ax.set_xlabel("flow rate Q [cm$^3$/s]  (1 cm$^3$/s = 3.6 l/h)")
    ax.set_ylabel("cavity height $H_c/H$ [-]")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    m = metas[0]
    if m["geometry"] == "band":
        note = f"{kappa_note(m)}, $H/l$ = {m['aspect']:g}"
    else:
        note = (f"{kappa_note(m)}, K = {m['K']:.3g} m$^2$/(Pa s)\nbeads D = {m['D'] * 1e3:g} mm, "
                f"$\\mu$ = {m['mu']:g} Pa s, cavity onset Q = {m['cavity_Q'] * 1e6:.1f} cm$^3$/s, "
                f"chimney Q = {m['chimney_Q'] * 1e6:.1f} cm$^3$/s (dotted)")
    ax.set_title(f"Cavity height versus flux (analytical model)\n{note}", fontsize=9)
    fig.tight_layout()
    save(fig, args.out)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("kind", choices=["fields", "diagram", "cavity"])
    p.add_argument("--dir", action="append", required=True, help="folder written by fluidize analytic")
    p.add_argument("--out", required=True, help="PNG to write")
    p.add_argument("--quantity", choices=["p", "sigma"], default="p", help="fields: p* or sigma'*")
    p.add_argument("--cols", type=int, default=0, help="fields: panels per row")
    p.add_argument("--title", default="", help="fields: title prefix")
    args = p.parse_args(argv)
    {"fields": plot_fields, "diagram": plot_diagram, "cavity": plot_cavity}[args.kind](args)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
