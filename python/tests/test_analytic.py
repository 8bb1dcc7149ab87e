"""The closed form from Python equals the CLI's outputs bit for bit (same library calls)."""
import json
import os

import numpy as np

from conftest import cli, read_csv


def test_thresholds_equal_cli(fluidize):
    py = fluidize.band_thresholds(0.1, 0.6)
    out = json.loads(cli("analytic", "thresholds", "--aperture", "0.1", "--aspect", "0.6", "--json").stdout)
    assert py == out, "band_thresholds == `analytic thresholds --json`"


def test_field_equals_cli(fluidize, tmp_path):
    cli("analytic", "field", "--aperture", "0.2", "--qk", "1.5", "--nx", "21", "--ny", "11", "--out", str(tmp_path))
    header, rows = read_csv(tmp_path / "field.csv")
    f = fluidize.band_field(0.2, qk=1.5, nx=21, ny=11)
    assert f["p_star"].shape == (11, 21)
    got = np.array([[f["x_star"][i], f["y_star"][j], f["p_star"][j, i], f["sigma_star"][j, i]]
                    for j in range(11) for i in range(21)])
    assert header == ["x_star", "y_star", "p_star", "sigma_star"]
    assert np.array_equal(got, np.array(rows)), "band_field grid == field.csv, bit for bit"
    meta = json.load(open(tmp_path / "field.json"))
    assert f["inlet_p_star"] == meta["inlet_p_star"] and f["cavity_ratio"] == meta["cavity_ratio"]


def test_sigma_is_overburden_plus_pressure(fluidize):
    f = fluidize.band_field(0.1, qk=0.5, nx=5, ny=4)
    expect = (f["y_star"][:, None] - 1.0) + f["p_star"]
    assert np.array_equal(f["sigma_star"], expect), "sigma'* = (y* - 1) + p*"
    assert np.all(f["p_star"][-1] == 0.0) or np.allclose(f["p_star"][-1], 0.0, atol=1e-12), "p* = 0 at the top"


def test_diagram_and_cavity_equal_cli(fluidize, tmp_path):
    cli("analytic", "diagram", "--count", "5", "--out", str(tmp_path / "d"), "--quiet", "--no-plot")
    header, rows = read_csv(tmp_path / "d" / "diagram.csv")
    d = fluidize.regime_diagram(count=5)
    got = np.column_stack([d[k] for k in header])
    assert np.array_equal(got, np.array(rows)), "regime_diagram == diagram.csv"
    cli("analytic", "cavity", "--aperture", "0.1", "--points", "7", "--out", str(tmp_path / "c"), "--quiet", "--no-plot")
    header, rows = read_csv(tmp_path / "c" / "cavity.csv")
    rows = np.array(rows)
    h = fluidize.band_cavity_height(0.1, 0.6, rows[:, 0])
    assert np.array_equal(h, rows[:, 2]), "band_cavity_height == cavity.csv cavity_ratio"
    assert h[0] == 0.0 and h[-1] == 1.0, "no cavity at q = 0, chimney (Hc/H = 1) at 1.3 x the chimney flux"


def test_disc_equals_cli(fluidize, tmp_path):
    cli("analytic", "cavity", "--geometry", "disc", "--points", "4", "--out", str(tmp_path), "--quiet", "--no-plot")
    meta = json.load(open(tmp_path / "cavity.json"))
    m = fluidize.DiscModel()
    t = m.thresholds()
    assert t["cavity_Q"] == meta["cavity_Q"] and t["chimney_Q"] == meta["chimney_Q"]
    header, rows = read_csv(tmp_path / "cavity.csv")
    rows = np.array(rows)
    assert np.array_equal(m.cavity_height(rows[:, 0]), rows[:, 2]), "DiscModel.cavity_height == cavity.csv cavity_height_m"
    assert m.setup["sigma0_Pa"] == meta["sigma0_Pa"]


def test_bad_aperture_names_key(fluidize):
    import pytest
    with pytest.raises(fluidize.InputError) as e:
        fluidize.band_thresholds(1.5)
    assert e.value.key.startswith("aperture") and e.value.value == "1.5", str(e.value)
    assert "(0, 1]" in str(e.value)
    assert isinstance(e.value, ValueError)
