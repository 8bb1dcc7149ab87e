#!/usr/bin/env python3
"""Writes OUT/report/REPORT.md: every figure of the study beside the paper's numbers.

    make_report.py --out OUT [--notes studies/report/notes.md] [--paper studies/reference/paper_numbers.csv]

OUT is the study's output folder (studies/Snakefile: config["out"]): figures/<label>.png with the
CSV of the numbers each one drew (tools/plot/study_figures.py, tools/plot/measure_maps.py), and
runs/<run>/ with levels.csv and summary.json. The paper's numbers come from
studies/reference/paper_numbers.csv (each with the sentence of the paper it is read from); the
explanations of the differences from studies/report/notes.md (written by hand after a full run,
one `## <figure label>` section each). The report is written under a temporary name and renamed.
"""
import argparse
import csv
import datetime
import json
import math
import os
import platform
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(v, digits=3):
    try:
        x = float(v)
    except (TypeError, ValueError):
        return str(v)
    if math.isnan(x):
        return "n/a"
    if x != 0 and (abs(x) < 1e-2 or abs(x) >= 1e4):
        return f"{x:.{digits}g}"
    return f"{x:.{digits}g}"


def notes(path):
    """`## label` sections of the hand-written notes."""
    out, cur = {}, None
    if not os.path.exists(path):
        return out
    for line in open(path, encoding="utf-8"):
        if line.startswith("## "):
            cur = line[3:].strip()
            out[cur] = []
        elif cur is not None:
            out[cur].append(line.rstrip("\n"))
    return {k: "\n".join(v).strip() for k, v in out.items()}


def nearest(rows, q, up=True):
    """Row of measure.csv on the increasing (or decreasing) branch nearest q*."""
    sel = [r for r in rows if (int(float(r["direction"])) > 0) == up] or rows
    return min(sel, key=lambda r: abs(float(r["q_star"]) - q))


def measured(out, manifest):
    """fluidize's numbers, keyed like paper_numbers.csv's `quantity` column."""
    m = {}
    cyc = manifest.get("cycle")
    if cyc:
        rows = read_csv(os.path.join(cyc, "measure", "measure.csv"))
        mj = os.path.join(cyc, "measure", "measure.json")
        info = json.load(open(mj)) if os.path.exists(mj) else {}
        if rows:
            first, exp = rows[0], nearest(rows, 0.00095)
            m["porosity_expansion"] = "{:.3f} -> {:.3f} (bulk, q* {:.2e} -> {:.2e}); above the inlet {:.3f} -> {:.3f}".format(
                float(first["porosity_laguerre_bulk"]), float(exp["porosity_laguerre_bulk"]), float(first["q_star"]),
                float(exp["q_star"]), float(first["porosity_laguerre"]), float(exp["porosity_laguerre"]))
            last = rows[-1]
            m["porosity_after_cycle"] = "{:.3f} (Laguerre, band above the inlet, q* = {:g})".format(
                float(last["porosity_laguerre"]), float(last["q_star"]))
            ch = nearest(rows, 0.00145)
            m["bubble_porosity"] = "{:.2f} at y/H = {:.2f} (column peak, q* = {:.2e})".format(
                float(ch["column_peak_porosity_volume"]), float(ch["column_peak_height_m"]) / float(ch["height_m"]),
                float(ch["q_star"]))
        for k, key in (("cavity_onset_q_star", "cavity_q_star_a0.1"), ("chimney_q_star", "chimney_q_star_a0.1")):
            if info.get(k) is not None:
                m[key] = info[k]
    fig = os.path.join(out, "figures")
    rows = read_csv(os.path.join(fig, "pressure_inc_dec.csv"))
    if rows:
        up = []
        for r in rows:
            if int(float(r["direction"])) >= 0:
                up.append(r)
            else:
                break
        pk = max(up, key=lambda r: float(r["p_star"]))
        m["peak_p_star_a0.1"] = float(pk["p_star"])
        m["peak_q_star_a0.1"] = float(pk["q_star"])
        for reg, key in ((1, "cavity_q_star_a0.1"), (2, "chimney_q_star_a0.1")):
            q = [float(r["q_star"]) for r in up if int(float(r["regime"])) >= reg]
            m.setdefault(key, q[0] if q else float("nan"))
        # decreasing branch below the increasing one at the same q*
        inc = {round(float(r["q_star"]), 12): float(r["p_star"]) for r in up}
        down = [r for r in rows if int(float(r["direction"])) < 0]
        pairs = [(float(r["p_star"]), inc[round(float(r["q_star"]), 12)]) for r in down
                 if round(float(r["q_star"]), 12) in inc]
        if pairs:
            m["decreasing_below_increasing"] = sum(1 for d, u in pairs if d < u) / len(pairs)
        plat = [r for r in up if float(r["q_star"]) >= 1.6e-3]
        if plat:
            v = [float(r["p_star"]) for r in plat]
            e = [float(r["p_star_err"]) for r in plat]
            mean = sum(v) / len(v)
            spread = math.sqrt(sum((x - mean) ** 2 for x in v) / max(1, len(v) - 1) / len(v))
            within = math.sqrt(sum(x * x for x in e)) / len(v)
            m["plateau_p_star_a0.1"] = mean
            m["plateau_p_star_a0.1_err"] = math.sqrt(spread ** 2 + within ** 2)
    for r in read_csv(os.path.join(fig, "sensitivity_curves.csv")):
        m.setdefault("sensitivity_peaks", []).append(r)
    for r in read_csv(os.path.join(fig, "dimensionless_aperture_curves.csv")):
        m.setdefault("aperture_rows", []).append(r)
    for r in read_csv(os.path.join(fig, "DEM_diagram.csv")):
        m.setdefault("diagram_rows", []).append(r)
    if "sensitivity_peaks" in m:
        pk = [float(r["peak_p_star"]) for r in m["sensitivity_peaks"]]
        P = [float(r["peak_p_inlet_Pa"]) for r in m["sensitivity_peaks"]]
        m["sensitivity_peak_p_star_range"] = f"{min(pk):.3f} - {max(pk):.3f}"
        m["sensitivity_peak_P_range"] = f"{min(P):.0f} - {max(P):.0f} Pa"
    if "aperture_rows" in m:
        wide = [r for r in m["aperture_rows"] if float(r["a_star"]) >= 0.8]
        if wide:
            m["wide_plateau_p_star"] = ", ".join(f"a*={float(r['a_star']):.1f}: {num(r['plateau_p_star'])}"
                                                 f" ± {num(r['plateau_p_star_err'], 2)}" for r in wide)
    if "diagram_rows" in m:
        rows = [r for r in m["diagram_rows"] if r["chimney_q_star"] not in ("", "nan")]
        rows = [r for r in rows if not math.isnan(float(r["chimney_q_star"]))]
        if rows:
            best = max(rows, key=lambda r: float(r["chimney_q_star"]))
            m["diagram_max_chimney"] = f"a* = {float(best['a_star']):.2f}, q* = {float(best['chimney_q_star']):.3g}"
    return m


def git_commit():
    try:
        return subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def study_cost(out):
    """Runs, their wall time and simulated time from the runs' summaries."""
    runs, wall, sim = 0, 0.0, 0.0
    d = os.path.join(out, "runs")
    for name in sorted(os.listdir(d)) if os.path.isdir(d) else []:
        p = os.path.join(d, name, "summary.json")
        if os.path.exists(p):
            s = json.load(open(p))
            runs += 1
            wall += s.get("wall_time_s", 0.0)
            sim += s.get("sim_time_s", 0.0)
    return runs, wall, sim


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--manifest", default="{}", help="JSON: the sweeps' runs, the cycle run, the wide run")
    ap.add_argument("--notes", default=os.path.join(HERE, "notes.md"))
    ap.add_argument("--paper", default=os.path.join(ROOT, "studies", "reference", "paper_numbers.csv"))
    a = ap.parse_args()
    paper = read_csv(a.paper)
    manifest = json.loads(a.manifest)
    m = measured(a.out, manifest)
    nt = notes(a.notes)
    runs, wall, sim = study_cost(a.out)
    lines = ["# fluidize against Montellà, Toraldo, Chareyre & Sibille (2016)", ""]
    lines.append(f"Generated {datetime.datetime.utcnow():%Y-%m-%d %H:%M} UTC by `studies/report/make_report.py` "
                 f"(commit {git_commit()}, {platform.node()}, {os.cpu_count()} cores). {runs} runs, "
                 f"{wall / 60:.1f} min of run wall time summed over the runs, {sim:.1f} s simulated.")
    lines.append("")
    lines.append("## The paper's numbers beside fluidize's")
    lines.append("")
    lines.append("| figure | quantity | paper | fluidize | source in the paper |")
    lines.append("| --- | --- | --- | --- | --- |")
    for r in paper:
        q = r["quantity"]
        v = m.get(q, "not measured")
        if q + "_err" in m:
            v = f"{num(v)} ± {num(m[q + '_err'], 2)}"
        elif not isinstance(v, str):
            v = num(v)
        lines.append(f"| `{r['figure']}` | {r['description']} | {r['paper']} | {v} | {r['source']} |")
    lines.append("")
    figdir = os.path.join(a.out, "figures")
    figs = sorted(f for f in os.listdir(figdir) if f.endswith(".png")) if os.path.isdir(figdir) else []
    for f in figs:
        label = f[:-4]
        lines.append(f"## `{label}`")
        lines.append("")
        lines.append(f"![{label}](../figures/{f})")
        lines.append("")
        if label in nt:
            lines.append(nt[label])
            lines.append("")
    tmp = os.path.join(a.out, "report", "REPORT.md.tmp")
    os.makedirs(os.path.dirname(tmp), exist_ok=True)
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, os.path.join(a.out, "report", "REPORT.md"))


if __name__ == "__main__":
    main()
