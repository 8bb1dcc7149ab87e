"""Shared fixtures of the Python module's tests (run by ctest as python.pytest, which sets
PYTHONPATH to the build's module, FLUIDIZE_EXE to the CLI and FLUIDIZE_SOURCE_DIR)."""
import json
import os
import subprocess

import pytest

SRC = os.environ.get("FLUIDIZE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
EXE = os.environ.get("FLUIDIZE_EXE", os.path.join(SRC, "build", "fluidize"))
SMOKE_INJECT = os.path.join(SRC, "studies", "inject", "smoke.toml")
SMOKE_PACKING = os.path.join(SRC, "studies", "inject", "smoke_packing.csv")
SMOKE_DEPOSIT = os.path.join(SRC, "studies", "deposit", "smoke.toml")

# A shorter smoke injection: three levels of 0.03 s, no level-end maps, no VTK, no figures.
SHORT_INJECT = [
    "schedule.levels=[2e-4, 8e-4, 0.0]",
    "schedule.duration=0.03",
    "schedule.window=0.01",
    "schedule.settle=0.01",
    "measure.fields=false",
    "measure.snapshots=false",
    "output.vtk_levels=0",
    "output.plots=false",
]
# A small deposit: 120 spheres in the smoke box, a short time limit.
SMALL_DEPOSIT = ["particles.count=120", "deposit.max_time=0.4", "deposit.vtk_interval=0"]


def cli(*args, check=True):
    """Runs the fluidize CLI; returns the CompletedProcess."""
    r = subprocess.run([EXE, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"fluidize {' '.join(args)} exited {r.returncode}: {r.stderr}")
    return r


def sets(options):
    out = []
    for s in options:
        out += ["--set", s]
    return out


def read_csv(path):
    """header, rows of floats (the exact values written: %.17g round-trips)."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [[float(v) for v in line.split(",")] for line in f if line.strip()]
    return header, rows


def load_json(path):
    with open(path) as f:
        return json.load(f)


@pytest.fixture(scope="session")
def fluidize():
    import fluidize as module
    return module
