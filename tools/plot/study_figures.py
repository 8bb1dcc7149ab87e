#!/usr/bin/env python3
"""The paper's study figures (Montellà et al. 2016) from `fluidize inject` run folders, named by the
paper's LaTeX labels:

    study_figures.py pressure_inc_dec OUT.png LABEL=RUN
    study_figures.py pressure_comparison OUT.png LABEL=RUN
    study_figures.py sensitivity_curves OUT.png --mu LABEL=RUN ... --size LABEL=RUN ...
    study_figures.py dimensionless_aperture_curves OUT.png LABEL=RUN ...
    study_figures.py DEM_diagram OUT.png LABEL=RUN ... --analytic DIR
    study_figures.py analytical_diagram OUT.png --analytic DIR

RUN is a folder with levels.csv and summary.json (docs/coupling.md); LABEL is the swept value
(a*, mu, D). DIR is the output of `fluidize analytic diagram`. Each figure writes beside OUT.png a
CSV of the numbers it drew (OUT.csv), which studies/report/make_report.py quotes. Error bars are the
standard error of each level's p* (`p_star_sem`), or its standard deviation for runs without it.
The PNG and the CSV are written under a temporary name and renamed.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

REGIMES = {0: "static / expansion", 1: "cavity", 2: "chimney"}
REGIME_COLOURS = {0: "#4c72b0", 1: "#dd8452", 2: "#c44e52"}


# --- reading ----------------------------------------------------------------------------------------
def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def col(rows, *names, default=None):
    """Column by the first of its names present (the files name units since issue 15)."""
    for n in names:
        if rows and n in rows[0]:
            return [float(r[n]) for r in rows]
    if default is not None:
        return [default] * len(rows)
    raise KeyError(f"none of the columns {names} in levels.csv")


class Run:
    def __init__(self, label, d):
        self.label, self.dir = label, d
        self.rows = read_csv(os.path.join(d, "levels.csv"))
        with open(os.path.join(d, "summary.json")) as f:
            self.summary = json.load(f)
        r = self.rows
        self.q = col(r, "q_star")
        self.Q = col(r, "Q_m3_per_s")
        self.p = col(r, "p_star")
        self.P = col(r, "p_inlet_Pa")
        self.err = col(r, "p_star_sem", default=float("nan"))
        if all(math.isnan(e) for e in self.err):
            self.err = col(r, "p_star_std")
        self.direction = col(r, "direction")
        self.qk = col(r, "qk_star")
        self.qk_pfv = col(r, "qk_pfv_star", default=float("nan"))
        self.regime = col(r, "regime", default=-1)
        self.cavity = col(r, "cavity_ratio", default=float("nan"))
        self.extended = col(r, "extended", default=0)
        top = max(range(len(self.q)), key=lambda i: self.q[i]) if self.q else -1
        self.up = list(range(top + 1))
        self.down = list(range(top, len(self.q)))

    def peak(self):
        """Largest p* of the increasing branch and its q*."""
        i = max(self.up, key=lambda k: self.p[k])
        return self.p[i], self.q[i]

    def first(self, regime):
        """q* of the first level of the increasing branch in that regime (or later), None if none."""
        for i in self.up:
            if self.regime[i] >= regime:
                return self.q[i]
        return None

    def plateau(self, q_from):
        """Mean, standard error and count of p* over the increasing levels with q* >= q_from."""
        v = [self.p[i] for i in self.up if self.q[i] >= q_from]
        e = [self.err[i] for i in self.up if self.q[i] >= q_from]
        if not v:
            return None
        m = sum(v) / len(v)
        spread = math.sqrt(sum((x - m) ** 2 for x in v) / max(1, len(v) - 1)) / math.sqrt(len(v))
        within = math.sqrt(sum(x * x for x in e)) / len(v) if e else 0.0
        return m, math.sqrt(spread ** 2 + within ** 2), len(v)


def runs(args):
    out = []
    for a in args:
        label, sep, d = a.partition("=")  # a run folder may hold "=", a label not
        if not sep:
            label, d = "", a
        out.append(Run(label or os.path.basename(d.rstrip("/")), d))
    return out


# --- writing ----------------------------------------------------------------------------------------
def save(fig, png, table=None, header=None):
    tmp = png + ".tmp.png"
    fig.savefig(tmp, dpi=130)
    plt.close(fig)
    if table is not None:
        ctmp = png[:-4] + ".csv.tmp"
        with open(ctmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            w.writerows(table)
        os.replace(ctmp, png[:-4] + ".csv")
    os.replace(tmp, png)


def branch_plot(ax, run, x, y, idx, **kw):
    ax.errorbar([x[i] for i in idx], [y[i] for i in idx], yerr=[run.err[i] for i in idx], capsize=2, ms=3, **kw)


# --- the figures ------------------------------------------------------------------------------------
def pressure_inc_dec(a):
    (r,) = runs(a.runs)
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    branch_plot(ax, r, r.q, r.p, r.up, fmt="o-", label="increasing flux")
    if len(r.down) > 1:
        branch_plot(ax, r, r.q, r.p, r.down, fmt="s--", label="decreasing flux")
    pk, pq = r.peak()
    ax.axhline(1.10, color="0.5", ls=":", lw=0.9, label="paper's peak p* = 1.10")
    ax.annotate(f"peak {pk:.3f} at q* = {pq:.2e}", (pq, pk), textcoords="offset points", xytext=(8, 6), fontsize=8)
    for reg, name in ((1, "cavity"), (2, "chimney")):
        q0 = r.first(reg)
        if q0 is not None:
            ax.axvline(q0, color=REGIME_COLOURS[reg], lw=0.8, ls="--")
            ax.text(q0, ax.get_ylim()[0] + 0.02, f" {name}", color=REGIME_COLOURS[reg], fontsize=8, rotation=90,
                    va="bottom")
    ax.set_xlabel("$q^* = q\\mu/(D^2\\sigma'_0)$")
    ax.set_ylabel("$p^* = P_{inlet}/\\sigma'_0$")
    s = r.summary
    ax.set_title(f"pressure_inc_dec: a* = {s['aperture_star']:.2f}, {s['particles']} spheres, "
                 f"friction {s.get('scenario', {}).get('values', {}).get('contact.friction_deg', '?')} deg", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    table = [[r.q[i], r.p[i], r.err[i], int(r.direction[i]), int(r.regime[i])] for i in range(len(r.q))]
    save(fig, a.out, table, ["q_star", "p_star", "p_star_err", "direction", "regime"])


def pressure_comparison(a):
    (r,) = runs(a.runs)
    s = r.summary
    k0 = s["kappa0_pfv"]
    slope = s.get("analytic_inlet_slope") or 0.0
    qk_const = [q / k0 for q in r.q]
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    up = r.up
    xmax = max(max(qk_const[i] for i in up), max((r.qk_pfv[i] for i in up if not math.isnan(r.qk_pfv[i])), default=0))
    if slope > 0:
        ax.plot([0, xmax], [0, slope * xmax], "r-o", ms=3, markevery=[1], label=f"analytic, slope {slope:.3f}")
    branch_plot(ax, r, qk_const, r.p, up, fmt="s-", label="DEM-PFV, constant K (initial layer)")
    if not all(math.isnan(r.qk_pfv[i]) for i in up):
        branch_plot(ax, r, r.qk_pfv, r.p, up, fmt="^-", label="DEM-PFV, updated K (porosity above the inlet)")
    # the paper's points: 1 end of the linear part (2 % off the analytic line), 2 the peak, 3 chimney
    marks = {}
    for i in up:
        if slope > 0 and r.p[i] < 0.98 * slope * qk_const[i] and "1" not in marks:
            marks["1"] = i
    ipk = max(up, key=lambda k: r.p[k])
    marks["2"] = ipk
    for i in up:
        if r.regime[i] >= 2:
            marks["3"] = i
            break
    for name, i in marks.items():
        ax.annotate(name, (qk_const[i], r.p[i]), textcoords="offset points", xytext=(4, 6), fontsize=10, weight="bold")
    ax.set_xlabel("$q^*_k = q/(K\\sigma'_0)$")
    ax.set_ylabel("$p^*$")
    ax.set_title(f"pressure_comparison: a* = {s['aperture_star']:.2f}, increasing branch, K0: kappa0 = {k0:.3g}",
                 fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    table = [[r.q[i], qk_const[i], r.qk_pfv[i], r.p[i], slope * qk_const[i]] for i in up]
    save(fig, a.out, table, ["q_star", "qk_star_constant", "qk_star_updated", "p_star", "p_star_analytic_constant"])


def sensitivity_curves(a):
    groups = [("viscosity $\\mu$ [Pa s]", runs(a.mu)), ("diameter D [m]", runs(a.size))]
    fig, axs = plt.subplots(2, 2, figsize=(10, 8))
    table = []
    for row, (what, rs) in enumerate(groups):
        for r in rs:
            branch_plot(axs[row][0], r, r.q, r.p, r.up, fmt="o-", label=r.label)
            axs[row][1].plot([r.Q[i] for i in r.up], [r.P[i] for i in r.up], "o-", ms=3, label=r.label)
            pk, pq = r.peak()
            ipk = max(r.up, key=lambda k: r.p[k])
            table.append([what.split()[0], r.label, pk, pq, r.P[ipk], r.Q[ipk]])
        axs[row][0].set_xlabel("$q^*$")
        axs[row][0].set_ylabel("$p^*$")
        axs[row][0].legend(title=what, fontsize=8)
        axs[row][1].axhline(3400, color="0.5", ls=":", lw=0.9, label="paper's peak 3400 Pa")
        axs[row][1].set_xlabel("Q [m$^3$/s]")
        axs[row][1].set_ylabel("$P_{inlet}$ [Pa]")
        axs[row][1].set_xscale("log")
        axs[row][1].legend(title=what, fontsize=8)
    for ax, t in zip(axs.flat, "abcd"):
        ax.set_title(f"({t})", fontsize=9, loc="left")
    fig.suptitle("sensitivity_curves: a* = 0.1, increasing flux; (a, c) dimensionless, (b, d) physical units")
    fig.tight_layout()
    save(fig, a.out, table, ["group", "value", "peak_p_star", "peak_q_star", "peak_p_inlet_Pa", "peak_Q_m3_per_s"])


def dimensionless_aperture_curves(a):
    rs = sorted(runs(a.runs), key=lambda r: r.summary["aperture_star"])
    fig, ax = plt.subplots(figsize=(7, 5))
    cmap = plt.get_cmap("viridis")
    table = []
    for k, r in enumerate(rs):
        c = cmap(k / max(1, len(rs) - 1))
        branch_plot(ax, r, r.q, r.p, r.up, fmt="o-", color=c, label=f"a* = {r.summary['aperture_star']:.2f}")
        pk, pq = r.peak()
        pl = r.plateau(1.5e-3)
        table.append([r.summary["aperture_star"], pk, pq] + (list(pl) if pl else [float("nan")] * 3))
    ax.axhline(1.0, color="0.5", ls=":", lw=0.9, label="p* = 1 (homogeneous fluidization)")
    ax.axvline(1.5e-3, color="0.7", ls="--", lw=0.8)
    ax.set_xlabel("$q^*$")
    ax.set_ylabel("$p^*$")
    ax.set_title("dimensionless_aperture_curves: increasing flux", fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    save(fig, a.out, table, ["a_star", "peak_p_star", "peak_q_star", "plateau_p_star", "plateau_p_star_err", "plateau_levels"])


def read_diagram(d):
    f = read_csv(os.path.join(d, "diagram.csv"))
    with open(os.path.join(d, "diagram.json")) as fh:
        meta = json.load(fh)
    return ([float(r["a_star"]) for r in f], [float(r["cavity_q_star"]) for r in f],
            [float(r["chimney_q_star"]) for r in f], meta)


def DEM_diagram(a):
    rs = sorted(runs(a.runs), key=lambda r: r.summary["aperture_star"])
    fig, ax = plt.subplots(figsize=(6.6, 5))
    table = []
    seen = set()
    for r in rs:
        astar = r.summary["aperture_star"]
        for i in r.up:
            reg = int(r.regime[i])
            if reg < 0:
                continue
            ax.scatter([astar], [r.q[i]], s=14, color=REGIME_COLOURS[reg],
                       label=REGIMES[reg] if reg not in seen else None, zorder=3)
            seen.add(reg)
        cav, chi = r.first(1), r.first(2)
        table.append([astar, cav if cav is not None else float("nan"), chi if chi is not None else float("nan")])
    # boundaries of the runs: first cavity and first chimney level per a*
    for j, (name, ls) in enumerate((("DEM cavity onset", "-"), ("DEM chimney", "-"))):
        pts = [(t[0], t[1 + j]) for t in table if not math.isnan(t[1 + j])]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], ls, color=REGIME_COLOURS[1 + j], lw=1.2, label=name)
    if a.analytic:
        aa, cav, chi, meta = read_diagram(a.analytic)
        ax.plot(aa, cav, "b:", lw=1.2, label="analytic cavity onset")
        ax.plot(aa, chi, "r:", lw=1.2, label="analytic chimney")
    ax.set_xlim(0, 1.02)
    ax.set_xlabel("$a^* = a/l$")
    ax.set_ylabel("$q^*$")
    ax.set_title("DEM_diagram: regime of every level (measure: sigma'_yy / sigma'_yy,0 < 0.1)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    save(fig, a.out, table, ["a_star", "cavity_q_star", "chimney_q_star"])


def analytical_diagram(a):
    aa, cav, chi, meta = read_diagram(a.analytic)
    top = 1.25 * max(chi)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    ax.fill_between(aa, 0, cav, color="#cfe3f3", label="static / expansion")
    ax.fill_between(aa, cav, chi, color="#f6d28b", label="cavity")
    ax.fill_between(aa, chi, top, color="#e9967a", label="chimney")
    ax.plot(aa, cav, "b-", lw=1.5)
    ax.plot(aa, chi, "r-", lw=1.5)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, top)
    ax.set_xlabel("$a^* = a/l$")
    ax.set_ylabel("$q^*$")
    ax.set_title(f"analytical_diagram: H/l = {meta['aspect']:g}, kappa0 = {meta['kappa0']:.3g} "
                 f"(Kozeny-Carman, n = {meta['porosity']:g})", fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    save(fig, a.out, [[x, y, z] for x, y, z in zip(aa, cav, chi)], ["a_star", "cavity_q_star", "chimney_q_star"])


FIGURES = {f.__name__: f for f in (pressure_inc_dec, pressure_comparison, sensitivity_curves,
                                    dimensionless_aperture_curves, DEM_diagram, analytical_diagram)}


def main(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("figure", choices=sorted(FIGURES))
    p.add_argument("out", help="PNG to write (and OUT.csv beside it)")
    p.add_argument("runs", nargs="*", metavar="LABEL=RUN")
    p.add_argument("--mu", nargs="*", default=[], metavar="LABEL=RUN")
    p.add_argument("--size", nargs="*", default=[], metavar="LABEL=RUN")
    p.add_argument("--analytic", help="folder of `fluidize analytic diagram`")
    a = p.parse_args(argv)
    if not a.out.endswith(".png"):
        p.error("OUT must end in .png")
    FIGURES[a.figure](a)


if __name__ == "__main__":
    main(sys.argv[1:])
