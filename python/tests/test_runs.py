"""deposit / permeability / inject / measure from Python equal the CLI's on the same inputs."""
import json
import os

import numpy as np
import pytest

from conftest import (SHORT_INJECT, SMALL_DEPOSIT, SMOKE_DEPOSIT, SMOKE_INJECT, SMOKE_PACKING, cli,
                      load_json, read_csv, sets)

# columns that hold wall-clock times (not reproducible between two runs)
WALL = {"wall_time_s"}


def same_rows(a, b, skip=()):
    ha, ra = read_csv(a)
    hb, rb = read_csv(b)
    assert ha == hb
    keep = [i for i, h in enumerate(ha) if h not in skip]
    return ha, [[r[i] for i in keep] for r in ra] == [[r[i] for i in keep] for r in rb]


def strip_timing(j):
    return {k: v for k, v in j.items() if not (k.endswith("_s") and k != "simulated_time_s")
            and k not in ("timings_s", "time_split_s", "step_ms", "scenario", "deposit_scenario")}


def test_deposit_equals_cli(fluidize, tmp_path):
    cli("deposit", SMOKE_DEPOSIT, "--out", str(tmp_path / "cli"), "--quiet", *sets(SMALL_DEPOSIT))
    j = fluidize.deposit(SMOKE_DEPOSIT, tmp_path / "py", set=SMALL_DEPOSIT, quiet=True)
    assert open(tmp_path / "cli" / "packing.csv").read() == open(tmp_path / "py" / "packing.csv").read(), \
        "same packing.csv, byte for byte"
    ref = load_json(tmp_path / "cli" / "summary.json")
    assert strip_timing(j) == strip_timing(ref)
    assert j["fluidize_version"] == fluidize.__version__
    assert j["scenario"]["values"] == ref["scenario"]["values"]


def test_deposit_from_dict_equals_file_plus_overrides(fluidize, tmp_path):
    """A dict scenario gives the same run as the file with the same values."""
    values = fluidize.scenario_record(SMOKE_DEPOSIT, "deposit", set=SMALL_DEPOSIT)["values"]
    d = {}
    for key, v in values.items():
        sec, k = key.split(".", 1)
        d.setdefault(sec, {})[k] = v
    a = fluidize.deposit(d, tmp_path / "dict", quiet=True)
    b = fluidize.deposit(SMOKE_DEPOSIT, tmp_path / "file", set=SMALL_DEPOSIT, quiet=True)
    assert open(tmp_path / "dict" / "packing.csv").read() == open(tmp_path / "file" / "packing.csv").read()
    assert a["porosity_volume"] == b["porosity_volume"]


def test_permeability_equals_cli(fluidize):
    ref = json.loads(cli("permeability", SMOKE_PACKING, "--json").stdout)
    j = fluidize.permeability(SMOKE_PACKING)
    for k in ("K", "kappa0", "porosity_pfv", "cells", "throats", "K_bulk", "inlet_pressure_Pa", "mass_balance_residual"):
        assert j[k] == ref[k], k
    p = fluidize.read_packing(SMOKE_PACKING)
    ref2 = json.loads(cli("permeability", SMOKE_PACKING, "--viscosity", "0.001", "--json").stdout)
    j2 = fluidize.permeability(p, fluid={"viscosity": 0.001})
    assert j2["K"] == ref2["K"], "a Packing and fluid.viscosity give the CLI's K"
    assert j2["K"] * 0.001 == pytest.approx(j["K"] * 0.0183, rel=1e-12), "K mu is independent of mu (Stokes)"


def test_inject_equals_cli_and_session(fluidize, tmp_path):
    cli("inject", SMOKE_INJECT, "--out", str(tmp_path / "cli"), "--quiet", *sets(SHORT_INJECT))
    j = fluidize.inject(SMOKE_INJECT, tmp_path / "py", set=SHORT_INJECT, quiet=True)
    header, same = same_rows(tmp_path / "cli" / "levels.csv", tmp_path / "py" / "levels.csv", skip=WALL)
    assert same, "levels.csv of fluidize.inject == the CLI's, bit for bit (wall times aside)"
    _, same = same_rows(tmp_path / "cli" / "series.csv", tmp_path / "py" / "series.csv")
    assert same, "series.csv bit for bit"
    assert j["peak_p_star"] == load_json(tmp_path / "cli" / "summary.json")["peak_p_star"]

    # The driven session holding the same levels: the same records.
    run = fluidize.Injection(SMOKE_INJECT, set=SHORT_INJECT, quiet=True)
    seen = []
    run.on_level = seen.append
    recs = run.run_schedule()
    _, rows = read_csv(tmp_path / "cli" / "levels.csv")
    assert len(recs) == len(rows) == 3 and seen == recs, "on_level called once per level with its record"
    for rec, row in zip(recs, rows):
        for i, name in enumerate(header):
            if name in WALL or name in ("porosity_laguerre", "cavity_ratio", "regime", "bubbling"):
                continue  # wall time; the level-end measures (off in this scenario: -1 in both)
            assert rec[name] == row[i], f"level {rec['level']} {name}: session {rec[name]} vs CLI {row[i]}"
    s = run.series
    _, srows = read_csv(tmp_path / "cli" / "series.csv")
    assert np.array_equal(s["p_star"], np.array([r[5] for r in srows])), "series p* bit for bit"


def test_measure_run_dir(fluidize, tmp_path):
    """fluidize.cli runs the measure verb in process on a run with snapshots."""
    opts = [s for s in SHORT_INJECT if not s.startswith("measure.")] + ["measure.fields=true", "measure.snapshots=true"]
    fluidize.inject(SMOKE_INJECT, tmp_path / "run", set=opts, quiet=True)
    assert fluidize.cli(["measure", str(tmp_path / "run"), "--quiet", "--no-plots"]) == 0
    m = load_json(tmp_path / "run" / "measure" / "measure.json")
    assert m["levels_measured"] == 3 and m["fluidize_version"] == fluidize.__version__
    m2 = fluidize.measure(tmp_path / "run", out=tmp_path / "m2", levels=[0, 2], quiet=True)
    assert m2["levels_measured"] == 2 and [x["level"] for x in m2["levels"]] == [0, 2]
    assert [x for x in m["levels"] if x["level"] in (0, 2)] == m2["levels"], "same level measures, bit for bit"
    cli("measure", str(tmp_path / "run"), "--out", str(tmp_path / "m3"), "--levels", "0,2", "--quiet", "--no-plots")
    assert load_json(tmp_path / "m3" / "measure.json")["levels"] == m2["levels"], "fluidize.measure == the CLI's"
    snap = tmp_path / "run" / "snapshots"
    one = fluidize.measure_snapshot(snap / "level_0001.snap", reference=snap / "start.snap")
    lev = [x for x in m["levels"] if x["level"] == 1][0]
    assert one["regime"] == lev["regime"] and one["cavity_ratio"] == lev["cavity_ratio"]
    assert one["porosity_laguerre"] == lev["porosity_laguerre"], "same measure as the verb, bit for bit"
    assert 0.2 < one["porosity_laguerre_bulk"] < 0.6
    f = one["fields"]
    assert all(a.shape == (len(one["y_m"]), len(one["x_m"])) for a in f.values())
