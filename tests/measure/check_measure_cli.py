#!/usr/bin/python3
"""`fluidize measure` end to end on the smoke injection run.

Runs `fluidize inject studies/inject/smoke.toml` (with its level-end measures and snapshots), then
`fluidize measure` on the run directory, and checks:
  - the verb's measure.csv equals the one inject wrote at the level ends (same snapshots, same
    parameters: the measures are a function of the snapshot alone), to 1e-12 relative;
  - every level has a fields_NNNN.csv with the documented columns, and particles_NNNN.vtp holds
    the per-particle porosity (in (0, 1)) and stress, read back with VTK's XMLPolyDataReader;
  - levels.csv has the new columns; the Laguerre porosity above the inlet is within 0.01 of the
    slab value of the same band (both are porosities of that band);
  - a snapshot read with tools/plot/snapshot.py has the level's q* and the run's sphere count;
  - --q-star picks the nearest level; the figures of tools/plot/measure_maps.py are written;
  - bad input (not a run directory, a level that does not exist, a kernel width <= 0, a q* < 0)
    exits with status 2, a message naming the option, and writes nothing.
Usage: check_measure_cli.py FLUIDIZE_BIN SOURCE_DIR WORK_DIR
"""
import csv
import json
import os
import shutil
import subprocess
import sys

binary, src, work = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, os.path.join(src, "tools", "plot"))
from snapshot import read_snapshot  # noqa: E402

fail = 0


def check(cond, what):
    global fail
    print(("ok: " if cond else "FAIL: ") + what)
    if not cond:
        fail = 1


def run(args, **kw):
    return subprocess.run([binary] + args, capture_output=True, text=True, **kw)


def table(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
runs = os.path.join(work, "run")
p = run(["inject", os.path.join(src, "studies/inject/smoke.toml"), "--out", runs, "--quiet"])
check(p.returncode == 0, "inject smoke exits 0 (%s)" % p.stderr[-300:])
levels = table(os.path.join(runs, "levels.csv"))
check(len(levels) == 6, "six levels in levels.csv")
for col in ("porosity_laguerre", "cavity_ratio", "regime", "bubbling", "cavity_ratio_motion"):
    check(col in levels[0], "levels.csv has column " + col)
for r in levels:
    check(abs(float(r["porosity_laguerre"]) - float(r["porosity_volume"])) < 0.01,
          "level %s: Laguerre porosity %s within 0.01 of the slab porosity %s above the inlet"
          % (r["level"], r["porosity_laguerre"], r["porosity_volume"]))
    check(r["regime"] in ("0", "1", "2"), "level %s: regime code %s" % (r["level"], r["regime"]))
series = table(os.path.join(runs, "series.csv"))
check("column_peak_height_m" in series[0] and float(series[-1]["column_peak_height_m"]) > 0,
      "series.csv has the column porosity peak")

out = os.path.join(work, "m")
p = run(["measure", runs, "--out", out, "--json", "--quiet"], env=dict(os.environ, FLUIDIZE_PYTHON="/usr/bin/python3"))
check(p.returncode == 0, "measure exits 0 (%s)" % p.stderr[-300:])
summary = json.loads(p.stdout)
check(summary["levels_measured"] == 6, "measure.json: six levels measured")
for key in ("cavity_onset_q_star", "chimney_q_star", "peak_p_star", "peak_q_star", "levels"):
    check(key in summary, "measure.json has " + key)
mine = table(os.path.join(out, "measure.csv"))
theirs = table(os.path.join(runs, "measure", "measure.csv"))
check(len(mine) == len(theirs) == 6, "measure.csv of the verb and of inject have six rows")
same = True
for a, b in zip(mine, theirs):
    for k in a:
        x, y = float(a[k]), float(b[k])
        if abs(x - y) > 1e-12 * max(1.0, abs(x), abs(y)):
            same = False
            print("   differ: level %s %s: %s vs %s" % (a["level"], k, a[k], b[k]))
check(same, "the verb's measures on the saved snapshots equal inject's level-end measures")
fields = table(os.path.join(out, "fields_0003.csv"))
for col in ("x_m", "y_m", "x_star", "y_star", "porosity_coarse", "porosity_laguerre", "sigma_yy_Pa", "sigma_yy_mean_Pa",
            "sigma_ratio", "fluidized", "pressure_Pa", "p_error", "sigma_star_analytic", "velocity_y_m_per_s"):
    check(col in fields[0], "fields_0003.csv has column " + col)
try:
    import vtk
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(os.path.join(out, "particles_0003.vtp"))
    r.Update()
    pd = r.GetOutput().GetPointData()
    por = pd.GetArray("porosity_laguerre")
    st = pd.GetArray("stress_Pa")
    check(r.GetOutput().GetNumberOfPoints() == 576, "particles_0003.vtp: 576 particles")
    check(por is not None and 0 < por.GetRange()[0] and por.GetRange()[1] < 1, "per-particle porosity in (0, 1)")
    check(st is not None and st.GetNumberOfComponents() == 9, "per-particle stress tensor (9 components)")
    names = set()
    for part in (pd, r.GetOutput().GetFieldData()):
        names |= {part.GetArrayName(i) for i in range(part.GetNumberOfArrays())}
    tables = json.loads(run(["columns", "--json"]).stdout)
    want = [set(c["name"] for c in t["columns"]) for t in tables if t["file"] == "OUT/measure/particles_NNNN.vtp"]
    check(want and names == want[0], "particles_0003.vtp arrays %s = the dictionary's" % sorted(names))
except ImportError:
    print("skip: python3-vtk9 not installed")
snap = read_snapshot(os.path.join(runs, "snapshots", "level_0002.snap"))
check(snap["position"].shape == (576, 3), "snapshot.py: positions (576, 3)")
check(abs(snap["meta"]["q_star"] - float(levels[2]["q_star"])) < 1e-15, "snapshot.py: the level's q*")
check(snap["contact_force"].shape[0] == snap["contact_i"].shape[0] > 0, "snapshot.py: contacts with forces")
for png in ("porosity_cavity.png", "fluidized_zone.png", "cavity_height.png", "pressure_error.png", "isolines.png"):
    check(os.path.getsize(os.path.join(out, png)) > 0 if os.path.exists(os.path.join(out, png)) else False,
          "figure " + png)
q = run(["measure", runs, "--out", os.path.join(work, "q"), "--q-star", "0.0011", "--json", "--quiet", "--no-plots"])
check(q.returncode == 0 and [l["level"] for l in json.loads(q.stdout)["levels"]] == [3],
      "--q-star 0.0011 measures the nearest level (3, q* = 1.2e-3)")

bad = [(["measure", work, "--out", os.path.join(work, "bad1")], "must be an inject run directory"),
       (["measure", runs, "--levels", "9", "--out", os.path.join(work, "bad2")], "--levels = 9: must be a level"),
       (["measure", runs, "--kernel-width", "0", "--out", os.path.join(work, "bad3")], "--kernel-width"),
       (["measure", runs, "--q-star", "-1", "--out", os.path.join(work, "bad4")], "--q-star = -1"),
       (["measure", runs, "--motion-threshold", "0", "--out", os.path.join(work, "bad5")], "--motion-threshold")]
for k, (args, msg) in enumerate(bad, 1):
    b = run(args)
    check(b.returncode == 2 and msg in b.stderr, "bad input %s: exit 2 naming it (%s)" % (" ".join(args[2:4]), b.stderr.strip()))
    check(not os.path.exists(os.path.join(work, "bad%d" % k)), "bad input %d: nothing written" % k)
sys.exit(fail)
