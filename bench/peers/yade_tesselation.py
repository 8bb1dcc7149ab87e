# YADE 2023.02a TesselationWrapper on a fluidize v1 packing: per-sphere power (Laguerre) cell
# volumes and their cost.
#
#   yade -n -j1 -x bench/peers/yade_tesselation.py PACKING.csv MODE [REPEAT] [OUT.csv|-] [BAND]
#     MODE  plain    : the spheres as they are (TesselationWrapper is not periodic: its six
#                      bounding "planes" are huge spheres on the packing's bounding box); timed
#           periodic : the spheres plus their periodic images within BAND mean diameters of the
#                      x and z faces (default 3), so the cells of the original spheres are those
#                      of the periodic layer; only the originals' volumes are written
#     REPEAT   timed repeats (default 3); OUT.csv: x,y,z,radius,volume of the original spheres
# Prints one JSON line: spheres inserted, triangulate_s and volumes_s (minimum over the repeats:
# TW.triangulate(), then TW.computeVolumes(), which builds the tesselation and adds the bounding
# planes), total volume of the originals' cells.
# The bottom and top bounding planes are on the packing's bounding box: y = min(y - r) and
# y = max(y + r) (fluidize: y = 0 and y = max(y + r)).
import sys, os, json, time
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import peerlib as pl

args = sys.argv[1:]
if len(args) < 2 or args[1] not in ("plain", "periodic"):
    print("usage: yade -n -j1 -x yade_tesselation.py PACKING.csv plain|periodic [REPEAT] [OUT.csv|-] [BAND]")
    sys.exit(2)
path, mode = args[0], args[1]
repeat = int(args[2]) if len(args) > 2 else 3
out = args[3] if len(args) > 3 and args[3] != "-" else None
band_d = float(args[4]) if len(args) > 4 else 3.0
lx, lz, rows = pl.read_packing(path)
N = len(rows)
D = 2 * sum(r[3] for r in rows) / N
band = band_d * D

from yade import utils
ids = []
for (x, y, z, r) in rows:
    ids.append(O.bodies.append(sphere((x, y, z), r, fixed=True)))
ghosts = 0
if mode == "periodic":
    for (x, y, z, r) in rows:
        for sx in (-1, 0, 1):
            for sz in (-1, 0, 1):
                if sx == 0 and sz == 0:
                    continue
                gx, gz = x + sx * lx, z + sz * lz
                if -band <= gx < lx + band and -band <= gz < lz + band:
                    O.bodies.append(sphere((gx, y, gz), r, fixed=True))
                    ghosts += 1

best_tri, best_vol = float("inf"), float("inf")
vols = None
for k in range(repeat):
    TW = TesselationWrapper()
    t0 = time.perf_counter()
    TW.triangulate()
    t1 = time.perf_counter()
    TW.computeVolumes()
    t2 = time.perf_counter()
    best_tri = min(best_tri, t1 - t0)
    best_vol = min(best_vol, t2 - t1)
    if vols is None:
        vols = [TW.volume(i) for i in ids]
total = sum(vols)
if out:
    with open(out + ".tmp", "w") as f:
        f.write("x,y,z,radius,volume\n")
        for (x, y, z, r), v in zip(rows, vols):
            f.write("%.17g,%.17g,%.17g,%.17g,%.17g\n" % (x, y, z, r, v))
    os.replace(out + ".tmp", out)
print(json.dumps({"mode": mode, "spheres": N, "ghosts": ghosts, "repeat": repeat,
                  "triangulate_s": best_tri, "volumes_s": best_vol, "total_s": best_tri + best_vol,
                  "volume_sum": total, "bottom": min(y - r for (x, y, z, r) in rows),
                  "top": max(y + r for (x, y, z, r) in rows)}))
