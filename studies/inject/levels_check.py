#!/usr/bin/env python3
"""Numbers the issue-5 checks need, computed from `fluidize inject` results folders.

    /usr/bin/python3 studies/inject/levels_check.py DIR [DIR ...]
    /usr/bin/python3 studies/inject/levels_check.py --collapse REF_DIR DIR [DIR ...]

Per folder (levels.csv + summary.json): p*/q* of the first 8 levels (linearity), p*/q*_k with the
PFV's own K (column qk_pfv_star) against the analytic inlet slope, the peak of the increasing
branch, the plateau after the peak (levels with q* >= --plateau-from, default 1.6e-3: mean, min,
max, standard deviation, capped levels), the decreasing branch against the increasing one at the
same q*, and the porosity above the inlet at the start and the end.

--collapse: relative deviation of p* from REF_DIR's at the same q* and direction, level by level
(up to the peak, from the peak to --plateau-from, in the plateau, on the decreasing branch
below --plateau-from), and of the
plateau means.
"""
import argparse
import csv
import json
import os
import statistics as st


def load(d):
    with open(os.path.join(d, "levels.csv"), newline="") as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    with open(os.path.join(d, "summary.json")) as f:
        sm = json.load(f)
    return rows, sm


def branches(rows):
    up = [r for r in rows if r["direction"] > 0]
    down = [r for r in rows if r["direction"] < 0]
    return up, down


def key(q):
    return round(q / 5.7e-5)


def report(d, plateau_from):
    rows, sm = load(d)
    up, down = branches(rows)
    print(f"== {d}")
    print(f"   wall {sm['wall_time_s']:.0f} s, {sm['steps']} steps, sim {sm['sim_time_s']:.2f} s, "
          f"{sm['remeshes']} remeshes, split " +
          ", ".join(f"{k} {v:.0f}" for k, v in sm["time_split_s"].items()))
    low = up[:8]
    ratio = [r["p_star"] / r["q_star"] for r in low]
    print("   p*/q* first 8: " + ", ".join(f"{x:.0f}" for x in ratio) +
          f"  (spread {100 * (max(ratio) - min(ratio)) / max(ratio):.1f} %)")
    slope = [r["p_star"] / r["qk_pfv_star"] for r in low]
    a = sm["analytic_inlet_slope"]
    print("   p*/q*_k(PFV K) first 8: " + ", ".join(f"{x:.3f}" for x in slope) +
          f"  analytic {a:.3f}  (max dev {100 * max(abs(s / a - 1) for s in slope):.1f} %)")
    ipk = max(range(len(up)), key=lambda i: up[i]["p_star"])
    pk = up[ipk]
    print(f"   peak p* = {pk['p_star']:.3f} at q* = {pk['q_star']:.4e} (level {ipk + 1} of {len(up)} up)"
          f"; p*/q* there {pk['p_star'] / pk['q_star']:.0f}")
    after = up[ipk + 1:ipk + 4]
    if after:
        print("   next levels: " + ", ".join(f"{r['q_star']:.3e}:{r['p_star']:.3f}" for r in after))
    plat = [r for r in up if r["q_star"] >= plateau_from - 1e-9]
    if plat:
        ps = [r["p_star"] for r in plat]
        capped = sum(1 for r in plat if r["steady"] == 0)
        sd = st.pstdev(ps) if len(ps) > 1 else 0.0
        print(f"   plateau up (q* >= {plateau_from:g}, {len(ps)} levels, {capped} capped): mean {st.mean(ps):.3f}"
              f" min {min(ps):.3f} max {max(ps):.3f} sd {sd:.3f}; within-level std mean "
              f"{st.mean(r['p_star_std'] for r in plat):.3f}")
    if down:
        upk = {key(r["q_star"]): r for r in up}
        pairs = [(r, upk[key(r["q_star"])]) for r in down if key(r["q_star"]) in upk]
        below = [r for r, u in pairs if r["p_star"] < u["p_star"]]
        above = [(r["q_star"], r["p_star"], u["p_star"]) for r, u in pairs if r["p_star"] >= u["p_star"]]
        print(f"   decreasing below increasing at {len(below)} of {len(pairs)} shared q*; exceptions: " +
              ", ".join(f"{q:.3e} ({pd:.3f} vs {pu:.3f})" for q, pd, pu in above))
        pdown = [r for r in down if r["q_star"] >= plateau_from - 1e-9]
        if pdown:
            ps = [r["p_star"] for r in pdown]
            print(f"   plateau down (q* >= {plateau_from:g}, {len(ps)} levels): mean {st.mean(ps):.3f} "
                  f"min {min(ps):.3f} max {max(ps):.3f}")
    print(f"   porosity above inlet: start {sm['initial_porosity_volume']:.3f} (first level {up[0]['porosity_volume']:.3f}),"
          f" end {sm['final_porosity_volume']:.3f} (last level {rows[-1]['porosity_volume']:.3f})")


def collapse(ref, dirs, plateau_from):
    rr, _ = load(ref)
    rup, rdown = branches(rr)
    ipk = max(range(len(rup)), key=lambda i: rup[i]["p_star"])
    qpk = rup[ipk]["q_star"]
    rmap = {(key(r["q_star"]), r["direction"] > 0): r for r in rr}
    print(f"== collapse against {ref} (its peak at q* = {qpk:.4e})")
    for d in dirs:
        rows, sm = load(d)
        groups = {"up to ref peak": [], "up, peak to plateau": [], "plateau up": [], "plateau down": [],
                  "down below plateau": []}
        for r in rows:
            k = (key(r["q_star"]), r["direction"] > 0)
            if k not in rmap or r["q_star"] == 0:
                continue
            dev = r["p_star"] / rmap[k]["p_star"] - 1
            if r["direction"] > 0 and r["q_star"] <= qpk + 1e-12:
                groups["up to ref peak"].append(dev)
            elif r["q_star"] >= plateau_from - 1e-9:
                groups["plateau up" if r["direction"] > 0 else "plateau down"].append(dev)
            elif r["direction"] < 0:
                groups["down below plateau"].append(dev)
            else:
                groups["up, peak to plateau"].append(dev)
        print(f"   {d} (mu = {sm['viscosity_Pa_s']:g}):")
        for g, v in groups.items():
            if v:
                n10 = sum(1 for x in v if abs(x) <= 0.10)
                print(f"      {g}: max |dev| {100 * max(abs(x) for x in v):.1f} %, "
                      f"{n10} of {len(v)} levels within 10 %")
        for direction, name in ((True, "up"), (False, "down")):
            a = [r["p_star"] for r in rows if (r["direction"] > 0) == direction and r["q_star"] >= plateau_from - 1e-9]
            b = [r["p_star"] for r in rr if (r["direction"] > 0) == direction and r["q_star"] >= plateau_from - 1e-9]
            if a and b:
                print(f"      plateau {name} mean {st.mean(a):.3f} vs ref {st.mean(b):.3f}: "
                      f"{100 * (st.mean(a) / st.mean(b) - 1):+.1f} %")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--collapse", action="store_true", help="first DIR is the reference")
    ap.add_argument("--plateau-from", type=float, default=1.6e-3)
    a = ap.parse_args()
    if a.collapse:
        collapse(a.dirs[0], a.dirs[1:], a.plateau_from)
    else:
        for d in a.dirs:
            report(d, a.plateau_from)


if __name__ == "__main__":
    main()
