#!/usr/bin/python3
"""bench/scale/tile.py makes an exact periodic copy (issue 14's large layers): tiling the periodic
smoke packing 2 x 2 must give 4 N spheres in periods (2 l, 2 s) that fluidize's packing validation
accepts, the same porosity and largest overlap, exactly 4 times the pore cells, and the same
permeability (the periodic triangulation of a tiled periodic packing is the source's tiled, so K,
an intensive quantity, must agree to rounding: tolerance 1e-9 relative). A walled source and NX
out of 1..50 are refused with exit 2 and nothing written.
usage: scale_tile.py FLUIDIZE_BIN SOURCE_DIR WORK_DIR"""
import json, os, shutil, subprocess, sys

fbin, src, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
tile = os.path.join(src, "bench", "scale", "tile.py")
base = os.path.join(src, "studies", "inject", "smoke_packing.csv")
out = os.path.join(work, "tiled.csv")
bad = 0


def check(ok, msg):
    global bad
    print(("ok   " if ok else "FAIL ") + msg)
    bad += 0 if ok else 1


t = json.loads(subprocess.run([tile, base, "2", "2", out], capture_output=True, text=True, check=True).stdout)
t1 = json.loads(subprocess.run([tile, base, "1", "1", os.path.join(work, "same.csv")], capture_output=True, text=True,
                               check=True).stdout)
check(t["N"] == 4 * t1["N"], "N = %d = 4 x %d" % (t["N"], t1["N"]))
check(abs(t["period_x"] - 2 * t1["period_x"]) < 1e-15 and abs(t["period_z"] - 2 * t1["period_z"]) < 1e-15, "periods doubled")
check(abs(t["porosity_box"] - t1["porosity_box"]) < 1e-12, "porosity %.15g = source %.15g (1e-12)" % (t["porosity_box"], t1["porosity_box"]))
check(abs(t["max_overlap_over_radius"] - t1["max_overlap_over_radius"]) < 1e-12,
      "largest overlap / radius %.6g = source %.6g (1e-12)" % (t["max_overlap_over_radius"], t1["max_overlap_over_radius"]))
k0 = json.loads(subprocess.run([fbin, "permeability", base, "--json"], capture_output=True, text=True, check=True).stdout)
k1 = json.loads(subprocess.run([fbin, "permeability", out, "--json"], capture_output=True, text=True, check=True).stdout)
check(k1["spheres"] == t["N"], "fluidize reads the tiled file (%d spheres)" % k1["spheres"])
check(k1["cells"] == 4 * k0["cells"], "pore cells %d = 4 x %d" % (k1["cells"], k0["cells"]))
rel = abs(k1["K"] - k0["K"]) / k0["K"]
check(rel < 1e-9, "K tiled %.12g = K source %.12g: |dK|/K = %.2e < 1e-9" % (k1["K"], k0["K"], rel))
walled = os.path.join(work, "walled.csv")
with open(base) as f, open(walled, "w") as g:
    g.write(f.readline().rstrip("\n") + " walls=x\n")
    g.write(f.read())
for args, what in (([walled, "2", "2"], "walled source"), ([base, "0", "2"], "NX = 0"), ([base, "2", "51"], "NZ = 51")):
    dest = os.path.join(work, "refused.csv")
    p = subprocess.run([tile] + args + [dest], capture_output=True, text=True)
    check(p.returncode == 2 and not os.path.exists(dest) and "tile.py:" in p.stderr,
          "%s refused with exit 2, nothing written (%s)" % (what, p.stderr.strip()[:120]))
sys.exit(1 if bad else 0)
