#!/usr/bin/python3
"""CLI test of `fluidize deposit` on the smoke scenario: outputs exist and are consistent, the VTK
files are read back by VTK's own XMLPolyDataReader, bad input stops with exit status 2 before any
output. usage: check_deposit_cli.py FLUIDIZE_BIN SOURCE_DIR WORK_DIR"""
import json, os, re, shutil, subprocess, sys
import xml.etree.ElementTree as ET

import vtk

fb, src, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
fails = []


def check(cond, msg):
    if not cond:
        fails.append(msg)
        print("FAIL:", msg, file=sys.stderr)


smoke = open(os.path.join(src, "studies/deposit/smoke.toml")).read()
scen = os.path.join(work, "smoke.toml")
open(scen, "w").write(smoke)
out = os.path.join(work, "out")
# the snapshot interval of the smoke scenario replaced on the command line
r = subprocess.run([fb, "deposit", scen, "--out", out, "--quiet", "--json", "--set", "deposit.vtk_interval=1000"],
                   capture_output=True, text=True)
check(r.returncode == 0, "deposit exit status 0, got %d: %s" % (r.returncode, r.stderr))
summary = json.loads(r.stdout)
check(summary == json.load(open(os.path.join(out, "summary.json"))), "--json prints summary.json")
N = summary["N"]
rec = summary.get("scenario", {})
check(rec.get("files") == [scen] and rec.get("set") == ["deposit.vtk_interval=1000"],
      "summary.json records the scenario file and the --set: %s %s" % (rec.get("files"), rec.get("set")))
check(rec.get("values", {}).get("deposit.vtk_interval") == 1000 and rec["values"].get("particles.count") == 400,
      "summary.json records the merged values")
check(N == 400, "N = particles.count = 400")
check(summary["converged"], "smoke deposition converged")
check(0.35 < summary["porosity_volume"] < 0.39, "porosity_volume %.4f in [0.35, 0.39]" % summary["porosity_volume"])
for k in ("H", "coordination", "steps", "wall_time_s"):
    check(k in summary, "summary.json has " + k)
lines = open(os.path.join(out, "packing.csv")).read().splitlines()
check(lines[0].startswith("# fluidize packing v1 period_x="), "packing header line")
check(lines[1] == "x,y,z,radius", "packing column line")
check(len(lines) == N + 2, "one packing row per sphere")
series = open(os.path.join(out, "series.csv")).read().splitlines()
check(series[0].startswith("phase,step,time_s,kinetic_energy_J"), "series header")
check(len(series) > 3, "series has rows")

pvd = ET.parse(os.path.join(out, "vtk", "deposit.pvd")).getroot()
files = [d.get("file") for d in pvd.iter("DataSet")]
check(len(files) >= 2, "pvd lists the snapshots (%d)" % len(files))
for f in files:
    rd = vtk.vtkXMLPolyDataReader()
    rd.SetFileName(os.path.join(out, "vtk", f))
    rd.Update()
    pd = rd.GetOutput()
    check(pd.GetNumberOfPoints() == N, "%s: %d points, expected %d" % (f, pd.GetNumberOfPoints(), N))
    for name, comps in (("radius_m", 1), ("velocity_m_per_s", 3), ("force_N", 3), ("coordination", 1)):
        a = pd.GetPointData().GetArray(name)
        check(a is not None and a.GetNumberOfComponents() == comps and a.GetNumberOfTuples() == N,
              "%s: point array %s with %d components" % (f, name, comps))
last = vtk.vtkXMLPolyDataReader()
last.SetFileName(os.path.join(out, "vtk", files[-1]))
last.Update()
rad = last.GetOutput().GetPointData().GetArray("radius_m")
check(abs(rad.GetValue(0) - 0.0083) < 0.0083 * 0.03, "radius values read back near D/2")

# Bad input: unknown key, out-of-range value -> exit 2, message names file and key, no output.
for body, key in (("[deposit]\nfrictoin_deg = 3.0\n", "deposit.frictoin_deg"),
                  ("[contact]\nfriction_deg = 95.0\n", "contact.friction_deg"),
                  ("[particles]\ncount = \"many\"\n", "particles.count")):
    bad = os.path.join(work, "bad.toml")
    open(bad, "w").write(body)
    bad_out = os.path.join(work, "bad_out")
    r = subprocess.run([fb, "deposit", bad, "--out", bad_out], capture_output=True, text=True)
    check(r.returncode == 2, "bad %s: exit status 2, got %d" % (key, r.returncode))
    check("bad.toml" in r.stderr and key in r.stderr, "bad %s: message names file and key: %s" % (key, r.stderr.strip()))
    check(not os.path.exists(bad_out), "bad %s: nothing written" % key)
r = subprocess.run([fb, "deposit", "--help-scenario"], capture_output=True, text=True)
check(r.returncode == 0 and "deposit.friction_deg" in r.stdout, "--help-scenario lists the keys")
listed = {line.split("`")[1] for line in r.stdout.splitlines() if line.startswith("| `")}
check(listed and set(rec.get("values", {})) == listed, "summary.json values hold every key of --help-scenario (%d)" % len(listed))
print("check_deposit_cli: %d failure(s)" % len(fails))
sys.exit(1 if fails else 0)
