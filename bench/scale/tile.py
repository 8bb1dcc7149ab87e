#!/usr/bin/python3
"""Tile a periodic fluidize packing NX x NZ times in x and z (bench/scale: the large layers of the
cost-against-size benchmark).

usage: bench/scale/tile.py PACKING.csv NX NZ OUT.csv

Every sphere (x, y, z, r) of a packing periodic in x and z with periods (l, s) is copied to
(x + i l, y, z + k s, r), i < NX, k < NZ, and the new periods are (NX l, NZ s). Because the
source is periodic, the copy is exact: every sphere has the same neighbours at the same distances
as in the source (the source's period is more than twice the largest diameter, which
`fluidize`'s packing validation requires), so the height, the porosity, the coordination and the
largest overlap are the source's. The largest overlap over the smaller radius is recomputed on
the tiled spheres (cell lists, periodic wrap) and printed with the counts; the tool refuses a
walled source (`walls=` in the header), a source whose spheres overlap by more than the packing
validation's bound (5 % of the smaller radius, io/packing_file.hpp kMaxOverlap), and NX or NZ
outside 1..50. The file is written atomically (temporary + rename), 17 significant digits.
Prints one JSON line (N, periods, porosity of the whole box below the highest sphere top,
max_overlap_over_radius) on stdout.
"""
import json
import math
import os
import sys

MAX_OVERLAP = 0.05  # io/packing_file.hpp kMaxOverlap


def fail(msg):
    print("tile.py: " + msg, file=sys.stderr)
    sys.exit(2)


def read(path):
    try:
        f = open(path)
    except OSError as e:
        fail("PACKING = %s: %s" % (path, e.strerror))
    with f:
        head = f.readline()
        if not head.startswith("# fluidize packing v1"):
            fail("PACKING = %s: first line %r is not '# fluidize packing v1 ...'" % (path, head.strip()[:60]))
        kv = dict(t.split("=", 1) for t in head.split()[4:] if "=" in t)
        if "walls" in kv:
            fail("PACKING = %s: walls=%s: only a packing periodic in x and z can be tiled" % (path, kv["walls"]))
        try:
            lx, lz = float(kv["period_x"]), float(kv["period_z"])
        except (KeyError, ValueError):
            fail("PACKING = %s: the header must give period_x= and period_z=" % path)
        comments, rows = [], []
        for line in f:
            if line.startswith("#"):
                comments.append(line.rstrip("\n"))
            elif line.startswith("x,"):
                continue
            elif line.strip():
                rows.append(tuple(float(v) for v in line.split(",")))
    if not rows:
        fail("PACKING = %s: no sphere rows" % path)
    return lx, lz, comments, rows


def max_overlap(rows, lx, lz):
    """Largest (r_i + r_j - d_ij) / min(r_i, r_j) over all pairs, periodic in x and z."""
    rmax = max(r for (_, _, _, r) in rows)
    cell = 2.0 * rmax
    nx, nz = max(1, int(lx / cell)), max(1, int(lz / cell))
    grid = {}
    for i, (x, y, z, r) in enumerate(rows):
        key = (min(int(x / lx * nx), nx - 1), int(y / cell), min(int(z / lz * nz), nz - 1))
        grid.setdefault(key, []).append(i)
    worst = -math.inf
    for (cx, cy, cz), members in grid.items():
        seen = set()
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    key = ((cx + dx) % nx, cy + dy, (cz + dz) % nz)
                    if key in seen or key not in grid:
                        continue
                    seen.add(key)
                    for i in members:
                        xi, yi, zi, ri = rows[i]
                        for j in grid[key]:
                            if j <= i:
                                continue
                            xj, yj, zj, rj = rows[j]
                            ddx = xj - xi
                            ddx -= lx * math.floor(ddx / lx + 0.5)
                            ddz = zj - zi
                            ddz -= lz * math.floor(ddz / lz + 0.5)
                            d = math.sqrt(ddx * ddx + (yj - yi) ** 2 + ddz * ddz)
                            worst = max(worst, (ri + rj - d) / min(ri, rj))
    return worst


def main():
    args = sys.argv[1:]
    if any(a in ("-h", "--help") for a in args):
        print(__doc__)
        return 0
    if len(args) != 4:
        fail("usage: tile.py PACKING.csv NX NZ OUT.csv (--help for more)")
    src, snx, snz, out = args
    try:
        nx, nz = int(snx), int(snz)
    except ValueError:
        fail("NX = %s, NZ = %s: must be whole numbers in 1..50" % (snx, snz))
    if not (1 <= nx <= 50 and 1 <= nz <= 50):
        fail("NX = %d, NZ = %d: must be in 1..50" % (nx, nz))
    lx, lz, comments, rows = read(src)
    tiled = [(x + i * lx, y, z + k * lz, r) for k in range(nz) for i in range(nx) for (x, y, z, r) in rows]
    LX, LZ = nx * lx, nz * lz
    ov = max_overlap(tiled, LX, LZ)
    if ov > MAX_OVERLAP:
        fail("PACKING = %s: largest overlap %.3g of the smaller radius once tiled: above the packing "
             "validation's bound %g" % (src, ov, MAX_OVERLAP))
    top = max(y + r for (_, y, _, r) in tiled)
    vs = sum(4.0 / 3.0 * math.pi * r ** 3 for (_, _, _, r) in tiled)
    porosity = 1.0 - vs / (LX * LZ * top)
    tmp = out + ".tmp%d" % os.getpid()
    with open(tmp, "w") as f:
        f.write("# fluidize packing v1 period_x=%.17g period_z=%.17g\n" % (LX, LZ))
        f.write("# %s tiled %d x %d in x, z by bench/scale/tile.py (exact periodic copy); its comments:\n"
                % (os.path.basename(src), nx, nz))
        for c in comments:
            f.write("#   " + c.lstrip("# ") + "\n")
        f.write("x,y,z,radius\n")
        for (x, y, z, r) in tiled:
            f.write("%.17g,%.17g,%.17g,%.17g\n" % (x, y, z, r))
    os.replace(tmp, out)
    print(json.dumps({"source": os.path.abspath(src), "nx": nx, "nz": nz, "N": len(tiled),
                      "period_x": LX, "period_z": LZ, "top": top, "porosity_box": porosity,
                      "max_overlap_over_radius": ov}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
