#!/usr/bin/python3
"""Runs the demo stages that write VTK (studies/{deposit,permeability,inject}/demo, the
permeability one on its smoke packing: FLUIDIZE_SMOKE=1) into a temporary folder and reads every
.vtp, .vtu and .pvd they wrote with VTK's own readers (python3-vtk9), checking:
  - each file parses and has the documented arrays, names with their units where they have one;
  - counts: particles = the run's spheres (summary.json), network points = pores cells = pores of
    the same level, point/cell arrays one tuple per point/cell;
  - the pores' cell pressures equal the network's point pressures bit for bit (same solve, binary);
  - every .pvd entry names an existing file;
  - binary (appended) encoding by default, and ASCII on request gives the same values to 9 digits.
Usage: check_demo_vtk.py FLUIDIZE_BIN SOURCE_DIR WORK_DIR"""
import glob
import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import vtk_to_numpy

binary, src, work = sys.argv[1:4]
failures = []


def check(ok, what):
    print(("ok: " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)


def read(path):
    r = vtk.vtkXMLPolyDataReader() if path.endswith(".vtp") else vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    check(r.GetErrorCode() == 0, f"{os.path.basename(path)} parses")
    return r.GetOutput()


# The dictionary of output names (`fluidize columns --json`, io/columns.hpp): each VTK file must
# hold exactly the arrays its table lists (point, cell, line and field data together).
TABLES = json.loads(subprocess.run([binary, "columns", "--json"], capture_output=True, text=True, check=True).stdout)


def listed(file):
    hits = [t for t in TABLES if t["file"].startswith(file)]
    assert len(hits) == 1, f"{file}: {len(hits)} tables in fluidize columns"
    return {c["name"] for c in hits[0]["columns"]}


def all_names(data):
    """Every array name of a VTK data set: point, cell and field data."""
    out = set()
    for part in (data.GetPointData(), data.GetCellData(), data.GetFieldData()):
        out |= {part.GetArrayName(i) for i in range(part.GetNumberOfArrays())}
    return out


def arrays(data):
    return {data.GetArrayName(i): vtk_to_numpy(data.GetArray(i)) for i in range(data.GetNumberOfArrays())}


def run_stage(stage, extra_env=None):
    out = os.path.join(work, stage)
    env = dict(os.environ, FLUIDIZE_BIN=binary, **(extra_env or {}))
    r = subprocess.run([os.path.join(src, "studies", stage, "demo"), out], env=env, capture_output=True, text=True)
    check(r.returncode == 0, f"studies/{stage}/demo exits 0" + ("" if r.returncode == 0 else ": " + r.stderr[-2000:]))
    return out


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)

# --- deposit: vtk/deposit_*.vtp ------------------------------------------------------------------
dep = run_stage("deposit")
n_dep = json.load(open(os.path.join(dep, "summary.json")))["N"]
files = sorted(glob.glob(os.path.join(dep, "vtk", "deposit_*.vtp")))
check(len(files) > 0, f"deposit wrote {len(files)} snapshots")
for f in files[:1] + files[-1:]:
    d = read(f)
    pd = arrays(d.GetPointData())
    check(d.GetNumberOfPoints() == n_dep, f"{os.path.basename(f)}: {n_dep} particles")
    check(all_names(d) == listed("OUT/vtk/deposit_"), f"deposit arrays {sorted(all_names(d))} = the dictionary's")
    check(list(pd["id"]) == list(range(n_dep)), "ids 0..N-1")
    check(pd["spin_rad_per_s"].shape == (n_dep, 3) and pd["velocity_m_per_s"].shape == (n_dep, 3), "spin and velocity are vectors")

# --- permeability (smoke packing): pore_network.vtp + pores.vtu ---------------------------------
perm = run_stage("permeability", {"FLUIDIZE_SMOKE": "1"})
pj = json.load(open(os.path.join(perm, "permeability.json")))
net = read(os.path.join(perm, "vtk", "pore_network.vtp"))
pores = read(os.path.join(perm, "vtk", "pores.vtu"))
check(net.GetNumberOfPoints() == pj["cells"] == pores.GetNumberOfCells(),
      f"pores: {pj['cells']} in permeability.json = network points = tetrahedra")
check(set(arrays(net.GetPointData())) == {"pressure_Pa", "volume_m3", "fluid_volume_m3", "kind"}, "network point arrays")
check(all_names(net) == listed("OUT/network_"), f"network arrays {sorted(all_names(net))} = the dictionary's")
check(all_names(pores) == listed("OUT/pores_"), f"pores arrays {sorted(all_names(pores))} = the dictionary's")
check({"conductance_m3_per_Pa_s", "flux_m3_per_s"} <= set(arrays(net.GetCellData())), "network throat arrays")
cd = arrays(pores.GetCellData())
check(set(cd) == {"pressure_Pa", "volume_m3", "fluid_volume_m3", "kind", "pore_id"}, f"pores cell arrays {sorted(cd)}")
check(all(pores.GetCellType(i) == vtk.VTK_TETRA for i in range(pores.GetNumberOfCells())), "every cell a VTK_TETRA")
check((cd["pressure_Pa"] == arrays(net.GetPointData())["pressure_Pa"]).all(), "pores' pressures = network's, bit for bit")
# an interior pore's tetrahedron is the pore: its volume is the pore's (corners with the periodic
# shifts right); pores on a plane have the projected centre as a corner and are not compared
vol = vtk.vtkMeshQuality()
vol.SetInputData(pores)
vol.SetTetQualityMeasureToVolume()
vol.Update()
tet = vtk_to_numpy(vol.GetOutput().GetCellData().GetArray("Quality"))
inner = cd["kind"] == 0
rel = abs(abs(tet[inner]) - cd["volume_m3"][inner]) / cd["volume_m3"][inner]
check(inner.sum() > 0 and rel.max() < 1e-9,
      f"{inner.sum()} interior pores: |tetrahedron volume| = volume_m3 (max relative difference {rel.max():.2g} < 1e-9)")
raw = open(os.path.join(perm, "vtk", "pores.vtu"), "rb").read()  # raw binary: not parseable as XML
check(b'<AppendedData encoding="raw">' in raw and b'header_type="UInt64"' in raw, "binary appended by default")
ascii_dir = os.path.join(work, "perm_ascii")
data = os.path.join(src, "studies", "data", "yade_periodic_1000_dense.csv")
subprocess.run([binary, "permeability", data, "--vtk", ascii_dir, "--vtk-ascii"], check=True, capture_output=True)
pa = read(os.path.join(ascii_dir, "pores.vtu"))
pa_p = arrays(pa.GetCellData())["pressure_Pa"]
check(b"AppendedData" not in open(os.path.join(ascii_dir, "pores.vtu"), "rb").read(), "--vtk-ascii: no binary")
check(abs(pa_p - cd["pressure_Pa"]).max() <= 1e-8 * abs(cd["pressure_Pa"]).max(), "ASCII = binary to 9 digits")
check(os.path.getsize(os.path.join(ascii_dir, "pores.vtu")) > os.path.getsize(os.path.join(perm, "vtk", "pores.vtu")),
      f"binary {os.path.getsize(os.path.join(perm, 'vtk', 'pores.vtu'))} B < ASCII "
      f"{os.path.getsize(os.path.join(ascii_dir, 'pores.vtu'))} B")

# --- inject demo: particles_/network_/pores_NNNN + .pvd --------------------------------------------
inj = run_stage("inject")
sj = json.load(open(os.path.join(inj, "summary.json")))
n = sj["particles"]
times = {}
for pvd, pattern in (("particles.pvd", "particles_*.vtp"), ("network.pvd", "network_*.vtp"), ("pores.pvd", "pores_*.vtu")):
    entries = ET.parse(os.path.join(inj, pvd)).getroot().findall("./Collection/DataSet")
    on_disk = len(glob.glob(os.path.join(inj, pattern)))
    check(len(entries) == on_disk > 1, f"{pvd}: one entry per {pattern} file ({on_disk})")
    check(all(os.path.isfile(os.path.join(inj, e.get("file"))) for e in entries), f"{pvd}: every file exists")
    times[pvd] = [e.get("timestep") for e in entries]
check(times["particles.pvd"] == times["network.pvd"] == times["pores.pvd"], "the three series at the same times")
for level in (0, sj["levels"] - 1):
    p = read(os.path.join(inj, f"particles_{level:04}.vtp"))
    pd = arrays(p.GetPointData())
    check(p.GetNumberOfPoints() == n, f"particles_{level:04}.vtp: {n} particles")
    check(all_names(p) == listed("OUT/particles_"), f"particle arrays {sorted(all_names(p))} = the dictionary's")
    check(list(pd["id"]) == list(range(n)), "ids 0..N-1 in the run's order")
    nv = read(os.path.join(inj, f"network_{level:04}.vtp"))
    pv = read(os.path.join(inj, f"pores_{level:04}.vtu"))
    check(nv.GetNumberOfPoints() == pv.GetNumberOfCells() > 0, f"level {level}: network points = tetrahedra")
    check((arrays(pv.GetCellData())["pressure_Pa"] == arrays(nv.GetPointData())["pressure_Pa"]).all(),
          f"level {level}: same pressures in both files")

if failures:
    sys.exit(f"{len(failures)} check(s) failed")
print("all VTK outputs of the demo read back")
