"""Packings: the file format and the x y z r export, numpy views."""
import numpy as np
import pytest

from conftest import SMOKE_PACKING


def test_read_write_round_trip(fluidize, tmp_path):
    p = fluidize.read_packing(SMOKE_PACKING)
    assert len(p) == 576 and p.centers.shape == (576, 3) and p.radii.shape == (576,)
    path = tmp_path / "copy.csv"
    fluidize.write_packing(path, p)
    q = fluidize.read_packing(path)
    assert np.array_equal(p.centers, q.centers) and np.array_equal(p.radii, q.radii), "17 digits round-trip"
    assert (p.period_x, p.period_z, p.periodic_x, p.periodic_z) == (q.period_x, q.period_z, q.periodic_x, q.periodic_z)


def test_views_write_through(fluidize):
    p = fluidize.read_packing(SMOKE_PACKING)
    c = p.centers
    c[0, 1] += 1e-3
    assert p.centers[0, 1] == c[0, 1], "centers is a view of the packing's storage"


def test_xyzr_round_trip(fluidize, tmp_path):
    p = fluidize.read_packing(SMOKE_PACKING)
    path = tmp_path / "yade.txt"
    fluidize.write_xyzr(path, p)
    line = open(path).readline().split()
    assert [float(v) for v in line] == [p.centers[0, 0], p.centers[0, 2], p.centers[0, 1], p.radii[0]], "z up"
    q = fluidize.read_xyzr(path, up="z", period_x=p.period_x, period_z=p.period_z)
    shift = (p.centers[:, 1] - p.radii).min()  # read_xyzr puts the lowest sphere bottom at y = 0
    assert np.allclose(q.centers[:, 1], p.centers[:, 1] - shift, rtol=0, atol=1e-12)
    assert np.array_equal(q.radii, p.radii)


def test_construct_and_bad_shapes(fluidize):
    p = fluidize.Packing(np.zeros((3, 3)), [0.1, 0.1, 0.1], 1.0, 1.0)
    assert len(p) == 3
    with pytest.raises(fluidize.InputError) as e:
        fluidize.Packing(np.zeros((3, 2)), [0.1] * 3, 1.0, 1.0)
    assert e.value.key == "centers" and e.value.value == "an array of shape 3 x 2", str(e.value)
    with pytest.raises(fluidize.InputError) as e:
        fluidize.Packing(np.zeros((3, 3)), [0.1] * 2, 1.0, 1.0)
    assert e.value.key == "radii"


def test_bad_file_names_file(fluidize, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("# fluidize packing v1 period_x=1 period_z=1\nx,y,z,radius\n0.5,0.5,0.5,-1\n")
    with pytest.raises(fluidize.InputError) as e:
        fluidize.read_packing(bad)
    assert str(bad) in str(e.value)
