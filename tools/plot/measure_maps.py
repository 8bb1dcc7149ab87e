#!/usr/bin/env python3
"""Figures of the measures of one inject run, in the manner of the paper's numerical section.

    /usr/bin/python3 tools/plot/measure_maps.py MEASURE_DIR [--qstar-expansion 0.00095] ...

MEASURE_DIR is what `fluidize measure RUN` writes (default RUN/measure; `inject` writes the same
files in RUN/measure when measure.fields is on): measure.csv, fields_start.csv, fields_NNNN.csv.
A map level is the increasing-branch level nearest the q* asked (the paper's values by default);
"after the cycle" is the last level. Writes in MEASURE_DIR:

  porosity_expansion.png  Laguerre porosity maps, static and expansion (narrow colour scale)
  porosity_cavity.png     static, cavity, chimney, after the cycle (wide colour scale)
  porosity_regimes.png    the run's own first cavity and first chimney levels
  fluidized_zone.png      fluidized (sigma'_yy / sigma'_yy,0 < threshold) in red, the rest blue,
                          the zone connected to the inlet outlined
  cavity_height.png       H_c / H against q* (increasing and decreasing branches) with the
                          closed-form cavity height at the run's current K and at the initial K
  pressure_error.png      (p - p_analytic) / p_analytic,inlet at expansion and cavity fluxes
  isolines.png            the run's sigma'_yy / sigma'_yy,0 = threshold isoline beside the
                          analytic null effective stress isoline (same a*, H/l, current K)
  regimes.png             p* against q*, each level coloured by its regime
Colour scales and criteria are written on each figure.
"""
import argparse
import csv
import json
import os
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

REGIME_NAMES = {0: "static/expansion", 1: "cavity", 2: "chimney"}
REGIME_COLOURS = {0: "tab:blue", 1: "tab:orange", 2: "tab:red"}


def read_table(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0].keys()}


class Fields:
    """One fields_*.csv as 2-D arrays [row j, column in increasing x*]."""

    def __init__(self, path):
        t = read_table(path)
        self.nx = int(t["i"].max()) + 1
        self.ny = int(t["j"].max()) + 1
        order = np.lexsort((t["i"], t["j"]))
        xs = t["x_star"][order].reshape(self.ny, self.nx)[0]
        self.roll = -int(np.argmin(xs))
        self.t = {k: np.roll(v[order].reshape(self.ny, self.nx), self.roll, axis=1) for k, v in t.items()}
        y, ys = self.t["y_m"][:, 0], self.t["y_star"][:, 0]
        self.height = float(np.median(y[ys > 0] / ys[ys > 0]))
        self.hx = float(np.diff(np.sort(np.unique(t["x_m"])))[0]) if self.nx > 1 else 1.0
        self.hy = float(y[1] - y[0]) if self.ny > 1 else 1.0

    def __getitem__(self, k):
        return self.t[k]

    def has(self, k):
        return k in self.t

    def edges(self, h0):
        """Cell edges in x* (period 1) and in y / H0."""
        xc = self.t["x_star"][0]
        dx = 1.0 / self.nx
        xe = np.concatenate([xc - 0.5 * dx, [xc[-1] + 0.5 * dx]])
        yc = self.t["y_m"][:, 0]
        ye = np.concatenate([yc - 0.5 * self.hy, [yc[-1] + 0.5 * self.hy]]) / h0
        return xe, ye

    def centres(self, h0):
        return self.t["x_star"][0], self.t["y_m"][:, 0] / h0

    def in_bed(self):
        return self.t["y_m"] <= self.height


def pick(summary, q, branch_up=True):
    """Index (into summary rows) of the level nearest q* on the increasing branch."""
    lev, qs, d = summary["level"], summary["q_star"], summary["direction"]
    idx = [i for i in range(len(lev)) if (d[i] > 0) == branch_up or not branch_up]
    if not idx:
        idx = list(range(len(lev)))
    return min(idx, key=lambda i: abs(qs[i] - q))


def level_title(summary, i):
    reg = REGIME_NAMES.get(int(summary["regime"][i]), "?")
    return "level {:d}, q* = {:.3g} ({})".format(int(summary["level"][i]), summary["q_star"][i], reg)


def fields_of(mdir, summary, i):
    return Fields(os.path.join(mdir, "fields_{:04d}.csv".format(int(summary["level"][i]))))


def porosity_panel(ax, f, h0, vmin, vmax, title):
    xe, ye = f.edges(h0)
    n = np.ma.masked_where(~f.in_bed(), f["porosity_laguerre"])
    m = ax.pcolormesh(xe, ye, n, vmin=vmin, vmax=vmax, cmap="viridis", shading="flat")
    ax.set_title(textwrap.fill(title, 90), fontsize=8)
    ax.set_aspect(h0 / (f.hx * f.nx))
    ax.set_xlabel("x* = (x - x0) / l", fontsize=8)
    ax.set_ylabel("y / H0", fontsize=8)
    ax.tick_params(labelsize=7)
    return m


def porosity_figure(mdir, start, panels, vmin, vmax, name, note):
    h0 = start.height
    fig, axes = plt.subplots(len(panels), 1, figsize=(8.5, 3.0 * len(panels)), squeeze=False, layout="constrained")
    m = None
    for ax, (f, title) in zip(axes[:, 0], panels):
        m = porosity_panel(ax, f, h0, vmin, vmax, title)
    cb = fig.colorbar(m, ax=axes[:, 0].tolist(), orientation="horizontal", shrink=0.6, aspect=40)
    cb.set_label("porosity (Laguerre cells, coarse-grained)", fontsize=8)
    fig.suptitle(textwrap.fill(note, 100), fontsize=8)
    fig.savefig(os.path.join(mdir, name), dpi=130)
    plt.close(fig)


def zone_figure(mdir, start, panels, threshold, name):
    h0 = start.height
    fig, axes = plt.subplots(len(panels), 1, figsize=(8.5, 3.0 * len(panels)), squeeze=False, layout="constrained")
    cmap = matplotlib.colors.ListedColormap(["tab:blue", "tab:red", "white"])
    for ax, (f, title) in zip(axes[:, 0], panels):
        xe, ye = f.edges(h0)
        z = np.where(f["fluidized"] == 2, 2, f["fluidized"])
        ax.pcolormesh(xe, ye, z, cmap=cmap, vmin=-0.5, vmax=2.5, shading="flat")
        xc, yc = f.centres(h0)
        if f["connected"].max() > 0:
            ax.contour(xc, yc, f["connected"], levels=[0.5], colors="k", linewidths=1.0)
        if f.has("chimney_path") and f["chimney_path"].max() > 0 and "chimney" in title:
            ax.contour(xc, yc, f["chimney_path"], levels=[0.5], colors="yellow", linewidths=1.0, linestyles="--")
        ax.set_title(title, fontsize=8)
        ax.set_aspect(h0 / (f.hx * f.nx))
        ax.set_xlabel("x*", fontsize=8)
        ax.set_ylabel("y / H0", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.suptitle(textwrap.fill("red: fluidized, sigma'_yy / sigma'_yy,0 < {:g}; blue: not; white: not evaluated "
                               "(top margin); black line: zone connected to the inlet; yellow dashed (chimney levels): its path to the "
                               "surface through sigma'_yy < {:g} sigma'0".format(threshold, threshold), 100), fontsize=8)
    fig.savefig(os.path.join(mdir, name), dpi=130)
    plt.close(fig)


def cavity_figure(mdir, s, name):
    q, hc, d = s["q_star"], s["cavity_ratio"], s["direction"]
    fig, ax = plt.subplots(figsize=(6, 4.2))
    up = d > 0
    ax.plot(q[up], hc[up], "o-", ms=3, label="DEM-PFV, increasing flux")
    if (~up).any():
        ax.plot(q[~up], hc[~up], "s--", ms=3, label="DEM-PFV, decreasing flux")
    if "cavity_ratio_analytic" in s and s["cavity_ratio_analytic"].max() > 0:
        ax.plot(q[up], s["cavity_ratio_analytic"][up], "-", color="tab:red", lw=1,
                label="closed form, K of the current porosity above the inlet")
        ax.plot(q[up], s["cavity_ratio_analytic_k0"][up], ":", color="tab:red", lw=1, label="closed form, K of the initial layer")
    ax.set_xlabel("q*")
    ax.set_ylabel("H_c / H")
    ax.set_ylim(-0.03, 1.05)
    ax.legend(fontsize=8)
    ax.set_title("cavity height: highest fluidized cell connected to the inlet; 1 = chimney", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(mdir, name), dpi=130)
    plt.close(fig)


def error_figure(mdir, start, panels, s, name):
    h0 = start.height
    fig, axes = plt.subplots(len(panels), 1, figsize=(8.5, 3.0 * len(panels)), squeeze=False, layout="constrained")
    m = None
    for ax, (f, title, i) in zip(axes[:, 0], panels):
        xe, ye = f.edges(h0)
        e = np.ma.masked_where(~f.in_bed(), f["p_error"])
        m = ax.pcolormesh(xe, ye, e, vmin=-0.3, vmax=0.3, cmap="RdBu_r", shading="flat")
        ax.set_title("{}\ninlet region max |err| {:.2f}, far-field mean |err| {:.3f}".format(
            title, s["p_error_inlet_max"][i], s["p_error_far_mean"][i]), fontsize=8)
        ax.set_aspect(h0 / (f.hx * f.nx))
        ax.set_xlabel("x*", fontsize=8)
        ax.set_ylabel("y / H0", fontsize=8)
        ax.tick_params(labelsize=7)
    cb = fig.colorbar(m, ax=axes[:, 0].tolist(), orientation="horizontal", shrink=0.6, aspect=40)
    cb.set_label("(p - p_analytic) / p_analytic,inlet", fontsize=8)
    fig.suptitle(textwrap.fill("pore pressure against the closed form (same a*, H/l, the run's current K); "
                               "inlet region: within a/2 + 3 D of the inlet", 100), fontsize=8)
    fig.savefig(os.path.join(mdir, name), dpi=130)
    plt.close(fig)


def isoline_figure(mdir, start, panels, threshold, name):
    h0 = start.height
    fig, axes = plt.subplots(len(panels), 1, figsize=(8.5, 3.0 * len(panels)), squeeze=False, layout="constrained")
    m = None
    for ax, (f, title) in zip(axes[:, 0], panels):
        xe, ye = f.edges(h0)
        xc, yc = f.centres(h0)
        sstar = np.ma.masked_where(~f.in_bed(), f["sigma_star"])
        m = ax.pcolormesh(xe, ye, sstar, vmin=0.0, vmax=1.0, cmap="cividis", shading="flat")
        rows = yc * h0 <= f.height
        inbed = np.broadcast_to(rows[:, None], f["sigma_star"].shape)
        if f.has("sigma_star_mean"):  # the paper's sigma'* = 0.1 line of the run (sigma'0 normalisation)
            st = np.ma.masked_where(~inbed, f["sigma_star_mean"])
            if st.count() and st.min() < threshold < st.max():
                ax.contour(xc, yc, st, levels=[threshold], colors="tab:red", linewidths=1.4)
        ratio = np.ma.masked_where(f["fluidized"] == 2, f["sigma_ratio"])  # evaluated cells only
        if ratio.count() and ratio.min() < threshold < ratio.max():
            ax.contour(xc, yc, ratio, levels=[threshold], colors="orange", linewidths=1.0, linestyles=":")
        for key, style in (("sigma_star_analytic", "--"), ("sigma_star_analytic_k0", ":")):
            if f.has(key):
                an = np.ma.masked_where(~inbed, f[key])
                if an.count() and an.min() < 0.0 < an.max():
                    ax.contour(xc, yc, an, levels=[0.0], colors="white", linewidths=1.2, linestyles=style)
        ax.set_title(title, fontsize=8)
        ax.set_aspect(h0 / (f.hx * f.nx))
        ax.set_xlabel("x*", fontsize=8)
        ax.set_ylabel("y / H0", fontsize=8)
        ax.tick_params(labelsize=7)
    cb = fig.colorbar(m, ax=axes[:, 0].tolist(), orientation="horizontal", shrink=0.6, aspect=40)
    cb.set_label("sigma'_yy / sigma'0 (run)", fontsize=8)
    fig.suptitle(textwrap.fill("red: run, sigma'* = sigma'_yy / sigma'0 = {:g} (time-averaged stress); orange dotted: "
                               "run, sigma'_yy / sigma'_yy,0 = {:g} (fluidized zone); white: closed form, null "
                               "effective stress (sigma'* = 0) at the run's a*, H/l, with the current K (dashed) and "
                               "the initial K (dotted)".format(
                                   threshold, threshold), 110), fontsize=8)
    fig.savefig(os.path.join(mdir, name), dpi=130)
    plt.close(fig)


def regime_figure(mdir, s, name):
    fig, ax = plt.subplots(figsize=(6, 4.2))
    q, p, r, d, b = s["q_star"], s["p_star"], s["regime"], s["direction"], s["bubbling"]
    ax.plot(q, p, "-", color="0.7", lw=0.8)
    for k, lab in REGIME_NAMES.items():
        for up, mk in ((True, "o"), (False, "s")):
            sel = (r == k) & ((d > 0) == up)
            if sel.any():
                ax.plot(q[sel], p[sel], mk, color=REGIME_COLOURS[k], ms=4,
                        label="{} ({})".format(lab, "up" if up else "down"))
    if (b > 0).any():
        ax.plot(q[b > 0], p[b > 0], "x", color="k", ms=6, label="bubbling")
    ax.set_xlabel("q*")
    ax.set_ylabel("p*")
    ax.legend(fontsize=7)
    ax.set_title("regime of each level from the cavity height; bubbling: rising porosity peak and "
                 "inlet pressure fluctuations", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(mdir, name), dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mdir")
    ap.add_argument("--qstar-expansion", type=float, default=0.00095)
    ap.add_argument("--qstar-cavity", type=float, default=0.00116)
    ap.add_argument("--qstar-chimney", type=float, default=0.00145)
    ap.add_argument("--qstar-isolines", type=str, default="0.00105,0.00114,0.00120")
    ap.add_argument("--threshold", type=float, default=None)
    ap.add_argument("--zone-qstar", type=str, default=None,
                    help="q* of the fluidized_zone.png panels, comma-separated (default: cavity, chimney)")
    a = ap.parse_args()
    mdir = a.mdir
    s = read_table(os.path.join(mdir, "measure.csv"))
    if not s:
        raise SystemExit("no measured level in " + mdir)
    mj = os.path.join(mdir, "measure.json")
    info = {}
    if os.path.exists(mj):
        with open(mj) as f:
            info = json.load(f)
    threshold = a.threshold if a.threshold is not None else info.get("threshold", 0.1)
    width = info.get("kernel_width_d")
    start = Fields(os.path.join(mdir, "fields_start.csv"))
    h0 = start.height
    ie, ic, ih = (pick(s, q) for q in (a.qstar_expansion, a.qstar_cavity, a.qstar_chimney))
    last = len(s["level"]) - 1
    note = "per-particle porosity 1 - V_sphere / V_Laguerre cell, Gaussian average (w = {}); top fringe: " \
           "surface cells reach the top plane (artifact)".format("{:g} D".format(width) if width else "?")
    bulk = lambda i: "bulk {:.3f}".format(s["porosity_laguerre_bulk"][i])  # noqa: E731
    porosity_figure(mdir, start, [(start, "static, q* = 0 (start), " + "bulk {:.3f}".format(
        float(np.mean(start["porosity_laguerre"][(start["y_m"] > 0.05 * h0) & (start["y_m"] < 0.85 * h0)])))),
                                  (fields_of(mdir, s, ie), level_title(s, ie) + ", " + bulk(ie))],
                    0.33, 0.40, "porosity_expansion.png", note + "; narrow scale")
    porosity_figure(mdir, start, [(start, "static, q* = 0 (start)"),
                                  (fields_of(mdir, s, ic), level_title(s, ic)),
                                  (fields_of(mdir, s, ih), level_title(s, ih)),
                                  (fields_of(mdir, s, last), "after the cycle: " + level_title(s, last))],
                    0.30, 0.60, "porosity_cavity.png", note)
    up = s["direction"] > 0
    own = []
    for k in (1, 2):
        sel = np.where(up & (s["regime"] == k))[0]
        if len(sel):
            own.append((fields_of(mdir, s, sel[0]), "first {} level: {}".format(REGIME_NAMES[k], level_title(s, sel[0]))))
    if own:
        porosity_figure(mdir, start, own, 0.30, 0.60, "porosity_regimes.png", note)
    zone = [ic, ih] if a.zone_qstar is None else [pick(s, float(q)) for q in a.zone_qstar.split(",")]
    zone_figure(mdir, start, [(fields_of(mdir, s, i), level_title(s, i)) for i in zone], threshold,
                "fluidized_zone.png")
    cavity_figure(mdir, s, "cavity_height.png")
    fe = fields_of(mdir, s, ie)
    if fe.has("p_error"):
        error_figure(mdir, start, [(fe, level_title(s, ie), ie), (fields_of(mdir, s, ic), level_title(s, ic), ic)], s,
                     "pressure_error.png")
    iso = [pick(s, float(q)) for q in a.qstar_isolines.split(",")]
    isoline_figure(mdir, start, [(fields_of(mdir, s, i), level_title(s, i)) for i in iso], threshold, "isolines.png")
    regime_figure(mdir, s, "regimes.png")


if __name__ == "__main__":
    main()
