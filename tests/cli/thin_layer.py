#!/usr/bin/python3
"""A layer one sphere thick in `fluidize permeability` (issue 16): 4 coplanar spheres have all
their pores at one height, so the bulk fit p(y) over 0.2 H < y < 0.7 H has no slope. It used to
print K_bulk = 0; now K_bulk and height_equivalent_m are null with a note (text: "K_bulk: none"),
K = q H / dp is still given, and --band-check (which needs the bulk K) is refused with exit 2
naming the file, writing nothing.
Usage: thin_layer.py FLUIDIZE_BIN WORK_DIR
"""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import check, fails, fresh_dir  # noqa: E402

fb, work = sys.argv[1:3]
fresh_dir(work)


pack = os.path.join(work, "coplanar.csv")
with open(pack, "w") as f:
    f.write("# fluidize packing v1 period_x=0.1 period_z=0.1\nx,y,z,radius\n")
    for x, z in ((0.025, 0.025), (0.075, 0.025), (0.025, 0.075), (0.075, 0.075)):
        f.write("%g,0.01,%g,0.01\n" % (x, z))
r = subprocess.run([fb, "permeability", pack, "--json"], capture_output=True, text=True)
check(r.returncode == 0, "coplanar spheres: exit 0 (%s)" % r.stderr.strip()[-200:])
j = json.loads(r.stdout) if r.returncode == 0 else {}
check(j.get("K_bulk", 0) is None and j.get("height_equivalent_m", 0) is None,
      "K_bulk and height_equivalent_m are null, not 0: %s %s" % (j.get("K_bulk", "?"), j.get("height_equivalent_m", "?")))
check("one height" in j.get("K_bulk_note", ""), "the note says why: " + j.get("K_bulk_note", "(none)"))
check(isinstance(j.get("K"), float) and j["K"] > 0, "K = q H / dp is given: %s" % j.get("K"))
r = subprocess.run([fb, "permeability", pack], capture_output=True, text=True)
check(r.returncode == 0 and "K_bulk: none" in r.stdout, "the text output says K_bulk: none")
csv = os.path.join(work, "band.csv")
r = subprocess.run([fb, "permeability", pack, "--band-check", csv], capture_output=True, text=True)
check(r.returncode == 2 and pack in r.stderr and "K_bulk" in r.stderr and not os.path.exists(csv),
      "--band-check without a bulk K: exit 2 naming the file, no CSV: " + r.stderr.strip())
# a layer two spheres thick has its bulk fit
with open(pack, "w") as f:
    f.write("# fluidize packing v1 period_x=0.04 period_z=0.04\nx,y,z,radius\n")
    for i in range(4):
        for k in range(4):
            for layer in range(4):
                shift = 5 * (layer % 2)  # mm: every other layer in the hollows of the one below
                f.write("%g,%g,%g,0.0049\n" % (((5 + 10 * i + shift) % 40) / 1000, 0.005 + 0.0085 * layer,
                                                ((5 + 10 * k + shift) % 40) / 1000))
r = subprocess.run([fb, "permeability", pack, "--json"], capture_output=True, text=True)
j = json.loads(r.stdout) if r.returncode == 0 else {}
check(isinstance(j.get("K_bulk"), float) and j["K_bulk"] > 0 and "K_bulk_note" not in j,
      "4 layers of spheres: a bulk fit, K_bulk = %s (%s)" % (j.get("K_bulk"), r.stderr.strip()[-200:]))
sys.exit(1 if fails else 0)
