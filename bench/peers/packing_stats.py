#!/usr/bin/python3
"""Porosity and height of a fluidize v1 packing (exact sphere slices).

usage: packing_stats.py PACKING.csv   -> JSON on stdout
  porosity      : the issue-3 definition, the layer between y = D and y = top - D, where top is the
                  highest sphere surface
  porosity_bulk : the same between 2 D and top - 3 D (away from the wall layering and the rough top)
  H             : the height of a layer of bulk porosity holding all the solid, sum(V) / (A (1 - n_bulk))
"""
import sys, math, json, os
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peerlib import solid_between  # noqa: E402


def read(path):
    with open(path) as f:
        head = f.readline().split()
        kv = dict(t.split("=") for t in head if "=" in t)
        lx, lz = float(kv["period_x"]), float(kv["period_z"])
        rows = []
        for line in f:
            if line.startswith("#") or line.startswith("x,"):
                continue
            x, y, z, r = map(float, line.split(","))
            rows.append((x, y, z, r))
    return lx, lz, rows




def stats(path):
    lx, lz, rows = read(path)
    A = lx * lz
    D = 2.0 * sum(r[3] for r in rows) / len(rows)
    top = max(y + r for (_, y, _, r) in rows)
    vs = sum(4.0 / 3.0 * math.pi * r ** 3 for (_, _, _, r) in rows)
    n1 = 1.0 - solid_between(rows, D, top - D) / (A * (top - 2 * D))
    nb = 1.0 - solid_between(rows, 2 * D, top - 3 * D) / (A * (top - 5 * D))
    H = vs / (A * (1.0 - nb))
    return {"file": path, "N": len(rows), "D_mean": D, "period_x": lx, "period_z": lz,
            "top": top, "top_over_D": top / D, "porosity": n1, "porosity_bulk": nb,
            "H": H, "H_over_D": H / D}


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    print(json.dumps(stats(sys.argv[1])))
