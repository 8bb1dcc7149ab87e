#!/usr/bin/python3
"""Cost against size from a bench/scale/run JSON: log-log figure, power-law fits and table.

usage: scale_costs.py SCALE.json OUT.png [--table OUT.md] [--fit-min N] [--budget-s 3600]

For each cost c(N) (fluidize: DEM step alone, coupled step and its DEM / solve / forces parts,
remesh, peak memory, deposit; YADE: coupled step, remesh, peak memory) the exponent b of
c = a N^b is the least-squares slope of ln c against ln N over the sizes N >= --fit-min (default
5000: below it fixed costs weigh; the fit over every size is printed too). b is compared with N
log N, whose local slope over 5k-100k is 1 + 1/ln N ~ 1.1: the table also gives the slope of
c / (N ln N), positive when the cost grows faster than N log N.
The paper-length cycle (the JSON's paper_cycle: steps, fluid solves and remeshes of
studies/inject/paper_phi5.toml's run) is costed at each N as
    steps x DEM ms + solves x (solve + forces) ms + remeshes x remesh s
from the coupled measurement's parts (the fluid solved every step there, so the factor is warm:
the cycle solves every 4th step with a cold factor, ~20 % slower, so this is a lower bound), and
the largest N within --budget-s (default one hour) is found on the fits (beyond the largest
measured N: an extrapolation, said so).
Writes OUT.png (2 x 2 panels) and prints the markdown table and fits on stdout (and to --table).
"""
import argparse
import json
import math
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def fit(points):
    """Least-squares ln c = ln a + b ln N over (N, c) points with c > 0; (a, b) or None."""
    pts = [(math.log(n), math.log(c)) for n, c in points if c and c > 0]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    if sxx == 0:
        return None
    b = sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx
    return math.exp(my - b * mx), b


def series(data):
    """name -> list of (N, value), with its unit."""
    s = {}

    def add(name, unit, n, v):
        if v is None or (isinstance(v, float) and not math.isfinite(v)):
            return
        s.setdefault(name, (unit, []))[1].append((n, v))

    for e in data["sizes"]:
        n = e["N"]
        if e.get("deposit"):
            add("fluidize deposit, 1 thread", "s", n, e["deposit"]["wall_s"])
        for t, d in sorted(e.get("dem", {}).items()):
            add("fluidize DEM step alone, %s thr" % t, "ms", n, d["us_per_particle_step"] * n / 1e3)
        pf = e.get("pfv")
        if pf:
            add("factor stored entries", "", n, pf.get("factor_nnz"))
            add("factor flops", "", n, pf.get("factor_flops"))
            add("bench pfv triangulation, 1 thr", "s", n, pf.get("triangulate_s"))
            add("bench pfv geometry, 1 thr", "s", n, pf.get("geometry_s"))
            add("bench pfv factorization, 1 thr", "s", n, pf.get("factorize_s"))
            add("bench pfv solve alone, 1 thr", "ms", n, pf.get("solve_ms"))
        for t, c in sorted(e.get("coupled", {}).items()):
            f = c.get("fluidize")
            if f:
                # the mean over every step (as its parts below; side_by_side's step_ms_all since
                # 2026-12-24, when its step_ms became YADE's rule: each level's steady steps, the
                # fastest level, given in the next row) and the remesh alone (remesh_only_s; its
                # remesh_s adds the first step on the new mesh, which the parts already count)
                add("fluidize coupled step, %s thr" % t, "ms", n, f.get("step_ms_all", f["step_ms"]))
                if "step_ms_all" in f:
                    add("  by YADE's rule, %s thr" % t, "ms", n, f["step_ms"])
                add("  DEM part, %s thr" % t, "ms", n, f.get("dem_ms"))
                add("  solve part, %s thr" % t, "ms", n, f.get("solve_ms"))
                add("  forces part, %s thr" % t, "ms", n, f.get("forces_ms"))
                add("fluidize remesh, %s thr" % t, "s", n, f.get("remesh_only_s", f["remesh_s"]))
                add("fluidize peak memory, %s thr" % t, "MB", n, f.get("peak_rss_mb"))
                add("cells", "", n, f.get("cells"))
            y = c.get("yade")
            if y:
                add("YADE coupled step, -j%s" % t, "ms", n, y["step_ms"])
                add("YADE remesh, -j%s" % t, "s", n, y["remesh_s"])
                add("YADE peak memory, -j%s" % t, "MB", n, y.get("peak_rss_mb"))
    return s


def cycle_s(pc, dem_ms, fluid_ms, remesh_s):
    return pc["steps"] * dem_ms / 1e3 + pc["solves"] * fluid_ms / 1e3 + pc["remeshes"] * remesh_s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scale_json")
    ap.add_argument("out_png")
    ap.add_argument("--table", default=None)
    ap.add_argument("--fit-min", type=int, default=5000)
    ap.add_argument("--budget-s", type=float, default=3600.0)
    a = ap.parse_args()
    try:
        with open(a.scale_json) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        print("scale_costs.py: SCALE.json = %s: %s" % (a.scale_json, e), file=sys.stderr)
        sys.exit(2)
    if "sizes" not in data or not data["sizes"]:
        print("scale_costs.py: SCALE.json = %s: no 'sizes' (not a bench/scale/run result)" % a.scale_json, file=sys.stderr)
        sys.exit(2)
    s = series(data)
    lines = []
    sizes = [e["N"] for e in data["sizes"]]
    lines.append("| cost | unit | " + " | ".join("N = %d" % n for n in sizes) +
                 " | exponent b (N >= %d) | b (all N) | slope of c / (N ln N) |" % a.fit_min)
    lines.append("| --- | --- | " + " | ".join("---" for _ in sizes) + " | --- | --- | --- |")
    fits = {}
    for name, (unit, pts) in s.items():
        vals = dict(pts)
        row = ["%.4g" % vals[n] if n in vals else "–" for n in sizes]
        big = [(n, v) for n, v in pts if n >= a.fit_min]
        fb, fa = fit(big), fit(pts)
        fr = fit([(n, v / (n * math.log(n))) for n, v in big])
        fits[name] = fb or fa
        lines.append("| %s | %s | %s | %s | %s | %s |" % (
            name, unit, " | ".join(row), "%.2f" % fb[1] if fb else "–", "%.2f" % fa[1] if fa else "–",
            "%+.2f" % fr[1] if fr else "–"))
    pc = data.get("paper_cycle")
    if pc:
        lines.append("")
        lines.append("Paper-length cycle (%d steps, %d fluid solves, %d remeshes; %s), costed from the parts:"
                     % (pc["steps"], pc["solves"], pc["remeshes"], pc["summary"]))
        lines.append("")
        lines.append("| threads | " + " | ".join("N = %d [s]" % n for n in sizes) + " | largest N in %.0f s |" % a.budget_s)
        lines.append("| --- | " + " | ".join("---" for _ in sizes) + " | --- |")
        nmax = max(sizes)
        for t in sorted({t for e in data["sizes"] for t in e.get("coupled", {})}):
            cells = []
            for e in data["sizes"]:
                f = e.get("coupled", {}).get(t, {}).get("fluidize")
                cells.append("%.0f" % cycle_s(pc, f["dem_ms"], f["solve_ms"] + f["forces_ms"], f["remesh_s"]) if f else "–")
            fd, fs, ff, fm = (fits.get(k) for k in ("  DEM part, %s thr" % t, "  solve part, %s thr" % t,
                                                    "  forces part, %s thr" % t, "fluidize remesh, %s thr" % t))
            answer = "–"
            if all((fd, fs, ff, fm)):
                def model(n):
                    return cycle_s(pc, fd[0] * n ** fd[1], fs[0] * n ** fs[1] + ff[0] * n ** ff[1], fm[0] * n ** fm[1])
                lo, hi = 1000.0, 1e8
                if model(lo) > a.budget_s:
                    answer = "< 1000"
                else:
                    for _ in range(200):
                        mid = math.sqrt(lo * hi)
                        lo, hi = (mid, hi) if model(mid) <= a.budget_s else (lo, mid)
                    answer = "%.0fk%s" % (lo / 1e3, " (extrapolated beyond %dk)" % (nmax // 1000) if lo > nmax else "")
            lines.append("| %s | %s | %s |" % (t, " | ".join(cells), answer))
    text = "\n".join(lines)
    print(text)
    if a.table:
        with open(a.table, "w") as f:
            f.write(text + "\n")

    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    ts = sorted({t for e in data["sizes"] for t in e.get("coupled", {})})
    tmax = ts[-1] if ts else "1"
    panels = [
        ("coupled step, fluid every step [ms] (parts: %s threads)" % tmax,
         ["fluidize coupled step, %s thr" % t for t in ts] + ["YADE coupled step, -j%s" % t for t in ts] +
         ["  %s part, %s thr" % (p, tmax) for p in ("DEM", "solve", "forces")]),
        ("remesh [s] and its parts (bench pfv, 1 thread)",
         ["fluidize remesh, %s thr" % t for t in ts] + ["YADE remesh, -j%s" % t for t in ts] +
         ["bench pfv %s, 1 thr" % p for p in ("triangulation", "geometry", "factorization")]),
        ("peak resident memory of a short inject [MB]",
         ["fluidize peak memory, %s thr" % t for t in ts] + ["YADE peak memory, -j%s" % t for t in ts]),
        ("DEM step alone [ms], deposit [s], factor entries / 1e6",
         ["fluidize DEM step alone, %s thr" % t for t in ts] + ["fluidize deposit, 1 thread", "factor stored entries"]),
    ]
    nn = [min(sizes), max(sizes)]
    for ax, (title, names) in zip(axes.flat, panels):
        ref = None
        for i, name in enumerate(names):
            if name not in s:
                continue
            pts = sorted(s[name][1])
            if name == "factor stored entries":
                pts = [(n, v / 1e6) for n, v in pts]
            fb = fits.get(name)
            part = name.startswith("  ") or name.startswith("bench pfv")
            style = ":" if part else ("--" if name.startswith("YADE") else "-")
            lab = name.strip() + (" (b = %.2f)" % fb[1] if fb else "")
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], style, color="C%d" % (i % 10), marker="o", ms=4, label=lab)
            if ref is None or len(pts) > ref[0]:
                ref = (len(pts), pts[-1])
        if ref:
            n1, c1 = ref[1]
            ax.loglog(nn, [c1 * (n / n1) for n in nn], color="0.6", lw=0.8, label="∝ N")
            ax.loglog(nn, [c1 * (n * math.log(n)) / (n1 * math.log(n1)) for n in nn], color="0.3", lw=0.8, ls="-.",
                      label="∝ N ln N")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("spheres N")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    load = "load %.2f at start, %.2f at end" % (data.get("load_start", float("nan")), data.get("load_end", float("nan")))
    partial = "; incomplete run" if data.get("complete") is False else ""
    fig.suptitle("fluidize cost against size (%s, %s, %s%s)" % (data.get("date", "?"), data.get("commit", "?"), load, partial),
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(a.out_png, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
