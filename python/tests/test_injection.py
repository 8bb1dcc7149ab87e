"""The driven coupled run: views follow the state, flux changes, levels, callbacks."""
import numpy as np
import pytest

from conftest import SHORT_INJECT, SMOKE_INJECT


@pytest.fixture()
def run(fluidize):
    return fluidize.Injection(SMOKE_INJECT, set=SHORT_INJECT, quiet=True)


def test_views_see_steps(run):
    pos, vel, ff = run.positions, run.velocities, run.fluid_forces
    assert pos.shape == (576, 3) and vel.shape == (576, 3) and ff.shape == (576, 3)
    assert not pos.flags.writeable, "read-only views"
    before = pos.copy()
    run.flux = 0.0
    run.step(5)
    assert run.steps == 5 + round(0.01 / run.dt), "5 steps after the settle (schedule.settle = 0.01 s)"
    assert not np.array_equal(pos, before), "the positions view shows the state after the steps"
    assert np.array_equal(pos, run.positions), "the same storage"
    # buoyant weight is balanced by contacts, the fluid force at zero flux is the volume-change drag only
    w = run.fluid_forces
    assert np.all(np.isfinite(w))


def test_flux_changes_pressure(run):
    run.step(1)
    p0 = run.p_star
    run.q_star = 8e-4
    assert run.flux == pytest.approx(run.scales["diameter_m"] ** 2 * run.scales["sigma0_Pa"] / run.scales["viscosity_Pa_s"] * 8e-4 * run.scales["depth_m"], rel=1e-12), \
        "Q = q* D^2 sigma'0 / mu * s (q per unit depth)"
    run.step(3)
    assert run.p_star > p0 + 0.1, "a q* = 8e-4 flux raises the inlet p* (about 0.6 on this layer)"
    pp = run.pore_pressures
    centers = run.pore_centers
    assert pp.shape[0] == centers.shape[0] > 0
    assert pp.max() > 0 and run.inlet_pressure <= pp.max() * (1 + 1e-12), "inlet mean within the pore pressures"
    net = run.network()
    assert np.array_equal(net["pore_pressure"], pp), "the view and the copy hold the same solve"
    assert np.array_equal(net["pore_center"], centers)
    top = net["pore_kind"] == 2
    assert top.any() and np.all(pp[top] == 0.0), "p = 0 in the pores of the free top"
    q = net["throat_flux"]
    i, j = net["throat_pores"][:, 0], net["throat_pores"][:, 1]
    assert np.allclose(q, net["throat_conductance"] * (pp[i] - pp[j]), rtol=1e-12, atol=0), "q = g (p_i - p_j)"


def test_hold_level_and_callback(run):
    got = []
    run.on_level = got.append
    r = run.hold_level(q_star=2e-4)
    assert got == [r] and r["level"] == 0 and r["q_star"] == pytest.approx(2e-4, rel=1e-12)
    assert r["sim_time_s"] == pytest.approx(run.time) and r["direction"] == 1
    assert run.levels == [r]
    r2 = run.hold_level(Q=0.0)
    assert r2["direction"] == -1 and r2["level"] == 1


def test_pore_view_replaced_at_remesh(run):
    run.step(1)
    n0 = run.remeshes
    run.q_star = 2e-4
    run.step(210)  # remesh.interval = 200
    assert run.remeshes > n0, "a remesh happened"
    assert run.pore_pressures.shape[0] == run.pore_centers.shape[0]


def test_bad_flux(run, fluidize):
    with pytest.raises(fluidize.InputError) as e:
        run.flux = -1.0
    assert e.value.key == "flux"
    with pytest.raises(fluidize.InputError):
        run.hold_level()
